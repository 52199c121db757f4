// The study on the real DEM (no mock), small enough for CI (about 50 s of CPU) and deterministic (fixed
// seeds, one worker): a 2 mm + 1 mm bed at 50 % fines on 8 packings, against its mono beds.
// What a user reads from a study — the sign of each effect beyond its error bar, and that the energy
// accounting adds up — is checked here on the engine itself. The same impacts are then re-read from the impact
// cache with only ball–particle contacts counted (not re-simulated): that accounting must show no effect,
// since both effects come from the particle–particle contacts inside the bed (docs/study.md). Last, the study
// is run again with two impacts lost, as a stopped run leaves it: it must finish with the same numbers.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include "study/dem_runner.hpp"
#include "study/impact_cache.hpp"
#include "study/local_impact_executor.hpp"
#include "study/study_runner.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {
namespace {

nlohmann::json tiny_binary_study() {
  return nlohmann::json::parse(R"({
    "class_diameters": [0.002, 0.001],
    "breakage": {"f_mat": 1.0, "x_w_min": 0.0005},
    "dem": {
      "particle_material": {"youngs_modulus": 6.3e10, "poisson_ratio": 0.2, "density": 2500},
      "ball_material": {"youngs_modulus": 2.1e11, "poisson_ratio": 0.3, "density": 7800},
      "plate_material": {"youngs_modulus": 2.1e11, "poisson_ratio": 0.3, "density": 7800},
      "ball": {"diameter": 0.008, "impact_speed": 2.0},
      "lateral_size": 0.014, "bed_mass": 0.0011, "max_time": 0.004,
      "fidelity": "draft", "seed": 5
    },
    "replicates": {"target_se_relative": 0.1, "min": 16, "max": 16},
    "beds": {"binary": [{"coarse": 0, "fine": 1, "fines_fractions": [0.5]}]}
  })");
}

// The real DEM through the impact cache a local study uses (study/impact_cache.hpp), counting what it simulates:
// another accounting then re-reads the same impacts, and a study stopped part way goes on from them.
struct CountingDem {
  std::shared_ptr<const ImpactCache> cache;
  std::atomic<int> simulated{0};
  ImpactRunner runner() {
    return cached_impact_runner(
        [this, real = dem_impact_runner()](const nlohmann::json& scene, const JobContext& ctx) {
          ++simulated;
          return real(scene, ctx);
        },
        cache);
  }
};

const BedResult& binary_of(const StudyOutcome& o) {
  for (std::size_t b = 0; b < o.spec.beds.size(); ++b)
    if (o.spec.beds[b].family == BedFamily::Binary) return o.beds[b];
  throw std::runtime_error("no binary bed");
}

