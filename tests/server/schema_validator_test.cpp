#include <gtest/gtest.h>

#include <fstream>

#include "harness.hpp"
#include "server/schema_validator.hpp"

namespace millkin::server::testing {
namespace {

std::map<std::string, std::string> errors_by_pointer(const std::vector<FieldError>& errors) {
  std::map<std::string, std::string> m;
  for (const auto& e : errors) m[e.pointer] = e.reason;
  return m;
}

TEST(SchemaValidator, ReportsEveryBadFieldByPointer) {
  const auto v = SchemaValidator::from_file(std::filesystem::path(MILLKIN_TEST_SCHEMA_DIR) / "echo.schema.json");
  EXPECT_TRUE(v.validate(nlohmann::json::parse(R"({"values": [1, 2], "scale": 3})")).empty());
  const auto e = errors_by_pointer(v.validate(nlohmann::json::parse(R"({"values": [1, true], "scale": -1, "x": 0})")));
  EXPECT_EQ(e.size(), 3u);
  EXPECT_TRUE(e.count("/values/1"));
  EXPECT_TRUE(e.count("/scale"));
  EXPECT_EQ(e.at("/x"), "unknown field 'x' (not in the schema)");
  const auto missing = v.validate(nlohmann::json::parse("{}"));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_NE(missing[0].reason.find("values"), std::string::npos);
}

TEST(SchemaValidator, ResolvesRelativeReferencesAndRefusesBadSchemas) {
  TempDir dir;
  std::ofstream(dir.path() / "part.json") << R"({"type": "integer", "maximum": 3})";
  std::ofstream(dir.path() / "main.json") << R"({"type": "object", "properties": {"n": {"$ref": "part.json"}}})";
  const auto v = SchemaValidator::from_file(dir.path() / "main.json");
  EXPECT_TRUE(v.validate(nlohmann::json::parse(R"({"n": 2})")).empty());
  EXPECT_EQ(v.validate(nlohmann::json::parse(R"({"n": 4})")).at(0).pointer, "/n");
  std::ofstream(dir.path() / "broken.json") << "{";
  EXPECT_THROW(SchemaValidator::from_file(dir.path() / "broken.json"), std::runtime_error);
  EXPECT_THROW(SchemaValidator::from_file(dir.path() / "absent.json"), std::runtime_error);
}

TEST(SchemaValidator, ContextBecomesAnEscapedJsonPointer) {
  EXPECT_EQ(context_to_pointer({"<root>", "[grid]", "[3]"}), "/grid/3");
  EXPECT_EQ(context_to_pointer({"<root>", "[a/b]", "[m~n]"}), "/a~1b/m~0n");
  EXPECT_EQ(context_to_pointer({"<root>"}), "");
}

}  // namespace
}  // namespace millkin::server::testing
