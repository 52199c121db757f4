#pragma once
// The one reader of JSON job specs. Each field is read with its limits named, e.g.
//   double E = m.number("youngs_modulus").range(1e3, 1e13).open_below().required().or_default(1e9);
// Every problem is added to a FieldErrors as (JSON pointer, reason naming the limit), so the user sees all
// of them at once; a SpecObject refuses, in finish(), every key nobody read. One wording for every spec:
//   "is required (a number in (1000, 1e+13])", "must be a number in [0, 1]", "must be in (0, 1], got 2",
//   "must be >= 1, got 0", "must be one of \"a\", \"b\", got \"c\"", "unknown field (known: a, b)".
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"

namespace millkin {

// How every spec message shows a number: up to 10 significant digits (1e6 as 1000000, 1e13 as 1e+13); more
// where a message must show a difference in the last digits (a sum off by 1e-12).
std::string format_number(double v, int significant_digits = 10);

// RFC 6901: `key` appended to `pointer`, with "~" and "/" inside the key escaped as "~0" and "~1".
std::string child_pointer(const std::string& pointer, const std::string& key);
std::string child_pointer(const std::string& pointer, std::size_t index);

// The allowed values of a number: [lo, hi] with either end open or absent (infinite).
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double v) const;  // finite and inside
  std::string describe() const;   // "in (0, 1]", "> 0", ">= 1", "<= 5", or "finite"
};

// The limit modifiers shared by a number and an array of numbers (CRTP, so each returns its own field).
template <class Field>
class Limited {
 public:
  Field& range(double lo, double hi) { return interval_.lo = lo, interval_.hi = hi, self(); }
  Field& at_least(double lo) { return interval_.lo = lo, self(); }
  Field& at_most(double hi) { return interval_.hi = hi, self(); }
  Field& open_below() { return interval_.lo_open = true, self(); }  // lo itself refused
  Field& open_above() { return interval_.hi_open = true, self(); }
  Field& within(const Interval& i) { return interval_ = i, self(); }

 protected:
  Interval interval_;

 private:
  Field& self() { return static_cast<Field&>(*this); }
};

// Where a field is and what to do when it is absent. `value` null: absent; an error only when required.
class FieldAt {
 public:
  FieldAt(const nlohmann::json* value, std::string pointer, FieldErrors& errors, bool parent_given = true)
      : value_(value), pointer_(std::move(pointer)), errors_(errors), parent_given_(parent_given) {}
  const std::string& pointer() const { return pointer_; }

 protected:
  // True when there is a value to check; adds "is required (what)" when absent and required.
  bool present(const std::string& what) const;
  void error(const std::string& reason) const { errors_.add(pointer_, reason); }
  const nlohmann::json* value_;
  std::string pointer_;
  FieldErrors& errors_;
  bool parent_given_;  // an absent parent object reports itself, not each of its required fields
  bool required_ = false;
};

class NumberField : public FieldAt, public Limited<NumberField> {
 public:
  using FieldAt::FieldAt;
  NumberField& required() { return required_ = true, *this; }
  std::optional<double> get() const;  // empty when absent or refused
  double or_default(double fallback) const { return get().value_or(fallback); }
  // `fallback` when absent (and not required), empty when refused: for readers that stop at a bad field.
  std::optional<double> get_or(double fallback) const { return value_ || required_ ? get() : fallback; }
};

class IntegerField : public FieldAt {
 public:
  using FieldAt::FieldAt;
  IntegerField& range(std::int64_t lo, std::int64_t hi) { return lo_ = lo, hi_ = hi, *this; }
  IntegerField& at_least(std::int64_t lo) { return lo_ = lo, *this; }
  IntegerField& required() { return required_ = true, *this; }
  std::optional<std::int64_t> get() const;
  std::int64_t or_default(std::int64_t fallback) const { return get().value_or(fallback); }
  std::optional<std::int64_t> get_or(std::int64_t fallback) const { return value_ || required_ ? get() : fallback; }

 private:
  std::int64_t lo_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t hi_ = std::numeric_limits<std::int64_t>::max();
};

