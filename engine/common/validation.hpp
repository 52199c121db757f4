#pragma once
// Spec validation errors: every bad field is reported by its JSON pointer and a reason that names the limit.
#include <stdexcept>
#include <string>
#include <vector>

namespace millkin {

struct FieldError {
  std::string pointer;  // RFC 6901 JSON pointer into the submitted spec, e.g. "/grid/ratio"
  std::string reason;   // what is wrong and the allowed range, e.g. "must be > 1, got 0.9"
};

class ValidationError : public std::runtime_error {
 public:
  explicit ValidationError(std::vector<FieldError> errors);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

// Collects field errors while a spec is parsed, so the user sees all of them at once.
class FieldErrors {
 public:
  void add(std::string pointer, std::string reason) { errors_.push_back({std::move(pointer), std::move(reason)}); }
  bool empty() const { return errors_.empty(); }
  // Throws ValidationError holding every collected error; does nothing when there are none.
  void throw_if_any() const;

 private:
  std::vector<FieldError> errors_;
};

}  // namespace millkin
