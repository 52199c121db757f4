// The Slurm executor against fake sbatch/squeue/scancel/millkin-run (shell scripts this test writes): the
// fakes keep each Slurm job's state in a file; the test plays the cluster by running a job's batch script
// itself. Covers submission, the state mapping, cancel, collection (success and failure), the store's
// migration, and a restarted server re-attaching to its jobs. The real Slurm: scripts/slurm-service-check.sh.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "common/process_result_json.hpp"
#include "harness.hpp"
#include "server/clock.hpp"
#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/result_storage.hpp"
#include "server/slurm_job_executor.hpp"
#include "server/sqlite_db.hpp"

namespace millkin::server::testing {
namespace {

namespace fs = std::filesystem;

void write_program(const fs::path& file, const std::string& text) {
  std::ofstream(file) << "#!/bin/bash\n" << text;
  ::chmod(file.c_str(), 0755);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A pretend cluster: the programs, the state files (D/state.N) and a way to run a job.
class FakeSlurm {
 public:
  explicit FakeSlurm(const fs::path& dir) : d_(dir / "fake-slurm") {
    fs::create_directories(d_);
    const std::string D = d_.string();
    write_program(d_ / "sbatch",
                  "n=$(( $(cat '" + D + "/next' 2>/dev/null || echo 100) + 1 ))\necho $n > '" + D + "/next'\n"
                  "echo \"$n ${@: -1}\" >> '" + D + "/submitted'\n" + set_state_line("PENDING", "$n") + "echo $n\n");
    // squeue -h -j IDS -o FORMAT: "ID STATE REASON" of each id it knows; one unknown id is an error, as in Slurm.
    write_program(d_ / "squeue",
                  "echo \"$*\" >> '" + D + "/squeue-calls'\nIFS=, read -ra ids <<< \"$3\"\n"
                  "for i in \"${ids[@]}\"; do\n"
                  "  if [[ -f '" + D + "/state.'$i ]]; then echo \"$i $(cat '" + D + "/state.'$i) None\";\n"
                  "  elif (( ${#ids[@]} == 1 )); then echo 'slurm_load_jobs error: Invalid job id specified'; exit 1; fi\n"
                  "done\n");
    write_program(d_ / "scancel", "echo $1 >> '" + D + "/cancelled'\n" + set_state_line("CANCELLED", "$1"));
    // millkin-run PROCESS SPEC --result FILE ...: a spec holding "fail" fails as the real one does.
    write_program(d_ / "millkin-run",
                  "spec=$(cat \"$2\")\n"
                  "if [[ $spec == *leakpath* ]]; then echo \"millkin-run: cannot read $PWD/$2\" >&2; exit 1; fi\n"
                  "if [[ $spec == *badresult* ]]; then echo 'not json' > \"$4\"; exit 0; fi\n"
                  "if [[ $spec == *fail* ]]; then echo 'millkin-run: the bed would not settle' >&2; exit 1; fi\n"
                  "printf '\\r[ 50.0%%] half way' >&2\n"
                  "echo '{\"summary\":{\"process\":\"'$1'\",\"spec\":'\"$spec\"'},\"arrays\":[{\"name\":\"x\",\"shape\":[3],"
                  "\"units\":\"m\",\"description\":\"d\",\"values\":[1,2.5,\"NaN\"]}]}' > \"$4\"\n");
  }
  // From now on sbatch refuses every script, naming it (as the real one does for a file it cannot read).
  void break_sbatch() {
    write_program(d_ / "sbatch", "echo \"sbatch: error: Unable to open file ${@: -1}\" >&2\nexit 1\n");
  }
  SlurmJobConfig config(const fs::path& work_root) const {
    SlurmJobConfig c;
    c.submit = {(d_ / "sbatch").string(), "--parsable"};
    c.queue = {(d_ / "squeue").string()};
    c.cancel = {(d_ / "scancel").string()};
    c.accounting = {};
    c.millkin_run = (d_ / "millkin-run").string();
    c.work_root = work_root;
    c.poll_interval = std::chrono::milliseconds(20);
    return c;
  }
  // The "N SCRIPT" lines sbatch was called with.
  std::vector<std::pair<std::string, fs::path>> submitted() const {
    std::vector<std::pair<std::string, fs::path>> out;
    std::ifstream in(d_ / "submitted");
    for (std::string n, script; in >> n >> script;) out.emplace_back(n, script);
    return out;
  }
  // Written whole and renamed into place: squeue's `cat` of a file being rewritten would read it empty, and
  // an empty state reads as one Slurm never prints (the executor takes it for ended: a flaky test).
  void set_state(const std::string& n, const std::string& state) {
    const fs::path tmp = d_ / ("state." + n + ".tmp");
    std::ofstream(tmp) << state << "\n";
    fs::rename(tmp, d_ / ("state." + n));
  }
  void purge(const std::string& n) { fs::remove(d_ / ("state." + n)); }  // slurmctld forgets it (MinJobAge)
  // Runs job N's batch script as slurmd would (its output to the job's log, SLURM_JOB_ID set).
  int run(const std::string& n, const fs::path& script) {
    set_state(n, "RUNNING");
    const fs::path log = script.parent_path() / ("slurm-" + n + ".log");
    const std::string cmd = "SLURM_JOB_ID=" + n + " bash '" + script.string() + "' > '" + log.string() + "' 2>&1";
    return std::system(cmd.c_str());
  }
  std::string cancelled() const { return read_text(d_ / "cancelled"); }

 private:
  // The shell line that sets job ID's state as set_state does (whole, then renamed into place).
  std::string set_state_line(const std::string& state, const std::string& id) const {
    const std::string f = "'" + d_.string() + "/state.'" + id;
    return "echo " + state + " > " + f + ".tmp && mv " + f + ".tmp " + f + "\n";
  }
  fs::path d_;
};

// The fake runner's jobs hold a spec it reads ({"n":1} unless a test asks for a failure mode).
JobRecord slurm_job(const std::string& id, const std::string& spec = R"({"n":1})") { return accepted_job(id, spec); }

template <class F>
// A liveness deadline, not a timing claim: 30 s, since the sanitizer pass in CI runs these beside other tests on
// two cores (a re-attach test once took over 10 s there; it passes in 0.6 s alone).
bool eventually(F condition, std::chrono::milliseconds limit = std::chrono::milliseconds(30000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

struct Service {
  Service(const fs::path& data, const FakeSlurm& slurm, bool recover = false)
      : store(data / "jobs.sqlite"), storage(data, {}) {
    if (recover) report = store.recover(2, /*keep_slurm_jobs=*/true);
    executor = std::make_unique<SlurmJobExecutor>(store, storage, metrics, slurm.config(data / "slurm"), data, 10,
                                                  std::chrono::seconds(600));
  }
  std::string status_of(const std::string& id) { return store.get(id)->status; }
  JobStore store;
  ResultStorage storage;
  Metrics metrics;
  RecoveryReport report;
  std::unique_ptr<SlurmJobExecutor> executor;
};

TEST(SlurmJobExecutor, SubmitsRunsAndCollectsAJobLikeALocalOne) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  Service s(dir.path(), slurm);
  s.store.insert(slurm_job("j1"));
  ASSERT_TRUE(s.executor->try_reserve());
  s.executor->submit("j1");
  ASSERT_TRUE(eventually([&] { return slurm.submitted().size() == 1; }));
  const auto [n, script] = slurm.submitted()[0];
  EXPECT_EQ(script, dir.path() / "slurm" / "j1" / "job.sbatch");
  EXPECT_EQ(read_text(dir.path() / "slurm" / "j1" / "spec.json"), "{\"n\":1}\n");
  ASSERT_TRUE(eventually([&] { return s.store.get("j1")->slurm_job_id == n; }));
  // PENDING in Slurm: still accepted, counted as queued.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(s.status_of("j1"), status::kAccepted);
  EXPECT_EQ(s.executor->queued(), 1u);
  EXPECT_EQ(s.executor->running(), 0u);
  // RUNNING: running, with the progress the runner's log shows.
  slurm.set_state(n, "RUNNING");
  std::ofstream(dir.path() / "slurm" / "j1" / ("slurm-" + n + ".log")) << "\r[ 37.5%] impact 3 of 8";
  ASSERT_TRUE(eventually([&] { return s.store.get("j1")->progress == 37; }));
  EXPECT_EQ(s.status_of("j1"), status::kRunning);
  EXPECT_EQ(s.store.get("j1")->message, "impact 3 of 8");
  EXPECT_EQ(s.executor->running(), 1u);
  // The script runs; COMPLETED: collected into the server's HDF5 file, checksummed, directory removed.
  ASSERT_EQ(slurm.run(n, script), 0);
  slurm.set_state(n, "COMPLETED");
  ASSERT_TRUE(eventually([&] { return s.status_of("j1") == status::kSuccessful; }));
  const auto j = s.store.get("j1");
  EXPECT_EQ(j->result_path, "results/j1.h5");
  EXPECT_TRUE(fs::exists(dir.path() / "results" / "j1.h5"));
  EXPECT_TRUE(j->result_checksum->starts_with("fnv1a64:"));
  EXPECT_EQ(nlohmann::json::parse(*j->summary)["spec"]["n"], 1);
  EXPECT_EQ(nlohmann::json::parse(*j->arrays)[0]["name"], "x");
  // The directory and the gauges follow just after the store's write.
  EXPECT_TRUE(eventually([&] { return !fs::exists(dir.path() / "slurm" / "j1"); }));
  EXPECT_TRUE(eventually([&] { return s.executor->running() == 0 && s.executor->queued() == 0; }));
}

TEST(SlurmJobExecutor, ScriptRunsTheRunnerWithTheServersSlurmAndNoShellWordsFromTheSpec) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  SlurmJobConfig c = slurm.config(dir.path() / "slurm");
  c.partition = "batch";
  c.cpus_per_job = 4;
  const std::string s = slurm_job_script(c, "abc123", "dem-impact", dir.path() / "slurm/abc123", dir.path(),
                                         std::chrono::seconds(3601));
  EXPECT_NE(s.find("#SBATCH --job-name=millkin-abc123\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=4\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --time=61\n"), std::string::npos);  // minutes, rounded up
  EXPECT_NE(s.find("#SBATCH --partition=batch\n"), std::string::npos);
  EXPECT_NE(s.find("' dem-impact spec.json --result \"result-${S}.json\""), std::string::npos);
  EXPECT_NE(s.find("--slurm-partition batch"), std::string::npos);
  EXPECT_THROW(slurm_job_script(c, "a;b", "echo", dir.path(), dir.path(), std::chrono::seconds(0)), std::invalid_argument);
  EXPECT_THROW(slurm_job_script(c, "ab", "echo", dir.path() / "it's", dir.path(), std::chrono::seconds(0)),
               std::invalid_argument);
  EXPECT_EQ(slurm_job_script(c, "ab", "echo", dir.path(), dir.path(), std::chrono::seconds(0)).find("--time"),
            std::string::npos);
}

TEST(SlurmJobExecutor, MapsSlurmStates) {
  EXPECT_EQ(slurm_phase("PENDING"), SlurmPhase::kWaiting);
  EXPECT_EQ(slurm_phase("REQUEUED"), SlurmPhase::kWaiting);
  EXPECT_EQ(slurm_phase("RUNNING"), SlurmPhase::kRunning);
  EXPECT_EQ(slurm_phase("CONFIGURING"), SlurmPhase::kRunning);
  EXPECT_EQ(slurm_phase("COMPLETING"), SlurmPhase::kRunning);  // files may still be settling
  EXPECT_EQ(slurm_phase("SUSPENDED"), SlurmPhase::kRunning);
  for (const char* ended : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY", "PREEMPTED"})
    EXPECT_EQ(slurm_phase(ended), SlurmPhase::kEnded) << ended;
  EXPECT_TRUE(slurm_never_starts("PartitionTimeLimit"));
  EXPECT_FALSE(slurm_never_starts("Resources"));
  EXPECT_FALSE(slurm_never_starts("Priority"));
}

TEST(SlurmJobExecutor, AFailedRunFailsTheJobWithTheRunnersMessage) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  Service s(dir.path(), slurm);
  s.store.insert(slurm_job("bad", R"({"fail":true})"));
  s.executor->submit("bad");
  ASSERT_TRUE(eventually([&] { return s.store.get("bad")->slurm_job_id.has_value(); }));
  const auto [n, script] = slurm.submitted()[0];
  EXPECT_NE(slurm.run(n, script), 0);
  slurm.purge(n);  // gone from squeue altogether: the files decide
  ASSERT_TRUE(eventually([&] { return s.status_of("bad") == status::kFailed; }));
  const std::string m = s.store.get("bad")->message;
  EXPECT_TRUE(m.starts_with("engine error: the bed would not settle [log: ")) << m;
  EXPECT_TRUE(fs::exists(dir.path() / "slurm" / "bad" / ("slurm-" + n + ".log")));  // kept for the user
}

// Issue 11 §3: no absolute path in a response. The runner's log, an unreadable result and sbatch's own
// error name files by where they are; the job's message names them in the work directory, programs by name.
bool names_a_server_path(const std::string& message, const fs::path& dir) {
  return message.find(dir.string()) != std::string::npos || has_absolute_path(message);
}

TEST(SlurmJobExecutor, FailureMessagesNameNoServerPath) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  {
    Service s(dir.path(), slurm);
    s.store.insert(slurm_job("leak", R"({"leakpath":true})"));
    s.store.insert(slurm_job("garbled", R"({"badresult":true})"));
    s.executor->submit("leak");
    s.executor->submit("garbled");
    ASSERT_TRUE(eventually([&] { return slurm.submitted().size() == 2; }));
    for (const auto& [n, script] : slurm.submitted()) {
      slurm.run(n, script);
      slurm.purge(n);
    }
    ASSERT_TRUE(eventually([&] { return s.status_of("leak") == status::kFailed && s.status_of("garbled") == status::kFailed; }));
    const std::string leak = s.store.get("leak")->message, garbled = s.store.get("garbled")->message;
    EXPECT_FALSE(names_a_server_path(leak, dir.path())) << leak;
    EXPECT_NE(leak.find("cannot read leak/spec.json"), std::string::npos) << leak;
    EXPECT_NE(leak.find("[log: leak/slurm-"), std::string::npos) << leak;
    EXPECT_FALSE(names_a_server_path(garbled, dir.path())) << garbled;
    EXPECT_NE(garbled.find("(garbled/result-"), std::string::npos) << garbled;
  }
  slurm.break_sbatch();
  TempDir other;
  Service s(other.path(), slurm);
  s.store.insert(slurm_job("refused"));
  s.executor->submit("refused");
  ASSERT_TRUE(eventually([&] { return s.status_of("refused") == status::kFailed; }));
  const std::string refused = s.store.get("refused")->message;
  EXPECT_FALSE(names_a_server_path(refused, other.path()) || names_a_server_path(refused, dir.path())) << refused;
  EXPECT_NE(refused.find("Unable to open file refused/job.sbatch"), std::string::npos) << refused;
}

TEST(SlurmJobExecutor, AJobKilledByTheClusterFailsWithItsState) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  Service s(dir.path(), slurm);
  s.store.insert(slurm_job("t"));
  s.executor->submit("t");
  ASSERT_TRUE(eventually([&] { return s.store.get("t")->slurm_job_id.has_value(); }));
  const std::string n = *s.store.get("t")->slurm_job_id;
  slurm.set_state(n, "RUNNING");
  ASSERT_TRUE(eventually([&] { return s.status_of("t") == status::kRunning; }));
  slurm.set_state(n, "TIMEOUT");  // no exit file, no result
  ASSERT_TRUE(eventually([&] { return s.status_of("t") == status::kFailed; }));
  EXPECT_TRUE(s.store.get("t")->message.starts_with("stopped: exceeded the server's job time limit of 600 s (Slurm job " + n))
      << s.store.get("t")->message;
}

TEST(SlurmJobExecutor, CancelScancelsTheSlurmJob) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  Service s(dir.path(), slurm);
  s.store.insert(slurm_job("c"));
  s.executor->submit("c");
  ASSERT_TRUE(eventually([&] { return s.store.get("c")->slurm_job_id.has_value(); }));
  const std::string n = *s.store.get("c")->slurm_job_id;
  slurm.set_state(n, "RUNNING");
  ASSERT_TRUE(eventually([&] { return s.status_of("c") == status::kRunning; }));
  ASSERT_EQ(s.store.dismiss("c"), status::kRunning);
  EXPECT_FALSE(s.store.get("c")->finished.has_value());
  s.executor->cancel("c");
  ASSERT_TRUE(eventually([&] { return s.store.get("c")->finished.has_value(); }));  // acknowledged once Slurm ended it
  EXPECT_EQ(slurm.cancelled(), n + "\n");
  EXPECT_EQ(s.store.get("c")->message, "cancelled while running");
  EXPECT_TRUE(eventually([&] { return s.executor->running() == 0; }));
}

