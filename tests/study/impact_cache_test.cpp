// The impact cache (study/impact_cache.hpp): a record read back is the one stored, to the bit; another scene
// or another build never hits; a damaged file is a miss that the next run replaces; the cached runner
// simulates each scene once. The real engine's records go through it in real_dem_study_test.cpp.
#include "study/impact_cache.hpp"

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace millkin::study {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("millkin-impact-cache-" + std::to_string(::getpid()) + "-" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  ~TempDir() { fs::remove_all(path); }
};

// A record whose numbers do not survive a decimal round trip to fewer than 17 digits, of every contact kind.
dem::ImpactRecord awkward_record() {
  dem::ImpactRecord r;
  r.particle_diameter = {1.0 / 3.0, 2e-3 * std::nextafter(1.0, 2.0)};
  r.particle_mass = {4.1887902047863905e-9, std::numeric_limits<double>::denorm_min()};
  r.particle_class = {0, 1};
  r.class_diameter = {2e-3, 1e-3};
  r.class_compliance = {1.0 / 6.5625e10, 1.0 / 6.5625e10};
  r.ball_compliance = 1.0 / 2.3e11;
  r.plate_compliance = r.wall_compliance = 1.0 / 2.3e11;
  r.ball_mass = 0.0327249234748937;
  r.ball_impact_speed = 2.0 + 1e-15;
  r.simulated_time = 4e-3 / 7.0;
  const dem::ContactKind kinds[] = {dem::ContactKind::BallParticle, dem::ContactKind::ParticleParticle,
                                    dem::ContactKind::ParticlePlate, dem::ContactKind::ParticleWall,
                                    dem::ContactKind::BallPlate};
  int k = 0;
  for (const auto kind : kinds) {
    const bool pair = kind == dem::ContactKind::ParticleParticle;
    const bool none = kind == dem::ContactKind::BallPlate;
    r.events.push_back({kind, none ? dem::kNotAParticle : 0, pair ? 1 : dem::kNotAParticle, none ? dem::kNotAParticle : 0,
                        pair ? 1 : dem::kNotAParticle, 1e-5 * k / 3.0, 2.2e-6 + k, 0.1 * k / 7.0, 1e-9 / (k + 3.0),
                        std::sqrt(2.0) * k, 1e-7 / 3.0, 1e-9 * std::exp(k), 1.0 / 9.0});
    ++k;
  }
  return r;
}

const nlohmann::json kScene = {{"bed", {{"seed", 17}}}, {"ball", {{"speed", 2.0}, {"impact_seed", 3}}}};

TEST(ImpactCache, ReadsBackTheStoredRecordExactly) {
  TempDir dir;
  const ImpactCache cache(dir.path.string(), "build-a");
  EXPECT_FALSE(cache.find(kScene)) << "nothing stored yet";
  cache.store(kScene, awkward_record());
  const auto back = cache.find(kScene);
  ASSERT_TRUE(back);
  EXPECT_TRUE(*back == awkward_record());
  EXPECT_EQ(cache.hits(), 1u);
  EXPECT_TRUE(fs::exists(cache.path_of(kScene)));
  EXPECT_EQ(fs::path(cache.path_of(kScene)).parent_path(), dir.path);
}

TEST(ImpactCache, AnotherSceneOrAnotherBuildNeverHits) {
  TempDir dir;
  const ImpactCache cache(dir.path.string(), "build-a");
  cache.store(kScene, awkward_record());
  nlohmann::json other = kScene;
  other["ball"]["impact_seed"] = 4;
  EXPECT_FALSE(cache.find(other));
  const ImpactCache rebuilt(dir.path.string(), "build-b");
  EXPECT_FALSE(rebuilt.find(kScene)) << "a record of another build of the engine";
  EXPECT_NE(rebuilt.path_of(kScene), cache.path_of(kScene));
}

TEST(ImpactCache, AFileOfAnotherDefinitionUnderTheNameIsAMiss) {
  TempDir dir;
  const ImpactCache a(dir.path.string(), "build-a"), b(dir.path.string(), "build-b");
  b.store(kScene, awkward_record());
  fs::create_directories(dir.path);
  fs::rename(b.path_of(kScene), a.path_of(kScene));  // b's entry where a looks for the scene
  EXPECT_FALSE(a.find(kScene));
  EXPECT_EQ(a.hits(), 0u);
}

TEST(ImpactCache, ADamagedFileIsAMissAndTheNextRunReplacesIt) {
  TempDir dir;
  const auto cache = std::make_shared<const ImpactCache>(dir.path.string(), "build-a");
  cache->store(kScene, awkward_record());
  const std::string path = cache->path_of(kScene);
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);  // as a disk that filled up might leave it
  EXPECT_FALSE(cache->find(kScene));
  { std::ofstream(path, std::ios::trunc) << "not cbor"; }
  EXPECT_FALSE(cache->find(kScene));
  int simulated = 0;
  const auto runner = cached_impact_runner(
      [&](const nlohmann::json&, const JobContext&) {
        ++simulated;
        return awkward_record();
      },
      cache);
  EXPECT_TRUE(runner(kScene, JobContext()) == awkward_record());
  EXPECT_EQ(simulated, 1);
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_TRUE(cache->find(kScene));
}

