#pragma once
// JSON Schema (draft-07) validation of submitted specs with valijson, reporting each bad field by its
// JSON pointer: the same schema files in api/schemas/ serve the server, the OpenAPI document and the tests.
#include <filesystem>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"

namespace valijson {
class Schema;
}

namespace millkin::server {

class SchemaValidator {
 public:
  // Parses the schema; relative "$ref"s to other files resolve next to it. Throws std::runtime_error
  // when the file cannot be read or is not a valid schema.
  static SchemaValidator from_file(const std::filesystem::path& file);
  SchemaValidator(SchemaValidator&&) noexcept;
  SchemaValidator& operator=(SchemaValidator&&) noexcept;
  ~SchemaValidator();

  const nlohmann::json& document() const { return document_; }
  // Every violation, leaf-most first; empty when the spec conforms.
  std::vector<FieldError> validate(const nlohmann::json& spec) const;

 private:
  SchemaValidator() = default;
  nlohmann::json document_;
  std::unique_ptr<valijson::Schema> schema_;
};

// "<root>", "[grid]", "[3]" (valijson's context) -> "/grid/3" (RFC 6901).
std::string context_to_pointer(const std::vector<std::string>& context);

}  // namespace millkin::server