TEST(SlurmJobExecutor, ARestartedServerReattachesAndCollectsWhatFinishedWhileItWasDown) {
  TempDir dir;
  FakeSlurm slurm(dir.path());
  std::string n_done, n_running;
  {
    Service s(dir.path(), slurm);
    for (const char* id : {"done", "running", "waiting"}) {
      s.store.insert(accepted_job(id));
      s.executor->submit(id);
    }
    ASSERT_TRUE(eventually([&] { return slurm.submitted().size() == 3; }));
    ASSERT_TRUE(eventually([&] { return s.store.get("waiting")->slurm_job_id.has_value(); }));
    n_done = *s.store.get("done")->slurm_job_id;
    n_running = *s.store.get("running")->slurm_job_id;
    slurm.set_state(n_done, "RUNNING");
    slurm.set_state(n_running, "RUNNING");
    ASSERT_TRUE(eventually([&] { return s.status_of("done") == status::kRunning && s.status_of("running") == status::kRunning; }));
    s.executor->stop();  // the server goes away; Slurm does not
  }
  // While no server watches: one job finishes and is purged from squeue.
  ASSERT_EQ(slurm.run(n_done, slurm.submitted()[0].second), 0);
  slurm.purge(n_done);
  Service s(dir.path(), slurm, /*recover=*/true);
  EXPECT_EQ(s.report.in_slurm, (std::vector<std::string>{"done", "running", "waiting"}));
  EXPECT_TRUE(s.report.requeued.empty());  // nothing runs twice
  EXPECT_TRUE(s.report.queued.empty());
  for (const auto& id : s.report.in_slurm) s.executor->resume(id);
  ASSERT_TRUE(eventually([&] { return s.status_of("done") == status::kSuccessful; }));
  EXPECT_TRUE(fs::exists(dir.path() / "results" / "done.h5"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(s.status_of("running"), status::kRunning);
  EXPECT_EQ(s.status_of("waiting"), status::kAccepted);
  EXPECT_EQ(slurm.submitted().size(), 3u);  // re-attached, not submitted again
  EXPECT_TRUE(eventually([&] { return s.executor->running() == 1 && s.executor->queued() == 1; }));
  ASSERT_EQ(slurm.run(n_running, slurm.submitted()[1].second), 0);
  slurm.set_state(n_running, "COMPLETED");
  ASSERT_TRUE(eventually([&] { return s.status_of("running") == status::kSuccessful; }));
}

TEST(SlurmJobExecutor, ALocalRestartForgetsSlurmJobIdsAndRunsTheJobsItself) {
  TempDir dir;
  {
    JobStore store(dir.path() / "jobs.sqlite");
    store.insert(slurm_job("a"));
    ASSERT_TRUE(store.set_slurm_job_id("a", "7"));
    EXPECT_FALSE(store.set_slurm_job_id("a", "8"));  // recorded once
    ASSERT_TRUE(store.start("a"));
  }
  JobStore store(dir.path() / "jobs.sqlite");
  const RecoveryReport r = store.recover(2, /*keep_slurm_jobs=*/false);
  EXPECT_EQ(r.requeued, std::vector<std::string>{"a"});
  EXPECT_TRUE(r.in_slurm.empty());
  EXPECT_FALSE(store.get("a")->slurm_job_id.has_value());
}

// What millkin-run --result writes is what the server stores: every double exactly, NaN and infinities too.
TEST(ProcessResultJson, RoundTripsEveryValueExactly) {
  ProcessResult r;
  r.summary = {{"F", 0.1 + 0.2}};
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  r.arrays.push_back({"a/b", {2, 3}, {0.1 + 0.2, 1e-308, -0.0, nan, inf, -inf}, "m", "d"});
  TempDir dir;
  write_process_result_file(dir.path() / "r.json", r);
  EXPECT_FALSE(fs::exists(dir.path() / "r.json.part"));
  const ProcessResult back = process_result_from_json(nlohmann::json::parse(read_text(dir.path() / "r.json")));
  EXPECT_EQ(back.summary, r.summary);
  ASSERT_EQ(back.arrays.size(), 1u);
  const auto& a = back.arrays[0];
  EXPECT_EQ(a.name, "a/b");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.units, "m");
  EXPECT_EQ(a.description, "d");
  ASSERT_EQ(a.values.size(), 6u);
  EXPECT_EQ(a.values[0], 0.1 + 0.2);
  EXPECT_EQ(a.values[1], 1e-308);
  EXPECT_TRUE(std::signbit(a.values[2]));
  EXPECT_TRUE(std::isnan(a.values[3]));
  EXPECT_EQ(a.values[4], inf);
  EXPECT_EQ(a.values[5], -inf);
  EXPECT_THROW(process_result_from_json({{"summary", {}}, {"arrays", {{{"name", "x"}}}}}), std::invalid_argument);
}

TEST(JobStoreMigration, ADatabaseWithoutTheSlurmColumnGetsIt) {
  TempDir dir;
  {
    Database db(dir.path() / "jobs.sqlite");  // the schema before the Slurm executor
    db.exec(R"sql(CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE,
      process TEXT NOT NULL, status TEXT NOT NULL, progress INTEGER NOT NULL DEFAULT 0, message TEXT NOT NULL DEFAULT '',
      spec TEXT NOT NULL, input_hash TEXT NOT NULL, engine_version TEXT NOT NULL, created TEXT NOT NULL, started TEXT,
      finished TEXT, updated TEXT NOT NULL, attempts INTEGER NOT NULL DEFAULT 0, summary TEXT, arrays TEXT,
      result_path TEXT, result_checksum TEXT, reused_from TEXT);
      INSERT INTO jobs (id, process, status, spec, input_hash, engine_version, created, updated)
        VALUES ('old', 'echo', 'accepted', '{}', 'h', '0', 't', 't');)sql");
  }
  JobStore store(dir.path() / "jobs.sqlite");
  const auto old = store.get("old");
  ASSERT_TRUE(old.has_value());
  EXPECT_FALSE(old->slurm_job_id.has_value());
  EXPECT_TRUE(store.set_slurm_job_id("old", "42"));
  EXPECT_EQ(store.get("old")->slurm_job_id, "42");
  JobStore again(dir.path() / "jobs.sqlite");  // a second open finds the column and adds nothing
  EXPECT_EQ(again.get("old")->slurm_job_id, "42");
}

}  // namespace
}  // namespace millkin::server::testing
