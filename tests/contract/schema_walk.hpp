#pragma once
// Walks a process's JSON Schema and checks, property by property, that the schema and the engine's spec
// reader accept and refuse the same values: each number at its bounds and just past them (and at +-1e300 where
// the schema sets no bound), each integer at its bounds, each enum value and one outside it, each boolean and
// each type given the wrong type, each array one element short and one too long, each required field removed
// and an unknown field added to each object. Where a schema allows a value the engine refuses (or the other
// way), that is drift; a mismatch names the pointer, the value and both verdicts.
//
// Instances are found in a list of valid base specs (the first one that holds the property); every property
// of the schema must be held by one of them, so a new property cannot go unchecked.
//
// With check_defaults(same), each property's "default" is checked too: the base with that value written out
// and the base without the property must read as the same spec (same(a, b) parses both and compares), so a
// default stated in the schema cannot drift from the engine's.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include "common/validation.hpp"

namespace millkin::testing {

using nlohmann::json;

// An engine-only rule (one the schema says it leaves to the engine): a refusal at a pointer that matches
// `pattern` ("*" for one segment) whose reason contains `reason_part` does not count as refusing the value.
struct EngineOnlyRule {
  std::string pattern;
  std::string reason_part;
};

struct Mismatch {
  std::string pointer, value;
  bool schema_accepts, engine_accepts;
  std::string engine_reason;
};

class SchemaWalk {
 public:
  using Parse = std::function<void(const json&)>;  // throws ValidationError
  using Same = std::function<bool(const json&, const json&)>;  // do two valid specs read as the same spec?

  SchemaWalk(json schema, Parse parse, std::vector<json> bases, std::vector<EngineOnlyRule> engine_only)
      : schema_json_(std::move(schema)), parse_(std::move(parse)), bases_(std::move(bases)),
        engine_only_(std::move(engine_only)) {
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(schema_json_);
    parser.populateSchema(adapter, schema_);
  }

  bool schema_accepts(const json& spec) const {
    valijson::Validator validator;
    valijson::adapters::NlohmannJsonAdapter adapter(spec);
    return validator.validate(schema_, adapter, nullptr);
  }

  // The engine's reasons for refusing the value at `pointer` (or inside it); engine-only rules left out when
  // `without_engine_only`.
  // A field removed is refused by any error inside the object that held it (a missing discriminator such as
  // "form" makes the engine read the object as another form and refuse that).
  std::vector<std::string> engine_refusals(const json& spec, const std::string& pointer, bool without_engine_only,
                                           bool removed = false) const {
    std::vector<std::string> out;
    try {
      parse_(spec);
    } catch (const ValidationError& e) {
      for (const auto& f : e.errors()) {
        // An element of an array may be refused by the row it is in ("must be five numbers").
        const std::string& scope = removed ? parent_of(pointer) : pointer;
        const bool inside = f.pointer == scope || f.pointer.rfind(scope + "/", 0) == 0 ||
                            (element_of_array(pointer) && f.pointer == parent_of(pointer));
        if (inside && !(without_engine_only && engine_only(f))) out.push_back(f.pointer + " " + f.reason);
      }
    } catch (const std::exception& e) {  // anything but a ValidationError is a bug of the reader
      ADD_FAILURE() << pointer << ": the engine threw " << e.what() << " for " << spec.dump();
      out.push_back(std::string("threw ") + e.what());
    }
    return out;
  }

  static std::string parent_of(const std::string& p) { return p.substr(0, p.rfind('/')); }
  static bool element_of_array(const std::string& p) {
    const std::string last = p.substr(p.rfind('/') + 1);
    return !last.empty() && std::all_of(last.begin(), last.end(), [](char c) { return c >= '0' && c <= '9'; });
  }

  void check_defaults(Same same) { same_ = std::move(same); }
  // After run(): the properties whose schema default is not what the engine takes when they are absent.
  const std::vector<Mismatch>& default_mismatches() const { return default_mismatches_; }
  std::size_t defaults_checked() const { return defaults_checked_; }

  // Walks the whole schema; returns every disagreement. `uncovered` gets the properties no base holds.
  std::vector<Mismatch> run(std::vector<std::string>& uncovered, std::size_t& checks) {
    mismatches_.clear();
    default_mismatches_.clear();
    checks_ = defaults_checked_ = 0;
    walk_object(schema_json_, "");
    uncovered = uncovered_;
    checks = checks_;
    return mismatches_;
  }