TEST(RealDemStudy, FinesCushionCoarseAndCoarseAccelerateFinesBeyondTwoSe) {
  const auto cache = std::filesystem::temp_directory_path() / ("millkin-real-dem-study-" + std::to_string(::getpid()));
  ::setenv("MILLKIN_DATA_DIR", cache.c_str(), 1);
  omp_set_num_threads(1);
  CountingDem dem{std::make_shared<const ImpactCache>((cache / "impacts").string())};
  LocalImpactExecutor executor(dem.runner(), 1);
  const StudyOutcome all = run_study(parse_study_spec(tiny_binary_study()), executor, JobContext());
  EXPECT_EQ(dem.simulated, static_cast<int>(all.impacts));
  EXPECT_EQ(dem.cache->hits(), 0u);
  const BedResult& bed = binary_of(all);
  ASSERT_EQ(bed.replicates(), 16u);
  ASSERT_EQ(bed.packings(), 8u);
  const auto coarse = bed.F[0], fine = bed.F[1];
  std::cout << "all contacts: F_coarse " << coarse.mean << " ± " << coarse.se << ", F_fine " << fine.mean << " ± "
            << fine.se << "\n";
  EXPECT_LT(coarse.mean + 2.0 * coarse.se, 1.0) << "deceleration: F_coarse " << coarse.mean << " ± " << coarse.se;
  EXPECT_GT(fine.mean - 2.0 * fine.se, 1.0) << "acceleration: F_fine " << fine.mean << " ± " << fine.se;

  // The energy balance of every bed adds up: compliance shares give the collision energy back.
  const auto summary = study_result(all).summary;
  for (const auto& b : summary["beds"]) {
    const auto& e = b["energy_balance"];
    double parts = 0.0;
    for (const auto& [body, joules] : e["attributed_energy_J"].items()) parts += joules.get<double>();
    const double total = e["collision_energy_J"].get<double>();
    EXPECT_GT(total, 0.0) << b["name"];
    EXPECT_NEAR(parts, total, 1e-12 * total) << b["name"];
    EXPECT_GT(e["attributed_energy_J"]["particles"].get<double>(), 0.9 * total) << "glass is the compliant body";
    EXPECT_EQ(b["packings"], 8);
  }
  const auto& binary = summary["beds"].back();
  ASSERT_EQ(binary["family"], "binary");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(binary["ln_F"][i]["mean"].get<double>(), std::log(binary["F"][i]["mean"].get<double>()), 1e-12);
    EXPECT_NEAR(binary["ln_F"][i]["se"].get<double>(),
                binary["F"][i]["se"].get<double>() / binary["F"][i]["mean"].get<double>(), 1e-12);
  }

  // The same impacts, only ball–particle contacts counted: per particle, the ball stresses a class in the
  // mixture as in its mono bed, so F is 1 within 2 SE for both classes.
  auto ball_only = tiny_binary_study();
  ball_only["breakage"]["contacts"] = {"ball_particle"};
  LocalImpactExecutor replay(
      cached_impact_runner([](const nlohmann::json&, const JobContext&) -> dem::ImpactRecord {
        throw std::runtime_error("the sweep asked for an impact the first run did not simulate");
      }, dem.cache), 1);
  const StudyOutcome ball = run_study(parse_study_spec(ball_only), replay, JobContext());
  const BedResult& b = binary_of(ball);
  std::cout << "ball-particle only: F_coarse " << b.F[0].mean << " ± " << b.F[0].se << ", F_fine " << b.F[1].mean
            << " ± " << b.F[1].se << "\n";
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_LT(std::fabs(b.F[i].mean - 1.0), 2.0 * b.F[i].se) << "ball-only class " << i << ": " << b.F[i].mean << " ± " << b.F[i].se;

  // A study stopped part way: two impacts lost (never stored), the run started again. It simulates those two
  // only, on their cached packings, and every bed's k and F is the uninterrupted run's, to the bit.
  std::vector<std::filesystem::path> kept;
  for (const auto& f : std::filesystem::directory_iterator(cache / "impacts")) kept.push_back(f.path());
  ASSERT_EQ(kept.size(), all.impacts);
  std::sort(kept.begin(), kept.end());
  std::filesystem::remove(kept.front());
  std::filesystem::remove(kept.back());
  const int before = dem.simulated;
  const StudyOutcome resumed = run_study(parse_study_spec(tiny_binary_study()), executor, JobContext());
  EXPECT_EQ(dem.simulated - before, 2);
  ASSERT_EQ(resumed.beds.size(), all.beds.size());
  for (std::size_t bed_index = 0; bed_index < all.beds.size(); ++bed_index)
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& was = all.beds[bed_index];
      const auto& now = resumed.beds[bed_index];
      EXPECT_EQ(now.k.per_class()[i].estimate().mean, was.k.per_class()[i].estimate().mean) << bed_index << "/" << i;
      EXPECT_EQ(now.k.per_class()[i].estimate().se, was.k.per_class()[i].estimate().se) << bed_index << "/" << i;
      if (!std::isnan(was.F[i].mean)) {
        EXPECT_EQ(now.F[i].mean, was.F[i].mean) << bed_index << "/" << i;
        EXPECT_EQ(now.F[i].se, was.F[i].se) << bed_index << "/" << i;
      }
    }
  std::filesystem::remove_all(cache);
}

}  // namespace
}  // namespace millkin::study