// The events are kept as their bytes (format 2): bytes that are not whole events, or an event of a kind the
// engine does not have, make the file a miss, never a record with a made-up contact.
TEST(ImpactCache, EventBytesThatAreNotWholeEventsOfKnownKindsAreAMiss) {
  TempDir dir;
  const ImpactCache cache(dir.path.string(), "build-a");
  const std::string path = cache.path_of(kScene);
  const auto rewrite = [&](const std::function<void(std::vector<std::uint8_t>&)>& damage) {
    cache.store(kScene, awkward_record());
    std::ifstream in(path, std::ios::binary);
    nlohmann::json entry = nlohmann::json::from_cbor(in);
    in.close();
    damage(entry["record"]["event_bytes"].get_binary());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    nlohmann::json::to_cbor(entry, out);
  };
  rewrite([](std::vector<std::uint8_t>&) {});
  ASSERT_TRUE(cache.find(kScene)) << "an entry written back unchanged reads";
  rewrite([](std::vector<std::uint8_t>& b) { b.pop_back(); });
  EXPECT_FALSE(cache.find(kScene)) << "a partial event";
  rewrite([](std::vector<std::uint8_t>& b) { b[offsetof(dem::ContactEvent, kind) + sizeof(dem::ContactEvent)] = 9; });
  EXPECT_FALSE(cache.find(kScene)) << "an unknown contact kind";
}

TEST(ImpactCache, TheCachedRunnerSimulatesEachSceneOnce) {
  TempDir dir;
  const auto cache = std::make_shared<const ImpactCache>(dir.path.string(), "build-a");
  int simulated = 0;
  const auto runner = cached_impact_runner(
      [&](const nlohmann::json& scene, const JobContext&) {
        ++simulated;
        dem::ImpactRecord r = awkward_record();
        r.ball_impact_speed = scene.at("ball").at("impact_seed").get<double>();
        return r;
      },
      cache);
  nlohmann::json other = kScene;
  other["ball"]["impact_seed"] = 9;
  EXPECT_EQ(runner(kScene, JobContext()).ball_impact_speed, 3.0);
  EXPECT_EQ(runner(other, JobContext()).ball_impact_speed, 9.0);
  EXPECT_EQ(runner(kScene, JobContext()).ball_impact_speed, 3.0);
  EXPECT_EQ(runner(other, JobContext()).ball_impact_speed, 9.0);
  EXPECT_EQ(simulated, 2);
  EXPECT_EQ(cache->hits(), 2u);
}

TEST(ImpactCache, AFailedImpactIsNotStored) {
  TempDir dir;
  const auto cache = std::make_shared<const ImpactCache>(dir.path.string(), "build-a");
  const auto runner = cached_impact_runner(
      [](const nlohmann::json&, const JobContext&) -> dem::ImpactRecord { throw std::runtime_error("cancelled"); }, cache);
  EXPECT_THROW(runner(kScene, JobContext()), std::runtime_error);
  EXPECT_FALSE(fs::exists(cache->path_of(kScene)));
}

TEST(ImpactCache, RemovesTheRecordsItFoundOrStoredAndNoOther) {
  TempDir dir;
  nlohmann::json found = kScene, stored = kScene, other = kScene;
  found["ball"]["impact_seed"] = 1;
  stored["ball"]["impact_seed"] = 2;
  other["ball"]["impact_seed"] = 3;
  {
    const ImpactCache earlier(dir.path.string(), "build-a");  // a stopped run's records, and another study's
    earlier.store(found, awkward_record());
    earlier.store(other, awkward_record());
  }
  const ImpactCache cache(dir.path.string(), "build-a");
  ASSERT_TRUE(cache.find(found));
  cache.store(stored, awkward_record());
  cache.remove_used();
  EXPECT_FALSE(fs::exists(cache.path_of(found)));
  EXPECT_FALSE(fs::exists(cache.path_of(stored)));
  EXPECT_TRUE(fs::exists(cache.path_of(other)));
  cache.remove_used();  // twice: nothing left to remove, no error
}

TEST(ImpactCache, WithoutABuildIdentityNothingIsKept) {
  TempDir dir;
  const ImpactCache cache(dir.path.string(), "");
  cache.store(kScene, awkward_record());
  EXPECT_FALSE(fs::exists(dir.path));
  EXPECT_FALSE(cache.find(kScene));
}

TEST(ImpactCache, ThisExecutableHasAnIdentity) {
  const std::string id = ImpactCache::this_executable_identity();
  ASSERT_EQ(id.size(), 16u);
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos);
}

}  // namespace
}  // namespace millkin::study
