#include "common/spec_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace millkin {

using nlohmann::json;

std::string format_number(double v, int significant_digits) {
  std::ostringstream s;
  s.precision(significant_digits);
  s << v;
  return s.str();
}

std::string child_pointer(const std::string& pointer, const std::string& key) {
  std::string p = pointer + "/";
  for (const char c : key) {
    if (c == '~') p += "~0";
    else if (c == '/') p += "~1";
    else p += c;
  }
  return p;
}

std::string child_pointer(const std::string& pointer, std::size_t index) { return pointer + "/" + std::to_string(index); }

bool Interval::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  return hi_open ? v < hi : v <= hi;
}

std::string Interval::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + format_number(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + format_number(hi);
  return "finite";
}

namespace {

std::string quoted_list(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "\"" : ", \"") + i + "\"";
  return s;
}

std::string integer_range(std::int64_t lo, std::int64_t hi) {
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min(), kMax = std::numeric_limits<std::int64_t>::max();
  if (lo != kMin && hi != kMax) return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (lo != kMin) return ">= " + std::to_string(lo);
  if (hi != kMax) return "<= " + std::to_string(hi);
  return "any";
}

}  // namespace

bool FieldAt::present(const std::string& what) const {
  if (value_) return true;
  if (required_ && parent_given_) error("is required (" + what + ")");
  return false;
}

std::optional<double> NumberField::get() const {
  if (!present("a number " + interval_.describe())) return std::nullopt;
  if (!value_->is_number()) {
    error("must be a number " + interval_.describe());
    return std::nullopt;
  }
  const double x = value_->get<double>();
  if (!interval_.contains(x)) {
    error("must be " + interval_.describe() + ", got " + format_number(x));
    return std::nullopt;
  }
  return x;
}

std::optional<std::int64_t> IntegerField::get() const {
  const std::string range = integer_range(lo_, hi_);
  if (!present("an integer " + range)) return std::nullopt;
  if (!value_->is_number_integer()) {
    error("must be an integer " + range);
    return std::nullopt;
  }
  // An unsigned value above the signed range is out of every range this reader is given.
  const bool huge = value_->is_number_unsigned() &&
                    value_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  const std::int64_t x = huge ? 0 : value_->get<std::int64_t>();
  if (huge || x < lo_ || x > hi_) {
    error("must be " + range + ", got " + value_->dump());
    return std::nullopt;
  }
  return x;
}

std::optional<bool> BoolField::get() const {
  if (!present("true or false")) return std::nullopt;
  if (!value_->is_boolean()) {
    error("must be true or false");
    return std::nullopt;
  }
  return value_->get<bool>();
}

std::optional<std::string> TextField::get() const {
  const std::string what = allowed_.empty() ? "a string" : "one of " + quoted_list(allowed_);
  if (!present(what)) return std::nullopt;
  if (!value_->is_string()) {
    error(allowed_.empty() ? "must be a string" : "must be one of " + quoted_list(allowed_));
    return std::nullopt;
  }
  std::string s = value_->get<std::string>();
  if (!allowed_.empty() && std::find(allowed_.begin(), allowed_.end(), s) == allowed_.end()) {
    error("must be one of " + quoted_list(allowed_) + ", got \"" + s + "\"");
    return std::nullopt;
  }
  return s;
}

std::string NumbersField::what() const {
  std::string count;
  if (min_size_ == max_size_) count = std::to_string(min_size_) + " ";
  else if (max_size_ != std::numeric_limits<std::size_t>::max())
    count = std::to_string(min_size_) + " to " + std::to_string(max_size_) + " ";
  else if (min_size_ > 1) count = "at least " + std::to_string(min_size_) + " ";
  const std::string each = interval_.describe();
  const bool non_empty = min_size_ == 1 && max_size_ == std::numeric_limits<std::size_t>::max();
  return std::string(non_empty ? "a non-empty array of " : "an array of ") + count + "numbers" + (each == "finite" ? "" : " " + each);
}

std::optional<std::vector<double>> NumbersField::get() const {
  if (!present(what())) return std::nullopt;
  if (!value_->is_array()) {
    error("must be " + what());
    return std::nullopt;
  }
  const std::size_t n = value_->size();
  if (n < min_size_ || n > max_size_) {
    error("must be " + what() + ", got " + std::to_string(n) + (n == 1 ? " entry" : " entries"));
    return std::nullopt;
  }
  std::vector<double> out;
  out.reserve(n);
  bool ok = true;
  for (std::size_t k = 0; k < n; ++k) {
    const auto x = NumberField(&(*value_)[k], child_pointer(pointer_, k), errors_).within(interval_).get();
    ok = ok && x.has_value();
    out.push_back(x.value_or(0.0));
  }
  if (!ok) return std::nullopt;
  return out;
}

SpecObject::SpecObject(const json* value, std::string pointer, FieldErrors& errors)
    : obj_(value), pointer_(std::move(pointer)), errors_(errors) {
  if (obj_ && !obj_->is_object()) {
    errors_.add(pointer_, "must be an object");
    obj_ = nullptr;
  }
}

bool SpecObject::has(const std::string& key) {
  known_.insert(key);
  return obj_ && obj_->contains(key);
}

const json* SpecObject::get(const std::string& key) { return has(key) ? &obj_->at(key) : nullptr; }

void SpecObject::allow(std::initializer_list<const char*> keys) {
  for (const char* k : keys) known_.insert(k);
}

SpecObject SpecObject::required_object(const std::string& key) {
  if (!has(key) && valid()) error(key, "is required (an object)");
  return object(key);
}

void SpecObject::finish() const {
  if (!obj_) return;
  std::string known;
  for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
  for (const auto& [key, value] : obj_->items())
    if (!known_.count(key)) error(key, "unknown field (known: " + known + ")");
}

}  // namespace millkin
