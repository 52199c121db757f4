#include "study/slurm_executor.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>

#include "dem/impact_record_json.hpp"
#include "study/packing_groups.hpp"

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

std::string fake(const std::string& script) { return std::string(MILLKIN_TEST_DIR) + "/" + script; }

SlurmOptions options(const std::string& name) {
  SlurmOptions o;
  o.work_dir = fs::temp_directory_path() / ("millkin-slurm-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = fake("fake_millkin_run.sh");
  o.submit_command = {fake("fake_sbatch.sh"), "--wait"};
  return o;
}

// The lines of a file, one per call of a fake command.
std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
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
  // Taken one by one as decoded: the readable ones are handed over, then the missing one is reported.
  std::vector<std::size_t> handed;
  EXPECT_THROW(take_array_results(o, t, decode_impact_summary,
                                  [&](std::size_t k, dem::ImpactRecord&& r) {
                                    EXPECT_EQ(r.ball_impact_speed, double(k));
                                    handed.push_back(k);
                                  }),
               std::runtime_error);
  EXPECT_EQ(handed, (std::vector<std::size_t>{0, 2}));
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

// Tasks on packings a a b b c (bed sections; the ball may differ): a settled, cached bed is shared, while an
// inline, file or uncached bed is a packing of its own even when two scenes are equal.
TEST(PackingGroups, SameBedAndClassesShareAPackingRankedInTaskOrder) {
  auto t = tasks(8);
  const char* seeds[] = {"a", "a", "b", "b", "c"};
  for (int k = 0; k < 5; ++k) t[k].scene["bed"] = {{"size", {0.01, 0.01}}, {"seed", seeds[k]}};
  t[1].scene["ball"] = {{"speed", 3.0}};
  t[5].scene["bed"] = t[6].scene["bed"] = {{"size", {0.01, 0.01}}, {"from_file", "layer.txt"}};
  t[7].scene["bed"] = {{"size", {0.01, 0.01}}, {"seed", "a"}, {"cache", false}};
  const PackingGroups g = packing_groups(t);
  EXPECT_EQ(g.packing, (std::vector<std::size_t>{0, 0, 1, 1, 2, 3, 4, 5}));
  EXPECT_EQ(g.rank, (std::vector<std::size_t>{0, 1, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(g.first, (std::vector<std::size_t>{0, 2, 4, 5, 6, 7}));
  EXPECT_TRUE(g.any_shared());
  EXPECT_FALSE(packing_groups(tasks(3)).any_shared());  // no bed section: nothing to share
}

// Two packings of two impacts and one of one (issue 12 §3): one settle array, one task per packing running
// its first impact's scene cut to one step; then an impact array per rank (index = packing) after the
// settle array (aftercorr); the records come back in task order and each task logs to log_K.txt.
TEST(SlurmExecutor, SharedPackingsAreSettledOnceBeforeTheirImpacts) {
  SlurmOptions o = options("settle-once");
  o.poll_seconds = 0.01;
  o.submit_command = {fake("fake_sbatch.sh"), "--print-id=5"};  // runs the array's tasks, then gives the id
  const fs::path polls = o.work_dir / "polls";
  o.queue_command = {fake("fake_squeue.sh"), polls.string(), "0", "-", "-"};
  auto t = tasks(5);
  const char* seeds[] = {"a", "a", "b", "b", "c"};
  for (int k = 0; k < 5; ++k) t[k].scene["bed"] = {{"size", {0.01, 0.01}}, {"seed", seeds[k]}};
  const auto records = SlurmExecutor(o).run(t, JobContext());
  ASSERT_EQ(records.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(records[k].events.at(0).v_n, 0.5 + k) << k;

  auto read = [&](const std::string& name) {
    std::ifstream in(o.work_dir / name);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string settle = read("settle.sbatch"), r0 = read("rank_0.sbatch"), r1 = read("rank_1.sbatch");
  EXPECT_NE(settle.find("#SBATCH --array=0-2\n"), std::string::npos) << settle;
  EXPECT_EQ(settle.find("--dependency"), std::string::npos) << settle;
  EXPECT_NE(r0.find("#SBATCH --array=0,1,2\n"), std::string::npos) << r0;
  EXPECT_NE(r0.find("#SBATCH --dependency=aftercorr:5\n"), std::string::npos) << r0;
  EXPECT_NE(r0.find("TASK_OF=( [0]=0 [1]=2 [2]=4 )"), std::string::npos) << r0;
  EXPECT_NE(r1.find("#SBATCH --array=0,1\n"), std::string::npos) << r1;
  EXPECT_NE(r1.find("TASK_OF=( [0]=1 [1]=3 )"), std::string::npos) << r1;
  EXPECT_FALSE(fs::exists(o.work_dir / "rank_2.sbatch"));
  // Each packing settled from its first task's scene, cut to one step (the fake runner copies the scene).
  for (const auto& [p, k] : std::vector<std::pair<int, int>>{{0, 0}, {1, 2}, {2, 4}}) {
    const auto settled = nlohmann::json::parse(read("settled_" + std::to_string(p) + ".json"));
    EXPECT_EQ(settled.at("bed"), t[k].scene.at("bed")) << p;
    EXPECT_EQ(settled.at("end"), (nlohmann::json{{"max_steps", 1}})) << p;
    EXPECT_FALSE(settled.contains("record")) << p;
  }
  EXPECT_FALSE(fs::exists(o.work_dir / "settled_3.json"));
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(o.work_dir / ("log_" + std::to_string(k) + ".txt"))) << k;
  // One queue poll for all three jobs; all gone at once.
  EXPECT_EQ(lines_of(polls), std::vector<std::string>{"-h -j 5,5,5 -o %i %T %r"});
  fs::remove_all(o.work_dir);
}

// A settle task that fails leaves its impacts pending on a dependency that is never met: the executor
// cancels every job of the batch and says why.
TEST(SlurmExecutor, AFailedSettleTaskCancelsTheBatchWithTheReason) {
  SlurmOptions o = options("settle-fails");
  o.poll_seconds = 0.01;
  o.submit_command = {fake("fake_sbatch.sh"), "--no-run", "--print-id=8"};
  o.queue_command = {fake("fake_squeue.sh"), (o.work_dir / "polls").string(), "1000000",
                     "8_[0-1] PENDING DependencyNeverSatisfied", "-"};
  o.cancel_command = {fake("fake_scancel.sh"), (o.work_dir / "cancelled").string()};
  auto t = tasks(2);
  for (auto& task : t) task.scene["bed"] = {{"seed", 1}};
  try {
    SlurmExecutor(o).run(t, JobContext());
    FAIL() << "a batch whose settle task failed must be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a settle task it depends on failed"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lines_of(o.work_dir / "cancelled"), (std::vector<std::string>{"8 8 8"}));
  fs::remove_all(o.work_dir);
}

TEST(SlurmExecutor, ParsesTheJobIdOfEverySbatchOutputForm) {
  EXPECT_EQ(parse_job_id("Submitted batch job 42\n"), 42u);
  EXPECT_EQ(parse_job_id("4711\n"), 4711u);                        // --parsable
  EXPECT_EQ(parse_job_id("4711;cluster-a\n"), 4711u);              // --parsable on a federation
  EXPECT_EQ(parse_job_id("sbatch: warning: x\n17\n\n"), 17u);     // warnings come first
  EXPECT_EQ(parse_job_id(""), 0u);                                 // a submit command that waited itself
  EXPECT_EQ(parse_job_id("sbatch: error: Batch job submission failed\n"), 0u);
}

TEST(SlurmExecutor, EveryFailedTaskIsNamedWithItsLogsLastLine) {
  const SlurmOptions o = options("failures");
  const auto t = tasks(3);
  write_array_job(o, t);
  std::ofstream(o.work_dir / "out_1.json") << t[1].scene.dump();
  std::ofstream(o.work_dir / "log_0.txt") << "starting\nmillkin-run: cannot read layer.txt\n\n";
  std::ofstream(o.work_dir / "out_2.json") << "{ truncated";
  try {
    collect_array_results(o, t, decode_impact_summary);
    FAIL() << "failed tasks must be reported";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 of 3 array tasks failed"), std::string::npos) << m;
    EXPECT_NE(m.find("no result from array task 0 (bed/rep-0), see " + (o.work_dir / "log_0.txt").string() +
                     ": millkin-run: cannot read layer.txt"), std::string::npos) << m;
    EXPECT_NE(m.find("unreadable result from array task 2 (bed/rep-2)"), std::string::npos) << m;
    EXPECT_EQ(m.find("bed/rep-1"), std::string::npos) << m;
  }
  fs::remove_all(o.work_dir);
}

// With a job id from the submit command, run() polls the queue command until it lists nothing.
TEST(SlurmExecutor, PollsTheQueueUntilTheJobIsGone) {
  SlurmOptions o = options("poll");
  o.poll_seconds = 0.01;
  // The fake sbatch runs the tasks, then says "Submitted batch job 7".
  o.submit_command = {fake("fake_sbatch.sh"), "--print-id=7"};
  // The queue lists job 7 for three polls, then nothing; each poll logs the arguments the executor added.
  const fs::path polls = o.work_dir / "polls";
  o.queue_command = {fake("fake_squeue.sh"), polls.string(), "3", "7_0", "-"};
  fs::create_directories(o.work_dir);
  const auto records = SlurmExecutor(o).run(tasks(2), JobContext());
  EXPECT_EQ(records.size(), 2u);
  const auto calls = lines_of(polls);
  ASSERT_EQ(calls.size(), 4u);
  for (const auto& c : calls) EXPECT_EQ(c, "-h -j 7 -o %i %T %r");  // one argument per word, the format as one
  fs::remove_all(o.work_dir);
}

// A cancelled study scancels its job (here: the cancel command leaves a mark) and throws Cancelled.
TEST(SlurmExecutor, CancelRunsTheCancelCommandWithTheJobId) {
  SlurmOptions o = options("cancel");
  o.poll_seconds = 0.01;
  o.submit_command = {fake("fake_sbatch.sh"), "--no-run", "--print-id=99"};
  o.queue_command = {fake("fake_squeue.sh"), (o.work_dir / "polls").string(), "1000000", "99_0", "-"};  // never finishes
  o.cancel_command = {fake("fake_scancel.sh"), (o.work_dir / "cancelled").string()};
  std::atomic<bool> cancel{false};
  std::size_t reports = 0;
  const JobContext ctx([&](double, std::string_view) { if (++reports == 3) cancel = true; }, &cancel);
  EXPECT_THROW(SlurmExecutor(o).run(tasks(1), ctx), Cancelled);
  EXPECT_EQ(lines_of(o.work_dir / "cancelled"), std::vector<std::string>{"99"});  // the job id appended by the executor
  fs::remove_all(o.work_dir);
}

// A real slurmctld queues a request no partition can meet (reason PartitionConfig) instead of refusing it:
// the executor cancels such a job and fails with the reason rather than wait forever.
TEST(SlurmExecutor, JobPendingForAReasonThatNeverResolvesIsCancelled) {
  SlurmOptions o = options("hopeless");
  o.poll_seconds = 0.01;
  o.submit_command = {fake("fake_sbatch.sh"), "--no-run", "--print-id=12"};
  o.queue_command = {fake("fake_squeue.sh"), (o.work_dir / "polls").string(), "1000000",
                     "12_[0-1] PENDING PartitionConfig", "-"};
  o.cancel_command = {fake("fake_scancel.sh"), (o.work_dir / "cancelled").string()};
  try {
    SlurmExecutor(o).run(tasks(2), JobContext());
    FAIL() << "a job that can never start must be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reason PartitionConfig"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lines_of(o.work_dir / "cancelled"), std::vector<std::string>{"12"});
  // Pending for a reason that passes (Resources, Priority, JobArrayTaskLimit) is waited out: listed twice,
  // then the "job" runs the tasks (the fake sbatch) and leaves the queue.
  o.queue_command = {fake("fake_squeue.sh"), (o.work_dir / "polls-2").string(), "2",
                     "12_[0] PENDING JobArrayTaskLimit", (o.work_dir / "job.sbatch").string()};
  EXPECT_EQ(SlurmExecutor(o).run(tasks(1), JobContext()).size(), 1u);
  EXPECT_EQ(lines_of(o.work_dir / "polls-2").size(), 3u);
  fs::remove_all(o.work_dir);
}

// The spec's partition and time limit go into #SBATCH lines: one that could end the line or open a quote
// is refused before any file is written (the spec's reader refuses them first, study_spec_test.cpp).
TEST(SlurmExecutor, ScriptRefusesOptionsThatCouldChangeItsMeaning) {
  const auto t = tasks(1);
  for (const std::string& bad : std::vector<std::string>{"batch\n#SBATCH --uid=0", "a'b", "a b", std::string(65, 'p')}) {
    SlurmOptions o = options("bad-partition");
    o.partition = bad;
    EXPECT_THROW(sbatch_script(o, 1), std::invalid_argument) << bad;
    EXPECT_THROW(write_array_job(o, t), std::invalid_argument) << bad;
    EXPECT_FALSE(fs::exists(o.work_dir)) << bad;
  }
  for (const std::string bad : {"00:30:00\n#SBATCH --uid=0", "1:00:00'", "0", "00:00:00", "-1", "1:60:00", ""}) {
    SlurmOptions o = options("bad-time");
    o.time_limit = bad;
    EXPECT_THROW(sbatch_script(o, 1), std::invalid_argument) << bad;
  }
  SlurmOptions o = options("bad-name");
  o.job_name = "x\n#SBATCH --uid=0";
  EXPECT_THROW(sbatch_script(o, 1), std::invalid_argument);
}

// What the host configures and what the spec says meet in the options; the spec's partition wins over
// the host's default, and no spec field reaches a command.
TEST(SlurmExecutor, OptionsComeFromTheHostAndTheSpecsJobSettings) {
  SlurmHost host;
  host.submit = {"/opt/slurm/bin/sbatch", "--parsable"};
  host.queue = {"/opt/slurm/bin/squeue"};
  host.cancel = {"/opt/slurm/bin/scancel"};
  host.millkin_run = "/opt/millkin/bin/millkin-run";
  host.default_partition = "batch";
  SlurmJobSettings job;
  job.time_limit = "1-00:00:00";
  job.cpus_per_task = 4;
  job.max_concurrent = 8;
  SlurmOptions o = slurm_options(host, job, "/shared/slurm/study-abc123");
  EXPECT_EQ(o.submit_command, host.submit);
  EXPECT_EQ(o.queue_command, host.queue);
  EXPECT_EQ(o.cancel_command, host.cancel);
  EXPECT_EQ(o.millkin_run, host.millkin_run);
  EXPECT_EQ(o.work_dir, "/shared/slurm/study-abc123");
  EXPECT_EQ(o.partition, "batch");
  EXPECT_EQ(o.time_limit, "1-00:00:00");
  EXPECT_EQ(o.cpus_per_task, 4);
  EXPECT_EQ(o.max_concurrent, 8);
  job.partition = "gpu";
  EXPECT_EQ(slurm_options(host, job, "/w").partition, "gpu");
}

TEST(SlurmExecutor, FailingSubmissionIsReported) {
  SlurmOptions o = options("fail");
  o.submit_command = {"false"};
  SlurmExecutor exec(o);
  EXPECT_THROW(exec.run(tasks(1), JobContext()), std::runtime_error);
  fs::remove_all(o.work_dir);
}

}  // namespace
}  // namespace millkin::study