class BoolField : public FieldAt {
 public:
  using FieldAt::FieldAt;
  std::optional<bool> get() const;
  bool or_default(bool fallback) const { return get().value_or(fallback); }
};

// A string, optionally one of a fixed list.
class TextField : public FieldAt {
 public:
  using FieldAt::FieldAt;
  TextField& one_of(std::vector<std::string> allowed) { return allowed_ = std::move(allowed), *this; }
  TextField& required() { return required_ = true, *this; }
  std::optional<std::string> get() const;
  std::string or_default(const std::string& fallback) const { return get().value_or(fallback); }
  std::optional<std::string> get_or(const std::string& fallback) const { return value_ || required_ ? get() : fallback; }

 private:
  std::vector<std::string> allowed_;
};

// An array of numbers, each within the limits, with a length in [min, max]. Each bad element is named by
// its own pointer; the whole array is refused (empty) when any is bad.
class NumbersField : public FieldAt, public Limited<NumbersField> {
 public:
  using FieldAt::FieldAt;
  NumbersField& size(std::size_t n) { return min_size_ = max_size_ = n, *this; }
  NumbersField& size(std::size_t min, std::size_t max) { return min_size_ = min, max_size_ = max, *this; }
  NumbersField& non_empty() { return min_size_ = std::max<std::size_t>(min_size_, 1), *this; }
  NumbersField& required() { return required_ = true, *this; }
  std::optional<std::vector<double>> get() const;

 private:
  std::string what() const;  // "an array of 2 numbers in [0, 1]"
  std::size_t min_size_ = 0;
  std::size_t max_size_ = std::numeric_limits<std::size_t>::max();
};

// One JSON object of a spec at a known pointer. Constructed on an absent value (nullptr) it reads nothing and
// reports nothing (valid() is false); on a value that is not an object it reports "must be an object".
class SpecObject {
 public:
  SpecObject(const nlohmann::json* value, std::string pointer, FieldErrors& errors);
  SpecObject(const nlohmann::json& value, std::string pointer, FieldErrors& errors)
      : SpecObject(&value, std::move(pointer), errors) {}

  bool valid() const { return obj_ != nullptr; }
  const std::string& pointer() const { return pointer_; }
  std::string pointer_of(const std::string& key) const { return child_pointer(pointer_, key); }
  FieldErrors& errors() const { return errors_; }

  // Each of these marks `key` as known (so finish() accepts it).
  bool has(const std::string& key);
  const nlohmann::json* get(const std::string& key);
  void allow(std::initializer_list<const char*> keys);  // known without being read (e.g. "$schema")

  NumberField number(const std::string& key) { return {get(key), pointer_of(key), errors_, valid()}; }
  IntegerField integer(const std::string& key) { return {get(key), pointer_of(key), errors_, valid()}; }
  BoolField boolean(const std::string& key) { return {get(key), pointer_of(key), errors_, valid()}; }
  TextField text(const std::string& key) { return {get(key), pointer_of(key), errors_, valid()}; }
  NumbersField numbers(const std::string& key) { return {get(key), pointer_of(key), errors_, valid()}; }
  // A nested object: absent is fine for object(); required_object() reports "is required (an object)".
  SpecObject object(const std::string& key) { return {get(key), pointer_of(key), errors_}; }
  SpecObject required_object(const std::string& key);

  void error(const std::string& key, const std::string& reason) const { errors_.add(pointer_of(key), reason); }
  void error(const std::string& key, std::size_t index, const std::string& reason) const {
    errors_.add(child_pointer(pointer_of(key), index), reason);
  }
  // "unknown field (known: ...)" for every key of the object that was not read or allowed.
  void finish() const;

 private:
  const nlohmann::json* obj_;
  std::string pointer_;
  FieldErrors& errors_;
  std::set<std::string> known_;
};

// A field that is an element of an array (or any value already found): the same checks, at `pointer`.
inline NumberField number_at(const nlohmann::json& value, std::string pointer, FieldErrors& errors) {
  return {&value, std::move(pointer), errors};
}
inline NumbersField numbers_at(const nlohmann::json& value, std::string pointer, FieldErrors& errors) {
  return {&value, std::move(pointer), errors};
}

}  // namespace millkin
