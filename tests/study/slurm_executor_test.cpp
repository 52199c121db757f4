#include "study/slurm_executor.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "dem/impact_record_json.hpp"

namespace millkin::study {
namespace {

namespace fs = std::filesystem;

dem::ImpactRecord record_for(int k) {
  dem::ImpactRecord r;
  r.class_diameter = {2e-3, 1e-3};
  r.particle_diameter = {2e-3, 1e-3};
  r.particle_mass = {1e-5, 1.25e-6};
  r.particle_class = {0, 1};
  r.ball_impact_speed = k;
  r.events.push_back({dem::ContactKind::ParticleParticle, 0, 1, 0, 1, 1e-4, 2e-5, 0.5 + k, 1e-6, 3.0, 1e-6, 1e-7, 2e-8});
  r.events.push_back({dem::ContactKind::BallPlate, dem::kNotAParticle, dem::kNotAParticle, dem::kNotAParticle,
                      dem::kNotAParticle, 0, 0, 1, 0.1, 2, 3, 4, 5});
  return r;
}

std::vector<ImpactTask> tasks(int n) {
  std::vector<ImpactTask> t;
  for (int k = 0; k < n; ++k) t.push_back({"bed/rep-" + std::to_string(k), {{"impact_record", dem::impact_record_to_json(record_for(k))}}});
  return t;
}

SlurmOptions options(const std::string& name) {
  SlurmOptions o;
  o.work_dir = fs::temp_directory_path() / ("millkin-slurm-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = std::string(MILLKIN_TEST_DIR) + "/fake_millkin_run.sh";
  o.submit_command = std::string(MILLKIN_TEST_DIR) + "/fake_sbatch.sh --wait";
  return o;
}

TEST(SlurmExecutor, ScriptDeclaresTheArrayAndRunsOneImpactPerTask) {
  SlurmOptions o = options("script");
  o.partition = "batch";
  o.max_concurrent = 4;
  o.cpus_per_task = 2;
  const std::string s = sbatch_script(o, 12);
  EXPECT_NE(s.find("#SBATCH --array=0-11%4\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --partition=batch\n"), std::string::npos);
  EXPECT_NE(s.find("OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\""), std::string::npos);
  EXPECT_NE(s.find("dem-impact \"task_${K}.json\" --json \"out_${K}.json.part\""), std::string::npos);
  EXPECT_THROW(sbatch_script(o, 0), std::invalid_argument);
}

TEST(SlurmExecutor, WritesTaskFilesAndCollectsInTaskOrder) {
  const SlurmOptions o = options("files");
  const auto t = tasks(3);
  const fs::path script = write_array_job(o, t);
  EXPECT_TRUE(fs::exists(script));
  for (int k = 0; k < 3; ++k) {
    std::ifstream in(o.work_dir / ("task_" + std::to_string(k) + ".json"));
    const auto written = nlohmann::json::parse(in);
    EXPECT_EQ(written, array_task_scene(t[k].scene));
    EXPECT_EQ(written["record"]["impact_record"], true);
  }
  // Results written out of order, as array tasks finish; collection still follows task order.
  for (int k : {2, 0, 1}) std::ofstream(o.work_dir / ("out_" + std::to_string(k) + ".json")) << t[k].scene.dump();
  const auto records = collect_array_results(o, t, decode_impact_summary);
  ASSERT_EQ(records.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(records[k].ball_impact_speed, k);
  fs::remove(o.work_dir / "out_1.json");
  try {
    collect_array_results(o, t, decode_impact_summary);
    FAIL() << "a missing result must be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bed/rep-1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("log_1.txt"), std::string::npos) << e.what();
  }
  fs::remove_all(o.work_dir);
}

// The generated script executed for real by bash, task by task, as Slurm would (fake sbatch and runner).
TEST(SlurmExecutor, GeneratedScriptRunsEndToEndUnderAFakeSbatch) {
  const SlurmOptions o = options("run");
  SlurmExecutor exec(o);
  const auto records = exec.run(tasks(5), JobContext());
  ASSERT_EQ(records.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(records[k].events.at(0).v_n, 0.5 + k);
  EXPECT_FALSE(fs::exists(o.work_dir / "out_0.json.part"));
  fs::remove_all(o.work_dir);
}

TEST(SlurmExecutor, FailingSubmissionIsReported) {
  SlurmOptions o = options("fail");
  o.submit_command = "false";
  SlurmExecutor exec(o);
  EXPECT_THROW(exec.run(tasks(1), JobContext()), std::runtime_error);
  fs::remove_all(o.work_dir);
}

}  // namespace
}  // namespace millkin::study
