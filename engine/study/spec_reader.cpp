#include "study/spec_reader.hpp"

#include <cmath>
#include <sstream>

namespace millkin::study {

std::string Range::describe() const {
  std::ostringstream s;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  else if (has_lo) s << (lo_open ? "> " : ">= ") << lo;
  else if (has_hi) s << (hi_open ? "< " : "<= ") << hi;
  else s << "finite";
  return s.str();
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

SpecObject::SpecObject(const nlohmann::json& j, std::string pointer, FieldErrors& errors)
    : obj_(j.is_object() ? &j : nullptr), pointer_(std::move(pointer)), errors_(errors) {
  if (!obj_) errors_.add(pointer_.empty() ? "" : pointer_, "must be an object");
}

std::string SpecObject::pointer_of(const std::string& key) const {
  std::string p = pointer_ + "/";
  for (const char c : key) {
    if (c == '~') p += "~0";
    else if (c == '/') p += "~1";
    else p += c;
  }
  return p;
}

namespace {
std::string shown(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

double SpecObject::number(const std::string& key, double fallback, Range range) const {
  const auto* v = get(key);
  if (!v) return fallback;
  if (!v->is_number()) {
    error(key, "must be a number " + range.describe());
    return fallback;
  }
  const double x = v->get<double>();
  if (!range.contains(x)) error(key, "must be " + range.describe() + ", got " + shown(x));
  return x;
}

double SpecObject::required_number(const std::string& key, Range range) const {
  if (!has(key) && obj_) error(key, "is required (a number " + range.describe() + ")");
  return number(key, std::numeric_limits<double>::quiet_NaN(), range);
}

long SpecObject::integer(const std::string& key, long fallback, long lo, long hi) const {
  const auto* v = get(key);
  if (!v) return fallback;
  if (!v->is_number_integer()) {
    error(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return fallback;
  }
  const long x = v->get<long>();
  if (x < lo || x > hi)
    error(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
  return x;
}

bool SpecObject::boolean(const std::string& key, bool fallback) const {
  const auto* v = get(key);
  if (!v) return fallback;
  if (!v->is_boolean()) {
    error(key, "must be true or false");
    return fallback;
  }
  return v->get<bool>();
}

std::string SpecObject::text(const std::string& key, const std::string& fallback,
                             std::initializer_list<const char*> allowed) const {
  const auto* v = get(key);
  if (!v) return fallback;
  std::string options;
  for (const char* a : allowed) options += (options.empty() ? "" : ", ") + std::string("\"") + a + "\"";
  if (!v->is_string()) {
    error(key, allowed.size() ? "must be one of " + options : "must be a string");
    return fallback;
  }
  const std::string s = v->get<std::string>();
  if (allowed.size() == 0) return s;
  for (const char* a : allowed)
    if (s == a) return s;
  error(key, "must be one of " + options + ", got \"" + s + "\"");
  return fallback;
}

std::vector<double> SpecObject::numbers(const std::string& key, Range each, std::size_t min_size, bool required) const {
  const auto* v = get(key);
  if (!v) {
    if (required && obj_) error(key, "is required (an array of numbers " + each.describe() + ")");
    return {};
  }
  if (!v->is_array() || v->size() < min_size) {
    error(key, "must be an array of at least " + std::to_string(min_size) + " numbers " + each.describe());
    return {};
  }
  std::vector<double> out;
  for (std::size_t k = 0; k < v->size(); ++k) {
    const auto& e = (*v)[k];
    const std::string p = pointer_of(key) + "/" + std::to_string(k);
    if (!e.is_number()) {
      errors_.add(p, "must be a number " + each.describe());
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const double x = e.get<double>();
    if (!each.contains(x)) errors_.add(p, "must be " + each.describe() + ", got " + shown(x));
    out.push_back(x);
  }
  return out;
}

std::optional<SpecObject> SpecObject::object(const std::string& key, bool required) const {
  const auto* v = get(key);
  if (!v) {
    if (required && obj_) error(key, "is required (an object)");
    return std::nullopt;
  }
  SpecObject o(*v, pointer_of(key), errors_);
  if (!o.valid()) return std::nullopt;
  return o;
}

void SpecObject::refuse_unknown(std::initializer_list<const char*> known) const {
  if (!obj_) return;
  for (const auto& [key, value] : obj_->items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) {
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      error(key, "is not a known field (known: " + list + ")");
    }
  }
}

}  // namespace millkin::study
