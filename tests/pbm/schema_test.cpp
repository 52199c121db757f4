// api/schemas/pbm.schema.json and the C++ validation agree: the examples pass both, bad fields fail both.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include "common/validation.hpp"
#include "pbm/spec.hpp"

namespace millkin::pbm {
namespace {

using nlohmann::json;

json load(const std::string& relative) {
  std::ifstream in(std::filesystem::path(MILLKIN_SOURCE_DIR) / relative);
  return json::parse(in);
}

class PbmSchema : public ::testing::Test {
 protected:
  void SetUp() override {
    const json document = load("api/schemas/pbm.schema.json");
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(document);
    parser.populateSchema(adapter, schema_);
  }
  bool schema_accepts(const json& spec) const {
    valijson::Validator validator;
    valijson::adapters::NlohmannJsonAdapter adapter(spec);
    return validator.validate(schema_, adapter, nullptr);
  }
  static bool cpp_accepts(const json& spec) {
    try {
      parse_pbm_spec(spec);
      return true;
    } catch (const ValidationError&) {
      return false;
    }
  }
  valijson::Schema schema_;
};

TEST_F(PbmSchema, ExamplesAreValidForBoth) {
  for (const char* name : {"examples/pbm-nonlinear.json", "examples/pbm-linear.json", "examples/pbm-fit.json"}) {
    const json spec = load(name);
    EXPECT_TRUE(schema_accepts(spec)) << name;
    EXPECT_TRUE(cpp_accepts(spec)) << name;
  }
}

TEST_F(PbmSchema, BadFieldsAreRefusedByBoth) {
  const json base = load("examples/pbm-nonlinear.json");
  const std::vector<std::pair<std::string, json>> cases = {
      {"/grid/classes", 1001},          {"/grid/ratio", 1.0},          {"/breakage_rate/A", -1.0},
      {"/breakage_distribution/phi", 2}, {"/effectiveness/kappa", 4.01}, {"/effectiveness/omega", 3.5},
      {"/solver/rtol", 0.5},            {"/solver/method", "rk4"},       {"/unknown", 1},
      {"/effectiveness/form", "magic"}, {"/m0/0", -0.5},                 {"/times/0", -1.0}};
  for (const auto& [pointer, value] : cases) {
    json spec = base;
    spec[json::json_pointer(pointer)] = value;
    EXPECT_FALSE(schema_accepts(spec)) << pointer;
    EXPECT_FALSE(cpp_accepts(spec)) << pointer;
  }
}

TEST_F(PbmSchema, SplitPowerLawAgreesWithTheEngine) {
  json spec = load("examples/pbm-nonlinear.json");
  spec["effectiveness"] = {{"form", "split_power_law"}, {"kappa", 1.0}, {"omega_a", 0.5}, {"omega_d", 1.5}};
  EXPECT_TRUE(schema_accepts(spec));
  EXPECT_TRUE(cpp_accepts(spec));
  const std::vector<std::pair<std::string, json>> cases = {{"kappa", 4.5},   {"omega_a", -0.1}, {"omega_d", 3.5},
                                                           {"floor", 0.0},   {"omega", 1.0},    {"omega_d", nullptr}};
  for (const auto& [field, value] : cases) {
    json bad = spec;
    if (value.is_null()) bad["effectiveness"].erase(field);
    else bad["effectiveness"][field] = value;
    EXPECT_FALSE(schema_accepts(bad)) << field;
    EXPECT_FALSE(cpp_accepts(bad)) << field;
  }
}

// The bound on F in every form that takes one: valid values pass both, each broken limit fails both.
TEST_F(PbmSchema, EffectivenessBoundsAgreeWithTheEngine) {
  const json base = load("examples/pbm-nonlinear.json");
  const std::vector<json> forms = {
      {{"form", "power_law"}, {"kappa", 1.0}, {"omega", 1.0}},
      {{"kappa", 1.0}, {"omega", 1.0}},  // power law by default
      {{"form", "split_power_law"}, {"kappa", 1.0}, {"omega_a", 0.5}, {"omega_d", 1.5}},
      {{"form", "saturating"}, {"kappa", 2.0}, {"omega", 1.0}},
      {{"form", "table"}, {"points", json::array({{{"m", base["m0"]}, {"F", std::vector<double>(16, 2.0)}}})}}};
  const std::vector<json> good = {json::array({0.04, 6.9}), json::array({1.0, 1.0}), json::array({1e-9, 1e6})};
  const std::vector<json> bad = {json::array({0.0, 2.0}),  json::array({1.5, 2.0}), json::array({0.5, 0.9}),
                                 json::array({0.5, 2e6}),  json::array({0.5}),      json::array({0.5, 2.0, 3.0}),
                                 json::array({"0.5", 2.0}), json(0.5)};
  for (const auto& form : forms) {
    for (const auto& b : good) {
      json spec = base;
      spec["effectiveness"] = form;
      spec["effectiveness"]["bounds"] = b;
      EXPECT_TRUE(schema_accepts(spec)) << spec["effectiveness"].dump();
      EXPECT_TRUE(cpp_accepts(spec)) << spec["effectiveness"].dump();
    }
    for (const auto& b : bad) {
      json spec = base;
      spec["effectiveness"] = form;
      spec["effectiveness"]["bounds"] = b;
      EXPECT_FALSE(schema_accepts(spec)) << spec["effectiveness"].dump();
      EXPECT_FALSE(cpp_accepts(spec)) << spec["effectiveness"].dump();
    }
  }
  json none = base;
  none["effectiveness"] = {{"form", "none"}, {"bounds", json::array({0.5, 2.0})}};  // F = 1: a bound means nothing
  EXPECT_FALSE(schema_accepts(none));
  EXPECT_FALSE(cpp_accepts(none));
}

}  // namespace
}  // namespace millkin::pbm
