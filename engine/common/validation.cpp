#include "common/validation.hpp"

namespace millkin {

namespace {
std::string summarise(const std::vector<FieldError>& errors) {
  std::string s = "invalid spec:";
  for (const auto& e : errors) s += " " + e.pointer + " " + e.reason + ";";
  return s;
}
}  // namespace

ValidationError::ValidationError(std::vector<FieldError> errors)
    : std::runtime_error(summarise(errors)), errors_(std::move(errors)) {}

void FieldErrors::throw_if_any() const {
  if (!errors_.empty()) throw ValidationError(errors_);
}

}  // namespace millkin
