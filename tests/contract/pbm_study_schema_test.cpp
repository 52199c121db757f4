// api/schemas/pbm.schema.json and study.schema.json against parse_pbm_spec and parse_study_spec, property by
// property at the boundary values (tests/contract/schema_walk.hpp), as dem_impact_schema_test.cpp does.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pbm/spec.hpp"
#include "schema_walk.hpp"
#include "study/study_spec.hpp"

namespace millkin::testing {
namespace {

json load(const std::string& relative) {
  std::ifstream in(std::filesystem::path(MILLKIN_SOURCE_DIR) / relative);
  return json::parse(in);
}

void expect_agreement(SchemaWalk& walk, const std::vector<json>& bases, const std::function<void(const json&)>& parse) {
  for (const auto& b : bases) {
    ASSERT_TRUE(walk.schema_accepts(b)) << b.dump();
    ASSERT_NO_THROW(parse(b)) << b.dump();
  }
  std::vector<std::string> uncovered;
  std::size_t checks = 0;
  const auto mismatches = walk.run(uncovered, checks);
  EXPECT_TRUE(uncovered.empty()) << "no base spec holds " << ::testing::PrintToString(uncovered);
  for (const auto& m : mismatches)
    ADD_FAILURE() << m.pointer << " = " << m.value << ": schema " << (m.schema_accepts ? "accepts" : "refuses")
                  << ", engine " << (m.engine_accepts ? "accepts" : "refuses: " + m.engine_reason);
  std::cout << checks << " checks\n";
}

std::vector<json> pbm_bases() {
  json tables = json::parse(R"({
    "grid": {"upper_sizes": [0.004, 0.002, 0.001, 0.0005]},
    "breakage_rate": {"form": "table", "S": [1.0, 0.5, 0.2]},
    "breakage_distribution": {"form": "matrix", "b": [[0, 0, 0, 0], [0.5, 0, 0, 0], [0.3, 0.6, 0, 0], [0.2, 0.4, 1.0, 0]]},
    "effectiveness": {"form": "table", "interpolation": "fines_fraction", "fines_class": 2, "power": 2.0,
                      "points": [{"m": [1, 0, 0, 0], "F": [1, 1, 1, 1]}, {"m": [0.5, 0, 0.5, 0], "F": [2, 2, 2, 2]}],
                      "bounds": [0.5, 3.0]},
    "m0": [1, 0, 0, 0], "times": [0, 1, 2],
    "solver": {"method": "cvode", "rtol": 1e-6, "atol": 1e-10, "max_steps": 1000, "jacobian": "difference_quotient",
               "positivity": "constraints", "linear_solver": "eigen_lu"}
  })");
  json split = load("examples/pbm-nonlinear.json");
  split["effectiveness"] = {{"form", "split_power_law"}, {"kappa", 1.0}, {"omega_a", 0.5}, {"omega_d", 1.5}, {"floor", 0.01}};
  split["breakage_distribution"]["delta"] = 0.1;
  split["fit"] = {{"kind", "effectiveness"}, {"max_iterations", 50}, {"residual_scale", "ln_F"},
                  {"observations", {{{"m", split["m0"]}, {"class", 0}, {"F", 1.0}, {"sigma", 0.1},
                                     {"shared", {{{"source", "mono 4 mm"}, {"sigma", 0.05}}}}},
                                    {{"m", split["m0"]}, {"class", 1}, {"F", 1.2}}}}};
  json saturating = load("examples/pbm-nonlinear.json");
  saturating["effectiveness"] = {{"form", "saturating"}, {"kappa", 2.0}, {"omega", 1.0}};
  return {load("examples/pbm-fit.json"), load("examples/pbm-nonlinear.json"), tables, split, saturating,
          load("examples/pbm-linear.json")};
}

TEST(PbmSchemaWalk, EveryPropertyAgreesWithTheEngineAtItsBoundaries) {
  // Rules on sizes, orders and sums that the schema leaves to the engine (the N of the grid, monotone sizes
  // and times, mass balance, the exact path needing a linear problem).
  const std::vector<EngineOnlyRule> engine_only = {
      {"/grid/upper_sizes/*", "strictly decreasing"},   {"/breakage_rate/S", "or N-1 entries"},
      {"/breakage_rate/S/*", "the sink's rate must be 0"}, {"/breakage_distribution/b", "must have N = "},
      {"/breakage_distribution/b/*", "numbers in [0, 1], got"}, {"/breakage_distribution/b/*/*", "must be 0: material"},
      {"/breakage_distribution/b", "sums to"},          {"/breakage_distribution/delta", "outside [0, 1]"},
      {"/effectiveness/fines_class", "must be in [1, "}, {"/effectiveness/points/*/*", "numbers in [0, "},
      {"/effectiveness/omega", "ln(x_1/x_N)"},          {"/effectiveness/omega_a", "ln(x_1/x_N)"},
      {"/effectiveness/omega_d", "ln(x_1/x_N)"},        {"/m0", "numbers in [0, 1], got"},
      {"/m0", "must sum to 1"},                         {"/times/*", "strictly increasing"},
      {"/solver/method", "needs a linear problem"},     {"/fit/observations/*/class", "must be in [0, "},
      {"/fit/observations/*/m", "numbers in [0, 1], got"}, {"/fit/data/times/*", "strictly increasing"},
      {"/fit/data/m", "one row per time"},              {"/fit/data/m/*", "numbers in [0, 1], got"},
      {"/fit/kind", "batch_milling needs Austin"},      {"/grid/top_size", "gives no grid of distinct sizes"},
      {"/fit/observations/*/shared", "must sum to less than sigma"}, {"/fit/observations/*/shared/*/source", "is named twice"},
      {"/fit/observations/*/F", "must be in (0, "}};  // F = 0 refused only under residual_scale ln_F
  SchemaWalk walk(load("api/schemas/pbm.schema.json"), [](const json& s) { pbm::parse_pbm_spec(s); }, pbm_bases(), engine_only);
  expect_agreement(walk, pbm_bases(), [](const json& s) { pbm::parse_pbm_spec(s); });
}

std::vector<json> study_bases() {
  json full = load("examples/study-example.json");
  full["dem"]["particle_material"] = {{"youngs_modulus", 1e9}, {"poisson_ratio", 0.25}, {"density", 2600}};
  full["dem"].update({{"rolling_friction", 0.1}, {"impact_point", "centre"}, {"seed", 5}, {"youngs_modulus_scale", 0.01},
                      {"dt_fraction", 0.5}, {"lateral_scale", 1.0}, {"impacts_per_packing", 2},
                      {"settle_stiffness_scale", 0.2}, {"settle_rest_speed", 0.005},
                      {"settle_contact_fraction_scale", 2.0}, {"bed_cache_dir", "x"}, {"reuse_impacts", false}});
  full["replicates"] = {{"target_se_relative", 0.1}, {"target_se_absolute", 0.0}, {"min", 4}, {"max", 40}};
  full["fit"] = {{"form", "saturating"}, {"kappa0", 1.0}, {"omega0", 1.0}, {"weighted", false}};
  full["executor"] = {{"kind", "slurm"}, {"workers", 2}, {"partition", "batch"}, {"time_limit", "00:30:00"},
                      {"cpus_per_task", 2}, {"max_concurrent", 4}};
  full["breakage"]["rate_form"] = "probability";
  full["breakage"]["contacts"] = {"particle_particle"};
  full["$schema"] = "study.schema.json";
  json by_height = load("examples/study-example.json");
  by_height["dem"].erase("bed_mass");
  by_height["dem"]["bed_height"] = 0.004;
  by_height["breakage"]["energy"] = {{"definition", "elastic_work"}, {"partition", "equal"}};
  by_height["pbm"]["effectiveness"] = {{"bounds", "dem_range"}};
  return {full, by_height, load("examples/study-paper.json"), load("examples/study-slurm-tiny.json")};
}

TEST(StudySchemaWalk, EveryPropertyAgreesWithTheEngineAtItsBoundaries) {
  // Rules on the classes given, fraction sums and orders that the schema leaves to the engine.
  const std::vector<EngineOnlyRule> engine_only = {
      {"/beds/binary/*/coarse", "must be in [0, "},      {"/beds/binary/*/fine", "must be in [0, "},
      {"/beds/binary/*/fine", "must be a finer class"},  {"/beds/*/*/mass_fractions", "one entry per class"},
      {"/beds/*/*/mass_fractions", "must sum to 1"},     {"/beds/ternary/*/mass_fractions", "exactly 3 classes"},
      {"/class_diameters/*", "smaller than the previous"}, {"/replicates/max", "must be >= min"},
      {"/replicates/max", "must allow"},                 {"/dem/impacts_per_packing", "must allow"},
      {"/replicates/target_se_relative", "one of target_se_relative or target_se_absolute"}};
  SchemaWalk walk(load("api/schemas/study.schema.json"), [](const json& s) { study::parse_study_spec(s); }, study_bases(),
                  engine_only);
  expect_agreement(walk, study_bases(), [](const json& s) { study::parse_study_spec(s); });
}

}  // namespace
}  // namespace millkin::testing
