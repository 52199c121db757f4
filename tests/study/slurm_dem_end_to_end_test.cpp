// The Slurm executor with the real dem-impact: task files run by the actual millkin-run (under the fake
// sbatch, so that CI needs no Slurm; real_slurm_test.cpp does the same under a real one) must give back the
// very record an in-process run of the same scene gives. This ties the executor's task format to the DEM
// process's summary.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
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

}  // namespace
}  // namespace millkin::study
