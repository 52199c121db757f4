// Scene parsing: a valid scene parses; every bad field is reported by its JSON pointer with the limit.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "dem/dem_process.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

nlohmann::json valid_scene() {
  return nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 5e8, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7800}},
    "interactions": [{"materials": ["glass", "glass"], "restitution": 0.5, "friction": 0.5},
                     {"materials": ["glass", "steel"], "restitution": 0.6, "friction": 0.3, "rolling_friction": 0.01},
                     {"materials": ["steel", "steel"], "restitution": 0.8, "friction": 0.2}],
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 0.7},
                {"diameter": 0.001, "spread": 0.05, "material": "glass", "mass_fraction": 0.3}],
    "bed": {"size": [0.03, 0.03], "mass": 0.01, "seed": 3, "plate_material": "steel"},
    "ball": {"diameter": 0.01, "material": "steel", "speed": 2.0}
  })");
}

// The pointers reported for a spec, or {"ok"} when it parses.
std::vector<std::string> pointers(const nlohmann::json& spec) {
  try {
    validate_spec(spec);
  } catch (const ValidationError& e) {
    std::vector<std::string> p;
    for (const auto& f : e.errors()) p.push_back(f.pointer + " " + f.reason);
    return p;
  }
  return {"ok"};
}

bool names(const std::vector<std::string>& reported, const std::string& pointer) {
  for (const auto& r : reported)
    if (r.rfind(pointer + " ", 0) == 0) return true;
  return false;
}

TEST(Scene, ValidSceneParsesWithDefaults) {
  const Scene s = parse_scene(valid_scene());
  ASSERT_EQ(s.materials.size(), 2u);
  ASSERT_EQ(s.classes.size(), 2u);
  EXPECT_DOUBLE_EQ(s.classes[1].spread, 0.05);
  EXPECT_TRUE(s.bed.periodic);
  EXPECT_EQ(s.contact.model, NormalModel::Hertz);
  EXPECT_DOUBLE_EQ(s.pair(0, 1).rolling_friction, 0.01);
  EXPECT_DOUBLE_EQ(s.pair(1, 0).restitution, 0.6);
  EXPECT_DOUBLE_EQ(s.gravity[2], -9.81);
  ASSERT_TRUE(s.ball.point.has_value());
  EXPECT_DOUBLE_EQ((*s.ball.point)[0], 0.015);
}

