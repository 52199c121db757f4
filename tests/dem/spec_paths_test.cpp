// Paths in a dem-impact spec (issue 11, finding 3): bed.from_file read any server file and bed.cache_dir
// wrote anywhere. Where the host allows no paths in specs (the server) both are refused before anything
// is read; the offline runner (millkin-run) allows them.
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "../common/scoped_host_config.hpp"
#include "common/validation.hpp"
#include "dem/dem_process.hpp"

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

}  // namespace
}  // namespace millkin::dem
