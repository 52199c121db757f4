// api/schemas/dem-impact.schema.json against the engine's reader (parse_scene), property by property at
// the boundary values (tests/contract/schema_walk.hpp): a range, an enum or a required field cannot drift.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "dem/scene.hpp"
#include "schema_walk.hpp"

namespace millkin::testing {
namespace {

json load(const std::string& relative) {
  std::ifstream in(std::filesystem::path(MILLKIN_SOURCE_DIR) / relative);
  return json::parse(in);
}

// Valid specs that between them hold every property of the schema.
std::vector<json> bases() {
  // Mass fractions, a bed by mass, side walls, every optional section filled in.
  json full = json::parse(R"({
    "$schema": "dem-impact.schema.json", "description": "every optional section",
    "materials": {"glass": {"youngs_modulus": 5e8, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7800}},
    "interactions": [{"materials": ["glass", "steel"], "restitution": 0.6, "friction": 0.3, "rolling_friction": 0.01}],
    "interaction_default": {"restitution": 0.5, "friction": 0.5, "rolling_friction": 0.0},
    "classes": [{"diameter": 0.002, "spread": 0.05, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.03, 0.03], "boundaries": "walls", "mass": 0.01, "seed": 3, "plate_material": "steel",
            "wall_material": "steel", "cache_dir": "beds", "cache": false,
            "settle": {"max_time": 1.0, "rest_speed": 0.01, "insertion_solid_fraction": 0.3, "stiffness_scale": 0.5,
                       "contact_fraction_scale": 2.5}},
    "ball": {"diameter": 0.01, "material": "steel", "speed": 2.0, "point": [0.015, 0.015], "impact_seed": 4, "gap": 0.001},
    "gravity": [0, 0, -9.81],
    "contact_model": {"type": "hertz_mindlin", "tangential_stiffness_ratio": 0.3, "clip_normal_force": true},
    "time_step": {"dt": 1e-7, "check": false, "rayleigh_fraction": 0.1, "contact_fraction": 0.01},
    "end": {"max_time": 0.01, "max_steps": 10, "at_rest": false, "ke_fraction": 0.1},
    "record": {"events": true, "event_table": false, "aggregates": true, "history_every": 5, "bins_per_decade": 3,
               "impact_record": true},
    "energy": {"definition": "elastic_work", "partition": "equal"},
    "neighbor": {"skin": 0.2}
  })");
  // Counts, an inline bed, a ball placed exactly, the linear law.
  json counted = json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 5e8, "density": 2500}},
    "interaction_default": {"restitution": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "count": 2}],
    "bed": {"size": [0.03, 0.03], "plate_material": "glass",
            "particles": [[0.01, 0.01, 0.001, 0.001, 0], [0.02, 0.01, 0.001, 0.001, 0]],
            "from_file": ""},
    "ball": {"diameter": 0.01, "material": "glass", "position": [0.015, 0.015, 0.02], "velocity": [0, 0, -2]},
    "contact_model": {"type": "linear_spring_dashpot", "tangential": "linear_spring", "stiffness": 1e5}
  })");
  // By height, a dropped ball at a random point, gravity as a magnitude, energy as a definition only.
  json dropped = load("examples/dem-impact-small.json");
  dropped["ball"].erase("speed");
  dropped["ball"]["drop_height"] = 0.2;
  dropped["ball"]["point"] = "random";
  dropped["gravity"] = 9.81;
  dropped["energy"] = "normal_kinetic";
  // A bed from an earlier job (through the server only).
  json from_job = load("examples/dem-impact-small.json");
  from_job["bed"].erase("height");
  from_job["bed"]["from_job"] = "j-earlier";
  return {full, counted, dropped, load("examples/dem-impact-from-file.json"), from_job};
}

// What the schema's description leaves to the engine (cross-field rules), by pointer and words.
const std::vector<EngineOnlyRule> kEngineOnly = {
    {"/bed/size/*", "two contact ranges"},          // the box against the largest particle and the ball
    {"/bed/particles/*/4", "class must be"},         // a class index below the number of classes
    {"/interactions", "no interaction for materials"},
    {"/record/events", "must be true when"}};       // events are needed by aggregates, event_table, impact_record

TEST(DemImpactSchema, EveryPropertyAgreesWithTheEngineAtItsBoundaries) {
  // The server replaces bed.from_job by that job's settled particles before the engine reads the spec
  // (server/bed_from_job.hpp, tested in tests/server); here by a fixed bed of one particle.
  const auto scene = [](json spec) {
    if (spec.contains("bed") && spec["bed"].is_object() && spec["bed"].contains("from_job")) {
      if (!spec["bed"]["from_job"].is_string()) throw ValidationError(std::vector<FieldError>{{"/bed/from_job", "must be a job id"}});
      spec["bed"].erase("from_job");
      spec["bed"]["particles"] = json::array({json::array({0.01, 0.01, 0.001, 0.001, 0})});
    }
    return dem::parse_scene(spec);
  };
  const auto parse = [&](const json& spec) { scene(spec); };
  SchemaWalk walk(load("api/schemas/dem-impact.schema.json"), parse, bases(), kEngineOnly);
  walk.check_defaults([&](const json& a, const json& b) { return scene(a) == scene(b); });
  for (const auto& b : bases()) {
    ASSERT_TRUE(walk.schema_accepts(b)) << b.dump();
    ASSERT_NO_THROW(parse(b)) << b.dump();
  }
  std::vector<std::string> uncovered;
  std::size_t checks = 0;
  const auto mismatches = walk.run(uncovered, checks);
  EXPECT_TRUE(uncovered.empty()) << "no base spec holds " << ::testing::PrintToString(uncovered);
  EXPECT_GT(checks, 300u);  // the walk reached the whole schema
  for (const auto& m : mismatches)
    ADD_FAILURE() << m.pointer << " = " << m.value << ": schema " << (m.schema_accepts ? "accepts" : "refuses")
                  << ", engine " << (m.engine_accepts ? "accepts" : "refuses: " + m.engine_reason);
  for (const auto& m : walk.default_mismatches())
    ADD_FAILURE() << m.pointer << ": the schema's default " << m.value << " is not the engine's";
  EXPECT_GT(walk.defaults_checked(), 25u);  // every "default" of the schema
  std::cout << checks << " checks, " << walk.defaults_checked() << " defaults\n";
}

}  // namespace
}  // namespace millkin::testing