 private:
  const json& resolve(const json& s) const {
    if (s.contains("$ref")) {
      const std::string ref = s.at("$ref").get<std::string>();  // "#/definitions/x"
      return resolve(schema_json_.at(json::json_pointer(ref.substr(1))));
    }
    return s;
  }

  static bool matches(const std::string& pattern, const std::string& pointer) {
    auto split = [](const std::string& p) {
      std::vector<std::string> parts;
      std::size_t start = 1;
      while (start <= p.size() && !p.empty()) {
        const std::size_t end = p.find('/', start);
        parts.push_back(p.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) break;
        start = end + 1;
      }
      return parts;
    };
    const auto a = split(pattern), b = split(pointer);
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (a[k] != "*" && a[k] != b[k]) return false;
    return true;
  }

  bool engine_only(const FieldError& f) const {
    for (const auto& r : engine_only_)
      if (matches(r.pattern, f.pointer) && f.reason.find(r.reason_part) != std::string::npos) return true;
    return false;
  }

  // The first base holding an instance of `pattern` ("*": the first key or element), and its pointer.
  std::optional<std::pair<json, std::string>> find(const std::string& pattern) const {
    for (const auto& base : bases_) {
      const json* node = &base;
      std::string ptr;
      bool found = true;
      std::size_t start = 1;
      while (found && start <= pattern.size() && !pattern.empty()) {
        const std::size_t end = pattern.find('/', start);
        const std::string seg = pattern.substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (seg == "*") {
          if (node->is_array() && !node->empty()) ptr += "/0", node = &(*node)[0];
          else if (node->is_object() && !node->empty()) ptr += "/" + node->begin().key(), node = &node->begin().value();
          else found = false;
        } else if (node->is_object() && node->contains(seg)) {
          ptr += "/" + seg, node = &node->at(seg);
        } else if (node->is_array() && !seg.empty() && std::isdigit(static_cast<unsigned char>(seg[0])) &&
                   std::stoul(seg) < node->size()) {
          ptr += "/" + seg, node = &(*node)[std::stoul(seg)];
        } else {
          found = false;
        }
        if (end == std::string::npos) break;
        start = end + 1;
      }
      if (found) return std::make_pair(base, ptr);
    }
    return std::nullopt;
  }

  // Sets `value` at `pointer` (null: removes it) and compares the verdicts.
  void expect_same(const json& base, const std::string& pointer, const json& value) {
    json spec = base;
    const json::json_pointer p(pointer);
    if (value.is_null()) {
      json& parent = spec[p.parent_pointer()];
      if (parent.is_array()) parent.erase(std::stoul(p.back()));
      else parent.erase(p.back());
    } else {
      spec[p] = value;
    }
    ++checks_;
    const bool schema_ok = schema_accepts(spec);
    // A value the schema allows may still break an engine-only rule; one it refuses, the engine must refuse.
    const auto refusals = engine_refusals(spec, pointer, schema_ok, value.is_null());
    if (schema_ok != refusals.empty())
      mismatches_.push_back({pointer, value.is_null() ? "(removed)" : value.dump(), schema_ok, refusals.empty(),
                             refusals.empty() ? "" : refusals.front()});
  }

  inline static const json kNone = json::object();

  static double bound(const json& s, const char* key) { return s.at(key).get<double>(); }

  void check_number(const json& base, const std::string& ptr, const json& s) {
    const auto near = [](double x, double to) { return std::nextafter(x, to); };
    const double inf = std::numeric_limits<double>::infinity();
    bool has_lo = false, has_hi = false;
    if (s.contains("minimum")) has_lo = true, expect_same(base, ptr, bound(s, "minimum")),
                               expect_same(base, ptr, near(bound(s, "minimum"), -inf));
    if (s.contains("exclusiveMinimum")) has_lo = true, expect_same(base, ptr, bound(s, "exclusiveMinimum")),
                                        expect_same(base, ptr, near(bound(s, "exclusiveMinimum"), inf));
    if (s.contains("maximum")) has_hi = true, expect_same(base, ptr, bound(s, "maximum")),
                               expect_same(base, ptr, near(bound(s, "maximum"), inf));
    if (s.contains("exclusiveMaximum")) has_hi = true, expect_same(base, ptr, bound(s, "exclusiveMaximum")),
                                        expect_same(base, ptr, near(bound(s, "exclusiveMaximum"), -inf));
    if (!has_lo) expect_same(base, ptr, -1e300);
    if (!has_hi) expect_same(base, ptr, 1e300);
    expect_same(base, ptr, "text");
  }

