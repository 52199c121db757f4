// The Slurm executor with the real dem-impact: task files run by the actual millkin-run (under the fake
// sbatch, so that CI needs no Slurm; real_slurm_test.cpp does the same under a real one) must give back the
// very record an in-process run of the same scene gives. This ties the executor's task format to the DEM
// process's summary.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <unistd.h>

#include "study/dem_runner.hpp"
#include "study/slurm_executor.hpp"
#include "slurm_tiny_dem.hpp"

namespace millkin::study {
namespace {

TEST(SlurmExecutorWithRealDem, RecordsFromArrayTasksEqualInProcessRuns) {
  ::setenv("OMP_NUM_THREADS", "1", 1);  // the array tasks get it from the script; this process too
  omp_set_num_threads(1);
  SlurmOptions o;
  o.work_dir = fs::temp_directory_path() / ("millkin-slurm-dem-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = MILLKIN_RUN;
  o.submit_command = {std::string(MILLKIN_TEST_DIR) + "/fake_sbatch.sh", "--wait"};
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

// Two impacts on one generated packing (issue 12 §3): the settle array prepares it once into the work
// directory's bed cache, both impact tasks read it from there ("cache", never "prepared"), and their
// records equal in-process runs that settle the same bed themselves.
TEST(SlurmExecutorWithRealDem, APackingSharedByTwoImpactsIsSettledOnce) {
  ::setenv("OMP_NUM_THREADS", "1", 1);
  omp_set_num_threads(1);
  SlurmOptions o;
  o.work_dir = fs::temp_directory_path() / ("millkin-slurm-settle-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = MILLKIN_RUN;
  o.submit_command = {std::string(MILLKIN_TEST_DIR) + "/fake_sbatch.sh", "--print-id=3"};
  o.queue_command = {std::string(MILLKIN_TEST_DIR) + "/fake_squeue.sh", (o.work_dir / "polls").string(), "0", "-", "-"};
  o.poll_seconds = 0.01;
  fs::create_directories(o.work_dir);
  // A generated, cached bed of 2 mm spheres (one layer, about 40), settled by the engine; two aims.
  auto scene = [](double x) {
    nlohmann::json s = tiny_scene("unused", x, 7.5e-3);
    s["bed"] = {{"size", {0.015, 0.015}}, {"plate_material", "steel"}, {"height", 0.002}, {"seed", 4}};
    return s;
  };
  const std::vector<ImpactTask> tasks = {{"packing/centre", scene(7.5e-3)}, {"packing/side", scene(4e-3)}};
  const auto from_slurm = SlurmExecutor(o).run(tasks, JobContext());
  ASSERT_EQ(from_slurm.size(), 2u);
  auto summary = [&](const std::string& name) {
    std::ifstream in(o.work_dir / name);
    return nlohmann::json::parse(in);
  };
  EXPECT_EQ(summary("settled_0.json").at("bed").at("source"), "prepared");
  EXPECT_EQ(summary("out_0.json").at("bed").at("source"), "cache");
  EXPECT_EQ(summary("out_1.json").at("bed").at("source"), "cache");
  EXPECT_FALSE(fs::exists(o.work_dir / "settled_1.json"));
  std::size_t beds = 0;
  for (const auto& f : fs::directory_iterator(o.work_dir / "data" / "beds")) beds += f.path().extension() == ".h5";
  EXPECT_EQ(beds, 1u);
  const ImpactRunner in_process = dem_impact_runner();
  const std::string here = (o.work_dir / "in-process").string();
  ::setenv("MILLKIN_DATA_DIR", here.c_str(), 1);  // its own cache: it settles the bed itself
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    SCOPED_TRACE(tasks[k].id);
    const dem::ImpactRecord want = in_process(tasks[k].scene, JobContext());
    ASSERT_FALSE(want.events.empty());
    expect_same_record(from_slurm[k], want);
  }
  ::unsetenv("MILLKIN_DATA_DIR");
  fs::remove_all(o.work_dir);
}

}  // namespace
}  // namespace millkin::study
