// The study on the real DEM (no mock), small enough for CI (about 50 s of CPU) and deterministic (fixed
// seeds, one worker): a 2 mm + 1 mm bed at 50 % fines on 8 packings, against its mono beds.
// What a user reads from a study — the sign of each effect beyond its error bar, and that the energy
// accounting adds up — is checked here on the engine itself. The same impacts are then re-read with only
// ball–particle contacts counted (replayed, not re-simulated): that accounting must show no effect,
// since both effects come from the particle–particle contacts inside the bed (docs/study.md).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include "study/dem_runner.hpp"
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

// Runs the real DEM and keeps every record by task id, so another accounting can re-read the same impacts.
class Recording final : public ImpactExecutor {
 public:
  std::vector<dem::ImpactRecord> run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) override {
    auto records = inner_.run(tasks, ctx);
    for (std::size_t k = 0; k < tasks.size(); ++k) kept[tasks[k].id] = records[k];
    return records;
  }
  std::size_t parallelism() const override { return 1; }
  std::map<std::string, dem::ImpactRecord> kept;

 private:
  LocalImpactExecutor inner_{dem_impact_runner(), 1};
};

class Replaying final : public ImpactExecutor {
 public:
  explicit Replaying(const std::map<std::string, dem::ImpactRecord>& kept) : kept_(kept) {}
  std::vector<dem::ImpactRecord> run(const std::vector<ImpactTask>& tasks, const JobContext&) override {
    std::vector<dem::ImpactRecord> out;
    for (const auto& t : tasks) out.push_back(kept_.at(t.id));  // throws if the sweep asked for another impact
    return out;
  }
  std::size_t parallelism() const override { return 1; }

 private:
  const std::map<std::string, dem::ImpactRecord>& kept_;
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
  Recording dem;
  const StudyOutcome all = run_study(parse_study_spec(tiny_binary_study()), dem, JobContext());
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
  Replaying replay(dem.kept);
  const StudyOutcome ball = run_study(parse_study_spec(ball_only), replay, JobContext());
  const BedResult& b = binary_of(ball);
  std::cout << "ball-particle only: F_coarse " << b.F[0].mean << " ± " << b.F[0].se << ", F_fine " << b.F[1].mean
            << " ± " << b.F[1].se << "\n";
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_LT(std::fabs(b.F[i].mean - 1.0), 2.0 * b.F[i].se) << "ball-only class " << i << ": " << b.F[i].mean << " ± " << b.F[i].se;
  std::filesystem::remove_all(cache);
}

}  // namespace
}  // namespace millkin::study
