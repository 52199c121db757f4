// Paths in a dem-impact spec (issue 11, finding 3): bed.from_file read any server file and bed.cache_dir
// wrote anywhere. Where the host allows no paths in specs (the server) both are refused before anything
// is read; the offline runner (millkin-run) allows them.
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "../common/scoped_host_config.hpp"
#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/dem_process.hpp"
#include "dem/scene.hpp"

namespace millkin::dem {
namespace {

namespace fs = std::filesystem;

nlohmann::json scene() {
  return nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 5e8, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.02, 0.02], "height": 0.006, "seed": 7, "plate_material": "steel"},
    "ball": {"diameter": 0.01, "material": "steel", "speed": 2.0}
  })");
}

std::vector<FieldError> errors_of(const nlohmann::json& spec) {
  try {
    validate_spec(spec);
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

nlohmann::json from_file(const std::string& path) {
  auto j = scene();
  j["bed"].erase("height");
  j["bed"]["from_file"] = path;
  return j;
}

TEST(SpecPaths, TheServerRefusesABedFileWithoutSayingWhetherItExists) {
  testing::ScopedHostConfig server{HostConfig{}};
  const std::string existing = std::string(MILLKIN_SOURCE_DIR) + "/examples/dem-bed-small.txt";
  const auto refused = errors_of(from_file(existing));
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0].pointer, "/bed/from_file");
  EXPECT_NE(refused[0].reason.find("names a file on the server"), std::string::npos) << refused[0].reason;
  const auto missing = errors_of(from_file("/nonexistent/bed.txt"));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].reason, refused[0].reason);  // the same words: nothing learnt about the file system
  EXPECT_EQ(missing[0].reason.find("/nonexistent"), std::string::npos);
  EXPECT_THROW(run_process(from_file("/dev/zero"), JobContext()), ValidationError);
}

TEST(SpecPaths, TheServerRefusesACacheDirectory) {
  testing::ScopedHostConfig server{HostConfig{}};
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("millkin-cache-dir-" + std::to_string(rd()));
  auto j = scene();
  j["bed"]["cache_dir"] = dir.string();
  const auto e = errors_of(j);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].pointer, "/bed/cache_dir");
  EXPECT_NE(e[0].reason.find("data directory"), std::string::npos) << e[0].reason;
  EXPECT_THROW(run_process(j, JobContext()), ValidationError);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(SpecPaths, TheOfflineRunnerMayNameThem) {
  testing::ScopedHostConfig offline{HostConfig{std::nullopt, /*spec_paths=*/true}};
  EXPECT_TRUE(errors_of(from_file(std::string(MILLKIN_SOURCE_DIR) + "/examples/dem-bed-small.txt")).empty());
  const auto missing = errors_of(from_file("/nonexistent/bed.txt"));  // the user's own machine: say why
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_NE(missing[0].reason.find("cannot be read"), std::string::npos) << missing[0].reason;
  auto j = scene();
  j["bed"]["cache_dir"] = "my-beds";
  EXPECT_TRUE(errors_of(j).empty());
}

// The rows of a bed file as a spec's inline bed.
nlohmann::json rows_of(const std::string& file) {
  std::ifstream in(file);
  nlohmann::json rows = nlohmann::json::array();
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y, z, r;
    int c;
    s >> x >> y >> z >> r >> c;
    rows.push_back({x, y, z, r, c});
  }
  return rows;
}

// Through the service a bed comes inline: the same particles as the file, accepted by the server's rules.
TEST(SpecPaths, AnInlineBedIsTheSameBedAsItsFile) {
  const std::string file = std::string(MILLKIN_SOURCE_DIR) + "/examples/dem-bed-small.txt";
  auto inline_bed = scene();
  inline_bed["bed"].erase("height");
  inline_bed["bed"]["particles"] = rows_of(file);
  ASSERT_GT(inline_bed["bed"]["particles"].size(), 10u);
  PreparedBed given, loaded;
  {
    testing::ScopedHostConfig server{HostConfig{}};
    EXPECT_TRUE(errors_of(inline_bed).empty());
    given = prepare_bed(parse_scene(inline_bed), 1e-6, JobContext());
  }
  testing::ScopedHostConfig offline{HostConfig{std::nullopt, true}};
  loaded = prepare_bed(parse_scene(from_file(file)), 1e-6, JobContext());
  EXPECT_EQ(given.source, "inline");
  EXPECT_TRUE(given.path.empty());
  EXPECT_EQ(given.bed.x, loaded.bed.x);
  EXPECT_EQ(given.bed.y, loaded.bed.y);
  EXPECT_EQ(given.bed.z, loaded.bed.z);
  EXPECT_EQ(given.bed.radius, loaded.bed.radius);
  EXPECT_EQ(given.bed.klass, loaded.bed.klass);
}

TEST(SpecPaths, EveryBadInlineRowIsNamed) {
  auto j = scene();
  j["bed"].erase("height");
  j["bed"]["particles"] = nlohmann::json::parse(R"([[0.001, 0.001, 0.001, 0.001],
      [0.001, 0.001, 0.001, 0.0, 0], [0.001, 0.001, 0.001, 0.001, 1], [0.001, 0.001, 0.001, 0.001, 0.5],
      [0.001, "y", 0.001, 0.001, 0], [0.001, 0.001, 0.001, 0.001, 0]])");
  std::vector<std::string> pointers;
  for (const auto& e : errors_of(j)) pointers.push_back(e.pointer);
  EXPECT_EQ(pointers, (std::vector<std::string>{"/bed/particles/0", "/bed/particles/1/3", "/bed/particles/2/4",
                                                "/bed/particles/3/4", "/bed/particles/4"}));
  j["bed"]["particles"] = nlohmann::json::array();  // refused; and with no bed given, mass or height is asked for
  const auto empty = errors_of(j);
  ASSERT_FALSE(empty.empty());
  EXPECT_EQ(empty[0].pointer, "/bed/particles");
}

}  // namespace
}  // namespace millkin::dem
