#pragma once
// Small helpers to read a JSON spec field by field, collecting every problem as a FieldError with its
// JSON pointer and the allowed range, and refusing fields nobody reads.
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"

namespace millkin::study {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // lo itself not allowed
  bool hi_open = false;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  std::string describe() const;
  bool contains(double v) const;
};

// A view of one JSON object of the spec at a known pointer.
class SpecObject {
 public:
  SpecObject(const nlohmann::json& j, std::string pointer, FieldErrors& errors);
  bool valid() const { return obj_ != nullptr; }  // false when the value at pointer is not an object
  const std::string& pointer() const { return pointer_; }
  // RFC 6901: "~" and "/" inside a key are escaped as "~0" and "~1".
  std::string pointer_of(const std::string& key) const;
  bool has(const std::string& key) const { return obj_ && obj_->contains(key); }
  const nlohmann::json* get(const std::string& key) const { return has(key) ? &obj_->at(key) : nullptr; }

  double number(const std::string& key, double fallback, Range range) const;
  double required_number(const std::string& key, Range range) const;
  long integer(const std::string& key, long fallback, long lo, long hi) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string text(const std::string& key, const std::string& fallback,
                   std::initializer_list<const char*> allowed = {}) const;
  std::vector<double> numbers(const std::string& key, Range each, std::size_t min_size, bool required) const;
  std::optional<SpecObject> object(const std::string& key, bool required) const;
  void refuse_unknown(std::initializer_list<const char*> known) const;
  void error(const std::string& key, const std::string& reason) const { errors_.add(pointer_of(key), reason); }
  // An error at element `index` of the array `key`.
  void error(const std::string& key, std::size_t index, const std::string& reason) const {
    errors_.add(pointer_of(key) + "/" + std::to_string(index), reason);
  }

 private:
  const nlohmann::json* obj_;
  std::string pointer_;
  FieldErrors& errors_;
};

}  // namespace millkin::study
