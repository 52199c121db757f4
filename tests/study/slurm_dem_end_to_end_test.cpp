// The Slurm executor with the real dem-impact: task files run by the actual millkin-run (under the fake
// sbatch, since no slurmctld is at hand) must give back the very record an in-process run of the same
// scene gives. This is what ties the executor's task format to the DEM process's summary.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include "study/dem_runner.hpp"
#include "study/slurm_executor.hpp"

namespace millkin::study {
namespace {

namespace fs = std::filesystem;

// A given 5 x 5 layer of 2 mm particles resting on the plate, 1 mm apart (loaded, not settled: that
// would take most of the test's time).
fs::path write_layer(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path path = dir / "layer.txt";
  std::ofstream out(path);
  out << "# x y z radius class\n";
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) out << (i + 0.5) * 3e-3 << " " << (j + 0.5) * 3e-3 << " 0.001 0.001 0\n";
  return path;
}

// Soft particles and a light ball aimed at (x, y): about a thousand steps, a fraction of a second.
nlohmann::json tiny_scene(const fs::path& layer, double x, double y) {
  nlohmann::json s = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 5e7, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 2e8, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.015, 0.015], "plate_material": "steel", "cache": false},
    "ball": {"diameter": 0.006, "material": "steel", "speed": 1.0},
    "end": {"max_time": 0.004},
    "record": {"events": true, "event_table": false, "aggregates": false, "history_every": 100000}
  })");
  s["bed"]["from_file"] = layer.string();
  s["ball"]["point"] = {x, y};
  return s;
}

void expect_same_record(const dem::ImpactRecord& got, const dem::ImpactRecord& want) {
  EXPECT_EQ(got.particle_class, want.particle_class);
  EXPECT_EQ(got.particle_diameter, want.particle_diameter);
  EXPECT_EQ(got.particle_mass, want.particle_mass);
  EXPECT_EQ(got.class_diameter, want.class_diameter);
  EXPECT_EQ(got.ball_mass, want.ball_mass);
  EXPECT_EQ(got.ball_impact_speed, want.ball_impact_speed);
  EXPECT_EQ(got.simulated_time, want.simulated_time);
  ASSERT_EQ(got.events.size(), want.events.size());
  for (std::size_t k = 0; k < got.events.size(); ++k) {
    const auto &g = got.events[k], &w = want.events[k];
    SCOPED_TRACE("event " + std::to_string(k));
    EXPECT_EQ(g.kind, w.kind);
    EXPECT_EQ(g.a, w.a);
    EXPECT_EQ(g.b, w.b);
    EXPECT_EQ(g.class_a, w.class_a);
    EXPECT_EQ(g.class_b, w.class_b);
    // JSON keeps doubles to the last bit and both runs take the same single-threaded path: exact.
    EXPECT_EQ(g.t_first, w.t_first);
    EXPECT_EQ(g.duration, w.duration);
    EXPECT_EQ(g.v_n, w.v_n);
    EXPECT_EQ(g.m_eff, w.m_eff);
    EXPECT_EQ(g.f_n_max, w.f_n_max);
    EXPECT_EQ(g.overlap_max, w.overlap_max);
    EXPECT_EQ(g.elastic_work_max, w.elastic_work_max);
    EXPECT_EQ(g.energy_dissipated, w.energy_dissipated);
  }
}

TEST(SlurmExecutorWithRealDem, RecordsFromArrayTasksEqualInProcessRuns) {
  ::setenv("OMP_NUM_THREADS", "1", 1);  // the array tasks get it from the script; this process too
  omp_set_num_threads(1);
  SlurmOptions o;
  o.work_dir = fs::temp_directory_path() / ("millkin-slurm-dem-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = MILLKIN_RUN;
  o.submit_command = std::string(MILLKIN_TEST_DIR) + "/fake_sbatch.sh --wait";
  const fs::path layer = write_layer(o.work_dir);
  // Head-on onto the centre particle, and off-centre between four particles.
  const std::vector<ImpactTask> tasks = {{"tiny/centre", tiny_scene(layer, 7.5e-3, 7.5e-3)},
                                         {"tiny/between", tiny_scene(layer, 6e-3, 6e-3)}};

  const auto from_slurm = SlurmExecutor(o).run(tasks, JobContext());
  const ImpactRunner in_process = dem_impact_runner();
  ASSERT_EQ(from_slurm.size(), tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    SCOPED_TRACE(tasks[k].id);
    const dem::ImpactRecord want = in_process(tasks[k].scene, JobContext());
    ASSERT_FALSE(want.events.empty()) << "the tiny scene must produce contacts, or the comparison proves little";
    expect_same_record(from_slurm[k], want);
  }
  // Different aims, different impacts: the records are not one result repeated.
  const bool same_impact = from_slurm[0].events.size() == from_slurm[1].events.size() &&
                           from_slurm[0].events.front().t_first == from_slurm[1].events.front().t_first;
  EXPECT_FALSE(same_impact);
  fs::remove_all(o.work_dir);
}

}  // namespace
}  // namespace millkin::study
