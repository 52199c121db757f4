// A settled bed is named by the standard FNV-1a 64 of its definition (dem/bed.cpp: bed_hash): here against a
// hash written out from the published parameters, not the engine's function (format 3 and older started from
// an offset basis one digit short, 1469598103934665603).
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dem/bed.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

std::string standard_fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

TEST(BedHash, IsTheStandardFnv1aOfTheDefinition) {
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/dem-impact-small.json");
  const Scene s = parse_scene(nlohmann::json::parse(in));
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const std::string definition = bed_definition(s, dt);
  EXPECT_EQ(bed_hash(s, dt), standard_fnv1a64_hex(definition));
}

}  // namespace
}  // namespace millkin::dem