TEST(Scene, EachBadFieldIsNamedByItsPointer) {
  struct Case {
    std::string what, pointer;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Case> cases = {
      {"negative modulus", "/materials/glass/youngs_modulus", [](auto& j) { j["materials"]["glass"]["youngs_modulus"] = -1; }},
      {"poisson above 0.5", "/materials/steel/poisson_ratio", [](auto& j) { j["materials"]["steel"]["poisson_ratio"] = 0.7; }},
      {"restitution 0", "/interactions/0/restitution", [](auto& j) { j["interactions"][0]["restitution"] = 0; }},
      {"unknown material", "/interactions/1/materials/1", [](auto& j) { j["interactions"][1]["materials"][1] = "gold"; }},
      {"missing pair", "/interactions", [](auto& j) { j["interactions"].erase(1); }},
      {"diameter string", "/classes/0/diameter", [](auto& j) { j["classes"][0]["diameter"] = "2 mm"; }},
      {"spread too wide", "/classes/1/spread", [](auto& j) { j["classes"][1]["spread"] = 0.5; }},
      {"fractions sum", "/classes", [](auto& j) { j["classes"][0]["mass_fraction"] = 0.9; }},
      {"unknown field", "/bed/colour", [](auto& j) { j["bed"]["colour"] = "red"; }},
      {"unknown top field", "/bedd", [](auto& j) { j["bedd"] = 1; }},
      {"box too small", "/bed/size/0", [](auto& j) { j["bed"]["size"][0] = 0.012; }},
      {"both mass and height", "/bed", [](auto& j) { j["bed"]["height"] = 0.01; }},
      {"bad boundaries", "/bed/boundaries", [](auto& j) { j["bed"]["boundaries"] = "open"; }},
      {"ball speed and drop", "/ball", [](auto& j) { j["ball"]["drop_height"] = 0.2; }},
      {"ball material", "/ball/material", [](auto& j) { j["ball"].erase("material"); }},
      {"contact model", "/contact_model/type", [](auto& j) { j["contact_model"] = {{"type", "jkr"}}; }},
      {"linear needs stiffness", "/contact_model/stiffness", [](auto& j) { j["contact_model"] = {{"type", "linear_spring_dashpot"}}; }},
      {"max_steps 0", "/end/max_steps", [](auto& j) { j["end"] = {{"max_steps", 0}}; }},
      {"history_every", "/record/history_every", [](auto& j) { j["record"] = {{"history_every", 0}}; }},
      {"impact_record not a bool", "/record/impact_record", [](auto& j) { j["record"] = {{"impact_record", "yes"}}; }},
      {"impact_record without events", "/record/events", [](auto& j) {
         j["record"] = {{"events", false}, {"event_table", false}, {"aggregates", false}, {"impact_record", true}};
       }},
      {"dt above the limit", "/time_step/dt", [](auto& j) { j["time_step"] = {{"dt", 1e-3}}; }},
      {"missing bed file", "/bed/from_file", [](auto& j) {
         j["bed"].erase("mass");
         j["bed"]["from_file"] = "/nonexistent/bed.txt";
       }},
  };
  for (const auto& c : cases) {
    nlohmann::json j = valid_scene();
    c.edit(j);
    const auto reported = pointers(j);
    EXPECT_TRUE(names(reported, c.pointer)) << c.what << ": expected " << c.pointer << ", got "
                                            << ::testing::PrintToString(reported);
  }
  EXPECT_EQ(pointers(valid_scene()), std::vector<std::string>{"ok"});
}

TEST(Scene, RefusedTimeStepGivesTheNumbers) {
  nlohmann::json j = valid_scene();
  j["time_step"] = {{"dt", 1e-3}};
  try {
    validate_spec(j);
    FAIL() << "dt 1e-3 accepted";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    const std::string& r = e.errors()[0].reason;
    const auto lim = scene_time_step_limit(parse_scene(valid_scene()));
    EXPECT_NE(r.find("Rayleigh time"), std::string::npos) << r;
    EXPECT_NE(r.find("contact time"), std::string::npos) << r;
    std::ostringstream limit;
    limit << lim.limit;
    EXPECT_NE(r.find(limit.str()), std::string::npos) << r;
  }
  j["time_step"]["check"] = false;
  EXPECT_NO_THROW(validate_spec(j));
}

TEST(TimeStep, AutomaticIsMinOfRayleighAndContactFractions) {
  const Scene s = parse_scene(valid_scene());
  const auto L = scene_time_step_limit(s);
  // Smallest particle: 1 mm class with 5% spread, radius 0.475 mm, glass.
  const double tR = rayleigh_time(0.5e-3 * 0.95, s.materials[0].props);
  EXPECT_DOUBLE_EQ(L.rayleigh_time, tR);
  EXPECT_DOUBLE_EQ(L.limit, std::min(0.2 * L.rayleigh_time, L.contact_time / 50.0));
  // Rayleigh time formula: pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
  const double G = 5e8 / 2.4;
  EXPECT_NEAR(tR, 3.14159265358979 * 0.475e-3 * std::sqrt(2500 / G) / (0.1631 * 0.2 + 0.8766), 1e-15);
}

// A bed too large for the server is refused before anything is allocated, with what it would cost
// (issue 11 finding 4: a 10^7-particle job was accepted in 10 ms and grew past 1.2 GB).
TEST(SceneValidation, ABedOfTenMillionParticlesIsRefusedWithItsEstimate) {
  auto j = valid_scene();
  j["classes"] = {{{"diameter", 0.001}, {"material", "glass"}, {"mass_fraction", 1.0}}};
  const double one = 2500.0 * 3.14159265358979 / 6.0 * 1e-9;  // kg per 1 mm glass sphere
  j["bed"]["mass"] = 1e7 * one;
  j["bed"]["size"] = {1.0, 1.0};
  const auto p = pointers(j);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("/bed ", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("10000000 particles"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("11.3 GB"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("at most 2000000"), std::string::npos) << p[0];
  j["bed"]["mass"] = 1e5 * one;  // 10^5 particles: fine
  EXPECT_EQ(pointers(j), std::vector<std::string>{"ok"});
}

}  // namespace
}  // namespace millkin::dem
