// The Slurm executor against a REAL slurmctld + slurmd (scripts/slurm-check.sh starts a one-node cluster
// and runs this binary; SLURM_CONF must point at it). Not registered with ctest: CI has no Slurm.
// Checks what the fake sbatch cannot: the array really runs under slurmstepd, `%a` log names, the
// `%max` throttle, `sbatch --wait` exit status, a rejected submission, task failures, and scancel.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include "slurm_tiny_dem.hpp"
#include "study/dem_runner.hpp"
#include "study/slurm_executor.hpp"

namespace millkin::study {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

SlurmOptions real_options(const std::string& name) {
  SlurmOptions o;  // default submit / queue / cancel commands: the real sbatch --parsable, squeue, scancel
  o.work_dir = fs::temp_directory_path() / ("millkin-real-slurm-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(o.work_dir);
  o.millkin_run = MILLKIN_RUN;
  o.job_name = "millkin-" + name + "-" + std::to_string(::getpid());
  o.poll_seconds = 0.5;
  o.time_limit = "00:05:00";
  return o;
}

// A runner script in front of the real millkin-run (args: dem-impact task_K.json --json OUT --quiet):
// `before` runs first with K set, e.g. to fail, be killed, sleep or log times.
std::string wrapper(const fs::path& dir, const std::string& before) {
  fs::create_directories(dir);
  const fs::path path = dir / "runner.sh";
  std::ofstream(path) << "#!/bin/bash\nK=\"${2#task_}\"; K=\"${K%.json}\"\n" << before << "\nexec '" << MILLKIN_RUN << "' \"$@\"\n";
  fs::permissions(path, fs::perms::owner_all);
  return path.string();
}

std::vector<ImpactTask> tiny_tasks(const fs::path& layer, int n) {
  std::vector<ImpactTask> t;
  for (int k = 0; k < n; ++k)  // aims on a diagonal: different impacts
    t.push_back({"tiny/" + std::to_string(k), tiny_scene(layer, 4.5e-3 + 0.75e-3 * k, 6e-3 + 0.25e-3 * k)});
  return t;
}

std::string failure_of(SlurmExecutor& exec, const std::vector<ImpactTask>& tasks) {
  try {
    exec.run(tasks, JobContext());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool job_listed(const std::string& job_name) {
  FILE* p = ::popen(("squeue -h -n '" + job_name + "' -o %i 2>&1").c_str(), "r");
  char line[256];
  const bool any = p && std::fgets(line, sizeof line, p) != nullptr;
  if (p) ::pclose(p);
  return any;
}

// (a) The records of real array tasks equal the in-process runs to the last bit; the timings of both are
// printed (docs/study.md quotes them).
TEST(RealSlurm, RecordsFromArrayTasksEqualInProcessRuns) {
  ::setenv("OMP_NUM_THREADS", "1", 1);
  omp_set_num_threads(1);
  const SlurmOptions o = real_options("dem");
  const fs::path layer = write_layer(o.work_dir);
  const ImpactRunner in_process = dem_impact_runner();
  for (const int n : {1, 8}) {
    SCOPED_TRACE(std::to_string(n) + " tasks");
    const auto tasks = tiny_tasks(layer, n);
    auto t0 = Clock::now();
    const auto from_slurm = SlurmExecutor(o).run(tasks, JobContext());
    const double slurm_s = seconds_since(t0);
    t0 = Clock::now();
    std::vector<dem::ImpactRecord> want;
    for (const auto& t : tasks) want.push_back(in_process(t.scene, JobContext()));
    const double local_s = seconds_since(t0);
    ASSERT_EQ(from_slurm.size(), tasks.size());
    for (int k = 0; k < n; ++k) {
      SCOPED_TRACE(tasks[k].id);
      ASSERT_FALSE(want[k].events.empty());
      expect_same_record(from_slurm[k], want[k]);
    }
    // Different aims, different impacts: the records are not one result repeated.
    std::set<double> fingerprints;  // the sum of peak forces of a record's events
    for (const auto& r : from_slurm) {
      double sum = 0;
      for (const auto& e : r.events) sum += e.f_n_max;
      fingerprints.insert(sum);
    }
    if (n > 1) {
      EXPECT_GE(fingerprints.size(), 2u);
    }
    std::printf("[timing] %d tiny impacts: Slurm array %.2f s, in-process serial %.2f s, difference per task %.2f s\n", n,
                slurm_s, local_s, (slurm_s - local_s) / n);
    // Every task's log under the name %a gave it, and no literal "%a" file.
    for (int k = 0; k < n; ++k) EXPECT_TRUE(fs::exists(o.work_dir / ("log_" + std::to_string(k) + ".txt"))) << k;
    EXPECT_FALSE(fs::exists(o.work_dir / "log_%a.txt"));
  }
  fs::remove_all(o.work_dir);
}

// (b2) Impacts sharing packings (issue 12 §3): a settle array, then aftercorr impact arrays over a list of
// indices with the %max throttle, under the real slurmctld. Each packing is prepared once (by its settle
// task); every impact reads it from the cache; the records equal in-process runs; the timing is printed.
TEST(RealSlurm, SharedPackingsSettleOnceThenTheirImpactsRunAfterThem) {
  ::setenv("OMP_NUM_THREADS", "1", 1);
  omp_set_num_threads(1);
  SlurmOptions o = real_options("settle");
  o.max_concurrent = 2;
  fs::create_directories(o.work_dir);
  std::vector<ImpactTask> tasks;
  for (int p = 0; p < 3; ++p)
    for (int r = 0; r < 2; ++r) {
      nlohmann::json s = tiny_scene("unused", 4e-3 + 3e-3 * r, 7.5e-3);
      s["bed"] = {{"size", {0.015, 0.015}}, {"plate_material", "steel"}, {"height", 0.002}, {"seed", 10 + p}};
      tasks.push_back({"packing-" + std::to_string(p) + "/" + std::to_string(r), s});
    }
  const auto t0 = Clock::now();
  const auto from_slurm = SlurmExecutor(o).run(tasks, JobContext());
  const double slurm_s = seconds_since(t0);
  ASSERT_EQ(from_slurm.size(), tasks.size());
  auto summary = [&](const std::string& name) {
    std::ifstream in(o.work_dir / name);
    return nlohmann::json::parse(in);
  };
  for (int p = 0; p < 3; ++p) EXPECT_EQ(summary("settled_" + std::to_string(p) + ".json").at("bed").at("source"), "prepared") << p;
  for (std::size_t k = 0; k < tasks.size(); ++k)
    EXPECT_EQ(summary("out_" + std::to_string(k) + ".json").at("bed").at("source"), "cache") << k;
  const ImpactRunner in_process = dem_impact_runner();
  ::setenv("MILLKIN_DATA_DIR", (o.work_dir / "in-process").c_str(), 1);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    SCOPED_TRACE(tasks[k].id);
    expect_same_record(from_slurm[k], in_process(tasks[k].scene, JobContext()));
  }
  ::unsetenv("MILLKIN_DATA_DIR");
  std::printf("[timing] 3 packings x 2 impacts on Slurm (settle array + 2 aftercorr impact arrays, %%2): %.2f s\n",
              slurm_s);
  fs::remove_all(o.work_dir);
}

// (c) A task whose scene is bad: the error names that task and its log, and the log says why.
TEST(RealSlurm, FailedTaskIsNamedWithItsLog) {
  SlurmOptions o = real_options("bad");
  const fs::path layer = write_layer(o.work_dir);
  auto tasks = tiny_tasks(layer, 3);
  tasks[1].id = "tiny/bad-layer";
  tasks[1].scene["bed"]["from_file"] = (o.work_dir / "no-such-layer.txt").string();
  SlurmExecutor exec(o);
  const std::string e = failure_of(exec, tasks);
  EXPECT_NE(e.find("1 of 3 array tasks failed"), std::string::npos) << e;
  EXPECT_NE(e.find("tiny/bad-layer"), std::string::npos) << e;
  EXPECT_NE(e.find((o.work_dir / "log_1.txt").string()), std::string::npos) << e;
  EXPECT_NE(e.find("no-such-layer.txt"), std::string::npos) << "the log's last line says why: " << e;
  EXPECT_TRUE(fs::exists(o.work_dir / "out_0.json"));
  EXPECT_TRUE(fs::exists(o.work_dir / "out_2.json"));
  fs::remove_all(o.work_dir);
}

// (c) A task killed by SIGKILL half-way (before its result is written): named, and no partial result taken.
TEST(RealSlurm, KilledTaskIsNamed) {
  SlurmOptions o = real_options("killed");
  const fs::path layer = write_layer(o.work_dir);
  o.millkin_run = wrapper(o.work_dir, "[[ $K != 1 ]] || kill -KILL $$");
  SlurmExecutor exec(o);
  const std::string e = failure_of(exec, tiny_tasks(layer, 2));
  EXPECT_NE(e.find("1 of 2 array tasks failed"), std::string::npos) << e;
  EXPECT_NE(e.find("array task 1 (tiny/1)"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.work_dir / "out_1.json"));
  fs::remove_all(o.work_dir);
}

// (c) `sbatch --wait` exits with the highest exit status of the array's tasks (0 when all succeed); the
// executor given that submit command still names the failed task rather than only the status.
TEST(RealSlurm, SbatchWaitExitsWithTheWorstTaskStatus) {
  SlurmOptions o = real_options("wait");
  const fs::path layer = write_layer(o.work_dir);
  o.millkin_run = wrapper(o.work_dir, "[[ $K != 1 ]] || exit 7; [[ $K != 2 ]] || exit 5");
  const auto tasks = tiny_tasks(layer, 3);
  const fs::path script = write_array_job(o, tasks);
  const int w = std::system(("sbatch --wait '" + script.string() + "' >/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(w));
  EXPECT_EQ(WEXITSTATUS(w), 7);
  o.submit_command = {"sbatch", "--wait"};
  SlurmExecutor exec(o);
  const std::string e = failure_of(exec, tasks);
  EXPECT_NE(e.find("2 of 3 array tasks failed"), std::string::npos) << e;
  EXPECT_NE(e.find("(tiny/1)"), std::string::npos) << e;
  EXPECT_NE(e.find("(tiny/2)"), std::string::npos) << e;
  // And once all succeed: status 0, and what --wait costs against polling on the same array.
  o.millkin_run = MILLKIN_RUN;
  auto t0 = Clock::now();
  const int ok = std::system(("sbatch --wait '" + write_array_job(o, tasks).string() + "' >/dev/null").c_str());
  const double wait_s = seconds_since(t0);
  EXPECT_TRUE(WIFEXITED(ok) && WEXITSTATUS(ok) == 0);
  o.submit_command = SlurmOptions().submit_command;
  t0 = Clock::now();
  EXPECT_EQ(SlurmExecutor(o).run(tasks, JobContext()).size(), 3u);
  std::printf("[timing] 3 tiny impacts: sbatch --wait %.1f s, sbatch --parsable + squeue every %.1f s: %.1f s\n", wait_s,
              o.poll_seconds, seconds_since(t0));
  fs::remove_all(o.work_dir);
}

// Start and end times each task logs, as (start, end) pairs sorted by start.
std::vector<std::pair<double, double>> task_intervals(const fs::path& dir, int n) {
  std::vector<std::pair<double, double>> spans;
  for (int k = 0; k < n; ++k) {
    std::ifstream in(dir / ("times_" + std::to_string(k) + ".txt"));
    double a = 0, b = 0;
    in >> a >> b;
    spans.push_back({a, b});
  }
  std::sort(spans.begin(), spans.end());
  return spans;
}

// `--array=0-2%1`: never two tasks at once, though the node has CPUs for two; without the limit, two do overlap.
TEST(RealSlurm, ThrottleLimitsConcurrentTasks) {
  SlurmOptions o = real_options("throttle");
  const fs::path layer = write_layer(o.work_dir);
  o.millkin_run = wrapper(o.work_dir, "t0=$(date +%s.%N); sleep 2; echo \"$t0 $(date +%s.%N)\" > times_$K.txt");
  o.max_concurrent = 1;
  EXPECT_EQ(SlurmExecutor(o).run(tiny_tasks(layer, 3), JobContext()).size(), 3u);
  auto spans = task_intervals(o.work_dir, 3);
  for (int k = 1; k < 3; ++k) EXPECT_GE(spans[k].first, spans[k - 1].second) << "tasks " << k - 1 << " and " << k << " overlap";
  o.max_concurrent = 0;
  EXPECT_EQ(SlurmExecutor(o).run(tiny_tasks(layer, 2), JobContext()).size(), 2u);
  spans = task_intervals(o.work_dir, 2);
  EXPECT_LT(spans[1].first, spans[0].second) << "two 1-CPU tasks on a 2-CPU node should run together";
  fs::remove_all(o.work_dir);
}

// More CPUs per task than the node has: Slurm 22.05 (EnforcePartLimits=NO) accepts the job and leaves it
// pending with reason PartitionConfig; the executor cancels it and fails with that reason, at once.
TEST(RealSlurm, JobThatCanNeverStartIsCancelledWithItsReason) {
  SlurmOptions o = real_options("hopeless");
  const fs::path layer = write_layer(o.work_dir);
  o.cpus_per_task = 64;
  SlurmExecutor exec(o);
  const auto t0 = Clock::now();
  const std::string e = failure_of(exec, tiny_tasks(layer, 1));
  EXPECT_NE(e.find("cannot start: pending with reason PartitionConfig"), std::string::npos) << e;
  EXPECT_LT(seconds_since(t0), 10.0);
  bool gone = false;
  for (int i = 0; i < 40 && !gone; ++i) {
    gone = !job_listed(o.job_name);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_TRUE(gone) << "job " << o.job_name << " still in squeue after the executor cancelled it";
  // A partition that does not exist is refused at submission: the error carries sbatch's message.
  o.cpus_per_task = 1;
  o.partition = "no-such-partition";
  SlurmExecutor refused(o);
  const std::string r = failure_of(refused, tiny_tasks(layer, 1));
  EXPECT_NE(r.find("'sbatch --parsable"), std::string::npos) << r;
  EXPECT_NE(r.find("invalid partition"), std::string::npos) << r;
  fs::remove_all(o.work_dir);
}

// The generated script's environment: Slurm sets SLURM_CPUS_PER_TASK from --cpus-per-task, and the script
// hands it on as OMP_NUM_THREADS (the wrapper records it, then runs the real task).
TEST(RealSlurm, TasksGetTheirCpusAsOmpThreads) {
  SlurmOptions o = real_options("cpus");
  const fs::path layer = write_layer(o.work_dir);
  o.cpus_per_task = 2;
  o.millkin_run = wrapper(o.work_dir, "echo \"$SLURM_CPUS_PER_TASK $OMP_NUM_THREADS\" > env_$K.txt");
  EXPECT_EQ(SlurmExecutor(o).run(tiny_tasks(layer, 1), JobContext()).size(), 1u);
  std::ifstream in(o.work_dir / "env_0.txt");
  std::string cpus, threads;
  in >> cpus >> threads;
  EXPECT_EQ(cpus, "2");
  EXPECT_EQ(threads, "2");
  fs::remove_all(o.work_dir);
}

// Cancelling the study while the array runs scancels it: run() throws Cancelled soon, and the job is gone.
TEST(RealSlurm, CancelScancelsTheArray) {
  SlurmOptions o = real_options("cancel");
  const fs::path layer = write_layer(o.work_dir);
  o.millkin_run = wrapper(o.work_dir, "sleep 120");
  std::atomic<bool> cancel{false};
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::seconds(3));
    cancel = true;
  });
  const auto t0 = Clock::now();
  EXPECT_THROW(SlurmExecutor(o).run(tiny_tasks(layer, 2), JobContext(nullptr, &cancel)), Cancelled);
  canceller.join();
  EXPECT_LT(seconds_since(t0), 10.0);
  bool gone = false;
  for (int i = 0; i < 40 && !gone; ++i) {
    gone = !job_listed(o.job_name);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_TRUE(gone) << "job " << o.job_name << " still in squeue 10 s after scancel";
  fs::remove_all(o.work_dir);
}

}  // namespace
}  // namespace millkin::study
