// api/schemas/study.schema.json against the examples and against the C++ validation on bad specs.
#include <fstream>

#include <gtest/gtest.h>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include "common/validation.hpp"
#include "study/study_spec.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

nlohmann::json load(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class StudySchema : public ::testing::Test {
 protected:
  void SetUp() override {
    schema_json_ = load(std::string(MILLKIN_SOURCE_DIR) + "/api/schemas/study.schema.json");
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(schema_json_);
    parser.populateSchema(adapter, schema_);
  }
  bool valid(const nlohmann::json& doc) {
    valijson::Validator validator;
    valijson::adapters::NlohmannJsonAdapter adapter(doc);
    return validator.validate(schema_, adapter, nullptr);
  }
  static bool engine_accepts(const nlohmann::json& doc) {
    try {
      parse_study_spec(doc);
      return true;
    } catch (const ValidationError&) {
      return false;
    }
  }
  nlohmann::json schema_json_;
  valijson::Schema schema_;
};

TEST_F(StudySchema, ExamplesAreValidForBothTheSchemaAndTheEngine) {
  for (const char* name : {"study-example.json", "study-paper.json", "study-paper-standard.json",
                           "study-paper-standard-binary.json", "study-slurm-tiny.json"}) {
    const auto doc = load(std::string(MILLKIN_SOURCE_DIR) + "/examples/" + name);
    EXPECT_TRUE(valid(doc)) << name;
    EXPECT_TRUE(engine_accepts(doc)) << name;
  }
  EXPECT_TRUE(valid(testing::small_study()));
}

TEST_F(StudySchema, SchemaAndEngineRefuseTheSameBadFields) {
  std::vector<nlohmann::json> bad;
  auto j = testing::small_study();
  j["surprise"] = 1;
  bad.push_back(j);
  j = testing::small_study();
  j["breakage"]["f_mat"] = 0.0;
  bad.push_back(j);
  j = testing::small_study();
  j["dem"]["fidelity"] = "ultra";
  bad.push_back(j);
  j = testing::small_study();
  j["dem"]["bed_height"] = 0.01;  // both mass and height
  bad.push_back(j);
  j = testing::small_study();
  j["beds"]["binary"][0]["fines_fractions"] = {0.0};
  bad.push_back(j);
  j = testing::small_study();
  j["breakage"]["contacts"] = {"ball_ball"};
  bad.push_back(j);
  j = testing::small_study();
  j["fit"] = {{"form", "cubic"}};
  bad.push_back(j);
  j = testing::small_study();
  j["fit"] = {{"form", "saturating"}, {"kappa0", -1.0}};  // the saturating form needs kappa >= 0
  bad.push_back(j);
  // What runs where is the host's: no program or path in a spec (issue 11), nothing that could break a
  // #SBATCH line.
  for (const char* host_only : {"submit_command", "queue_command", "cancel_command", "millkin_run", "work_dir"}) {
    j = testing::small_study();
    j["executor"] = {{"kind", "slurm"}, {host_only, "id > /tmp/x; exit 3 #"}};
    bad.push_back(j);
  }
  for (const char* time_limit : {"00:30:00\n#SBATCH --uid=0", "1:00:00'", "1:60:00", "soon"}) {
    j = testing::small_study();
    j["executor"] = {{"kind", "slurm"}, {"time_limit", time_limit}};
    bad.push_back(j);
  }
  for (const char* partition : {"batch\n#SBATCH --uid=0", "a'b", "a b", ""}) {
    j = testing::small_study();
    j["executor"] = {{"kind", "slurm"}, {"partition", partition}};
    bad.push_back(j);
  }
  for (std::size_t k = 0; k < bad.size(); ++k) {
    EXPECT_FALSE(valid(bad[k])) << "case " << k;
    EXPECT_FALSE(engine_accepts(bad[k])) << "case " << k;
  }
}

// /pbm/effectiveness takes only the bound on F, in the same forms for the schema and the engine.
TEST_F(StudySchema, PbmBoundsAgreeWithTheEngine) {
  auto j = testing::small_study();
  j["pbm"] = nlohmann::json::parse(R"({
    "grid": {"top_size": 0.0056, "ratio": 1.4142135623730951, "classes": 10},
    "breakage_rate": {"form": "austin", "A": 0.5, "alpha": 1.0},
    "breakage_distribution": {"form": "austin", "phi": 0.6, "gamma": 1.0, "beta": 3.5},
    "m0": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0], "times": [0, 1]})");
  for (const nlohmann::json& good : {nlohmann::json("dem_range"), nlohmann::json("none"), nlohmann::json({0.04, 6.9}),
                                     nlohmann::json({1.0, 1.0})}) {
    j["pbm"]["effectiveness"] = {{"bounds", good}};
    EXPECT_TRUE(valid(j)) << good;
    EXPECT_TRUE(engine_accepts(j)) << good;
  }
  j["pbm"]["effectiveness"] = nlohmann::json::object();
  EXPECT_TRUE(valid(j));
  EXPECT_TRUE(engine_accepts(j));
  for (const nlohmann::json& bad : {nlohmann::json("measured"), nlohmann::json({0.0, 2.0}), nlohmann::json({0.5, 0.9}),
                                    nlohmann::json({0.5, 2e6}), nlohmann::json::array({0.5}), nlohmann::json(2.0)}) {
    j["pbm"]["effectiveness"] = {{"bounds", bad}};
    EXPECT_FALSE(valid(j)) << bad;
    EXPECT_FALSE(engine_accepts(j)) << bad;
  }
  j["pbm"]["effectiveness"] = {{"form", "power_law"}, {"kappa", 1.0}, {"omega", 1.0}};
  EXPECT_FALSE(valid(j));
  EXPECT_FALSE(engine_accepts(j));
  j["pbm"].erase("effectiveness");
  j["pbm"]["fit"] = {{"kind", "effectiveness"}};
  EXPECT_FALSE(valid(j));
  EXPECT_FALSE(engine_accepts(j));
}

}  // namespace
}  // namespace millkin::study
