#define VALIJSON_USE_EXCEPTIONS 1
#include "server/schema_validator.hpp"

#include <fstream>
#include <stdexcept>

// valijson's json_pointer.hpp trips GCC 12's false -Wrestrict positive (GCC bug 105329) inside library
// code. (Its std::regex's -Wmaybe-uninitialized under the sanitizers is silenced centrally.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>
#pragma GCC diagnostic pop

namespace millkin::server {

namespace {

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read schema " + file.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error("schema " + file.string() + " is not valid JSON: " + e.what());
  }
}

std::string escape_token(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

// valijson adds a wrapper error for each parent of a failing value; the leaf error says it all.
bool is_wrapper(const std::string& description) {
  static const char* const kWrappers[] = {
      "Failed to validate against schema associated with property name",
      "Failed to validate item #",
      "Failed to validate against child schema",
      "Failed to validate against any child schemas allowed by anyOf",
      "Failed to validate against any schemas",
      "Failed to validate against exactly one child schema",
  };
  for (const char* w : kWrappers)
    if (description.rfind(w, 0) == 0) return true;
  return false;
}

}  // namespace

std::string context_to_pointer(const std::vector<std::string>& context) {
  std::string pointer;
  for (const auto& c : context) {
    if (c == "<root>") continue;
    std::string token = c;
    if (token.size() >= 2 && token.front() == '[' && token.back() == ']') token = token.substr(1, token.size() - 2);
    pointer += '/';
    pointer += escape_token(token);
  }
  return pointer;
}

SchemaValidator SchemaValidator::from_file(const std::filesystem::path& file) {
  SchemaValidator v;
  v.document_ = read_json_file(file);
  v.schema_ = std::make_unique<valijson::Schema>();
  const std::filesystem::path dir = file.parent_path();
  valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
  valijson::adapters::NlohmannJsonAdapter adapter(v.document_);
  auto fetch = [dir](const std::string& uri) -> const nlohmann::json* {
    const std::string path = uri.substr(0, uri.find('#'));
    if (path.find("://") != std::string::npos) throw std::runtime_error("remote schema " + uri + " is not fetched");
    return new nlohmann::json(read_json_file(dir / path));
  };
  auto free_doc = [](const nlohmann::json* doc) { delete doc; };
  try {
    parser.populateSchema(adapter, *v.schema_, fetch, free_doc);
  } catch (const std::exception& e) {
    throw std::runtime_error("schema " + file.string() + " is not a usable JSON Schema: " + e.what());
  }
  return v;
}

SchemaValidator::SchemaValidator(SchemaValidator&&) noexcept = default;
SchemaValidator& SchemaValidator::operator=(SchemaValidator&&) noexcept = default;
SchemaValidator::~SchemaValidator() = default;

std::vector<FieldError> SchemaValidator::validate(const nlohmann::json& spec) const {
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(spec);
  std::vector<FieldError> errors;
  if (validator.validate(*schema_, target, &results)) return errors;
  for (const auto& e : results) {
    if (is_wrapper(e.description)) continue;
    std::string pointer = context_to_pointer(e.context);
    // Point an unknown field's error at the field itself.
    const std::string unknown_marker = "or 'additionalProperties' constraints: '";
    if (auto at = e.description.find(unknown_marker); at != std::string::npos) {
      std::string name = e.description.substr(at + unknown_marker.size());
      if (auto end = name.rfind("'."); end != std::string::npos) name.resize(end);
      std::string field = pointer;
      field += '/';
      field += escape_token(name);
      errors.push_back({field, "unknown field '" + name + "' (not in the schema)"});
      continue;
    }
    errors.push_back({pointer, e.description});
  }
  if (errors.empty()) errors.push_back({"", "does not conform to the input schema"});
  return errors;
}

}  // namespace millkin::server