  void check_integer(const json& base, const std::string& ptr, const json& s) {
    if (s.contains("minimum")) {
      const auto lo = s.at("minimum").get<std::int64_t>();
      expect_same(base, ptr, lo);
      expect_same(base, ptr, lo - 1);
    }
    if (s.contains("maximum")) {
      const auto hi = s.at("maximum").get<std::int64_t>();
      expect_same(base, ptr, hi);
      expect_same(base, ptr, hi + 1);
    } else {
      expect_same(base, ptr, std::int64_t{1} << 62);
    }
    expect_same(base, ptr, 1.5);
  }

  // A value the branch accepts (for trying the other branches of a oneOf from a valid start).
  json sample(const json& s) const {
    const json& r = resolve(s);
    if (r.contains("const")) return r.at("const");
    if (r.contains("enum")) return r.at("enum").at(0);
    const std::string type = r.value("type", "");
    if (type == "number" || type == "integer") {
      if (r.contains("minimum")) return r.at("minimum");
      if (r.contains("maximum")) return r.at("maximum");
      return 0;
    }
    if (type == "array") {
      json a = json::array();
      const std::size_t n = r.value("minItems", 1);
      for (std::size_t k = 0; k < n; ++k)
        a.push_back(r.at("items").is_array() ? sample(r.at("items").at(k)) : sample(r.at("items")));
      return a;
    }
    if (type == "object") return json::object();
    return "text";
  }

  static bool is_object_schema(const json& s) { return s.value("type", "") == "object" || s.contains("properties"); }

  // A base whose value at `ptr` has the keys of this object branch: its required ones, and no others.
  const json* base_with_branch(const std::string& ptr, const json& branch) const {
    const json::json_pointer p(ptr);
    for (const auto& b : bases_) {
      if (!b.contains(p) || !b.at(p).is_object()) continue;
      const json& v = b.at(p);
      bool fits = true;
      for (const auto& r : branch.value("required", json::array())) fits = fits && v.contains(r.get<std::string>());
      const json props = branch.value("properties", json::object());
      for (const auto& [key, value] : v.items()) fits = fits && props.contains(key);
      if (fits) return &b;
    }
    return nullptr;
  }

  // The property's default written out against the property left out (a key of an object only).
  void check_default(const json& base, const std::string& ptr, const json& value) {
    const json::json_pointer p(ptr);
    if (!same_ || !base.contains(p.parent_pointer()) || !base.at(p.parent_pointer()).is_object()) return;
    json with = base, without = base;
    with[p] = value;
    without[p.parent_pointer()].erase(p.back());
    if (!schema_accepts(with) || !schema_accepts(without)) return;  // a default another rule refuses here
    ++defaults_checked_;
    if (!same_(with, without)) default_mismatches_.push_back({ptr, value.dump(), true, true, "not the engine's default"});
  }

  // One property: every check its schema allows, at the instance `ptr` of `base`.
  void check_value(const json& base, const std::string& ptr, const std::string& pattern, const json& schema) {
    const json& s = resolve(schema);
    if (s.contains("default")) check_default(base, ptr, s.at("default"));
    // A oneOf of value shapes (not an object's oneOf of required fields, which the engine checks by itself).
    if (s.contains("oneOf") && !s.contains("type") && !s.contains("properties")) {
      for (const auto& branch : s.at("oneOf")) {
        if (is_object_schema(resolve(branch))) {  // walked on an instance of that shape, from any base
          if (const auto* holder = base_with_branch(ptr, resolve(branch))) check_object(*holder, ptr, pattern, resolve(branch));
          else uncovered_.push_back(pattern + " (a oneOf branch with " + resolve(branch).value("required", json::array()).dump() + ")");
          continue;
        }
        json start = base;
        start[json::json_pointer(ptr)] = sample(branch);
        if (!schema_accepts(start)) {
          mismatches_.push_back({ptr, sample(branch).dump() + " (sample of a oneOf branch)", false, true, ""});
          continue;
        }
        check_value(start, ptr, pattern, branch);
      }
      return;
    }
    if (s.contains("const")) return expect_same(base, ptr, s.at("const"));
    if (s.contains("enum")) {
      for (const auto& v : s.at("enum")) expect_same(base, ptr, v);
      return expect_same(base, ptr, "not_one_of_them");
    }
    const std::string type = s.value("type", "");
    if (type == "number") return check_number(base, ptr, s);
    if (type == "integer") return check_integer(base, ptr, s);
    if (type == "boolean") {
      expect_same(base, ptr, true);
      expect_same(base, ptr, false);
      return expect_same(base, ptr, "true");
    }
    if (type == "string") return expect_same(base, ptr, 5);
    if (type == "array") return check_array(base, ptr, pattern, s);
    if (type == "object" || s.contains("properties") || s.contains("allOf")) return check_object(base, ptr, pattern, s);
  }

  void check_array(const json& base, const std::string& ptr, const std::string& pattern, const json& s) {
    const json& instance = base.at(json::json_pointer(ptr));
    if (s.contains("minItems") && s.at("minItems").get<std::size_t>() > 0 && instance.is_array() && !instance.empty()) {
      json shorter = instance;
      shorter.erase(shorter.size() - 1);
      if (shorter.size() < s.at("minItems").get<std::size_t>()) expect_same(base, ptr, shorter);
    }
    if (s.contains("maxItems") && instance.is_array() && !instance.empty()) {
      json longer = instance;
      longer.push_back(instance.back());
      expect_same(base, ptr, longer);
    }
    expect_same(base, ptr, "text");
    if (!s.contains("items")) return;
    const json& items = s.at("items");
    if (items.is_array()) {
      for (std::size_t k = 0; k < items.size(); ++k)
        property(base, ptr + "/" + std::to_string(k), pattern + "/" + std::to_string(k), items[k]);
    } else {
      property(base, ptr + "/0", pattern + "/*", items);
    }
  }

  void check_object(const json& base, const std::string& ptr, const std::string& pattern, const json& s) {
    // allOf parts add their properties and required fields; additionalProperties is this schema's own.
    std::vector<const json*> parts = {&s};
    if (s.contains("allOf"))
      for (const auto& p : s.at("allOf")) parts.push_back(&resolve(p));
    for (const json* part : parts)
      for (const auto& req : part->contains("required") ? part->at("required") : kNone) {
        const std::string key = req.get<std::string>();
        if (base.at(json::json_pointer(ptr)).contains(key)) expect_same(base, ptr + "/" + key, json());
      }
    const json extra = s.value("additionalProperties", json(true));
    if (extra.is_boolean() && !extra.get<bool>()) expect_same(base, ptr + "/zz_unknown_field", 1);
    if (extra.is_object()) {
      expect_same(base, ptr + "/zz_unknown_field", 1);  // not of the additionalProperties' type
      const json& instance = base.at(json::json_pointer(ptr));
      if (instance.is_object() && !instance.empty()) property(base, ptr + "/" + instance.begin().key(), pattern + "/*", extra);
      else walk_at(pattern + "/*", extra);
    }
    for (const json* part : parts)
      for (const auto& [key, sub] : (part->contains("properties") ? part->at("properties") : kNone).items())
        property(base, ptr + "/" + key, pattern + "/" + key, sub);
  }

  void walk_object(const json& schema, const std::string& pattern) { walk_at(pattern, schema); }

  // The property's instance in this base if it holds one, else in the first base that does.
  void property(const json& base, const std::string& ptr, const std::string& pattern, const json& schema) {
    if (base.contains(json::json_pointer(ptr))) check_value(base, ptr, pattern, schema);
    else walk_at(pattern, schema);
  }

  void walk_at(const std::string& pattern, const json& schema) {
    if (!seen_.insert(pattern + " " + schema.dump()).second) return;
    const auto where = find(pattern);
    if (!where) {
      uncovered_.push_back(pattern);
      return;
    }
    check_value(where->first, where->second, pattern, schema);
  }

  json schema_json_;
  valijson::Schema schema_;
  Parse parse_;
  std::vector<json> bases_;
  std::vector<EngineOnlyRule> engine_only_;
  std::vector<Mismatch> mismatches_;
  std::vector<std::string> uncovered_;
  std::set<std::string> seen_;
  std::size_t checks_ = 0;
  Same same_;
  std::vector<Mismatch> default_mismatches_;
  std::size_t defaults_checked_ = 0;
};

}  // namespace millkin::testing
