// The executor section of a study spec and the host it runs on (issue 11, finding 1: a spec's
// submit_command once reached popen()). A spec chooses an executor the host offers, by name, with a few
// checked knobs; it never names a program, a shell fragment or a path.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "common/host_config.hpp"
#include "common/validation.hpp"
#include "../common/scoped_host_config.hpp"
#include "study/study_process.hpp"
#include "study/study_spec.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

namespace fs = std::filesystem;

std::vector<FieldError> errors_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

std::vector<FieldError> spec_errors(const nlohmann::json& j) {
  return errors_of([&] { parse_study_spec(j); });
}

const FieldError* at(const std::vector<FieldError>& errors, const std::string& pointer) {
  for (const auto& e : errors)
    if (e.pointer == pointer) return &e;
  return nullptr;
}

nlohmann::json with_executor(nlohmann::json executor) {
  auto j = testing::small_study();
  j["executor"] = std::move(executor);
  return j;
}

using ScopedHost = millkin::testing::ScopedHostConfig;

fs::path fresh_dir(const std::string& name) {
  std::random_device rd;
  const fs::path d = fs::temp_directory_path() / ("millkin-" + name + "-" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

TEST(ExecutorSpec, ProgramsAndPathsAreRefusedAsServerConfiguration) {
  for (const char* field : {"submit_command", "queue_command", "cancel_command", "millkin_run", "work_dir"}) {
    const auto errors = spec_errors(with_executor({{"kind", "slurm"}, {field, "id > /tmp/x; exit 3 #"}}));
    const FieldError* e = at(errors, std::string("/executor/") + field);
    ASSERT_NE(e, nullptr) << field;
    EXPECT_NE(e->reason.find("server configuration"), std::string::npos) << e->reason;
    EXPECT_EQ(errors.size(), 1u) << field << ": one error, not also 'unknown field'";
  }
}

TEST(ExecutorSpec, TimeLimitMustBeSlurmsFormat) {
  for (const char* good : {"90", "00:30:00", "1:00:00", "2-12:00:00", "0-00:00:01"}) {
    const auto s = parse_study_spec(with_executor({{"kind", "slurm"}, {"time_limit", good}}));
    EXPECT_EQ(s.executor.slurm_job.time_limit, good);
  }
  for (const char* bad : {"00:30:00\n#SBATCH --uid=0", "1:00:00'", "00:30:00\"", "0", "00:00:00", "1:60:00", "100:00:00",
                          "", "1-", "-1", "1:00", "infinite", "1234567"}) {
    const auto errors = spec_errors(with_executor({{"kind", "slurm"}, {"time_limit", bad}}));
    ASSERT_NE(at(errors, "/executor/time_limit"), nullptr) << bad;
  }
}

TEST(ExecutorSpec, PartitionMustBeAPlainName) {
  for (const char* good : {"batch", "gpu-a100_x.1"}) {
    EXPECT_EQ(parse_study_spec(with_executor({{"kind", "slurm"}, {"partition", good}})).executor.slurm_job.partition, good);
  }
  for (const std::string& bad : std::vector<std::string>{"batch\n#SBATCH --uid=0", "a'b", "a\"b", "a b", "a,b", "", std::string(65, 'p')}) {
    const auto errors = spec_errors(with_executor({{"kind", "slurm"}, {"partition", bad}}));
    const FieldError* e = at(errors, "/executor/partition");
    ASSERT_NE(e, nullptr) << bad;
    EXPECT_NE(e->reason.find("1 to 64"), std::string::npos) << e->reason;
  }
}

TEST(ExecutorSpec, SlurmIsRefusedWhereTheHostOffersNone) {
  const auto spec = with_executor({{"kind", "slurm"}});
  {
    ScopedHost none{HostConfig{}};
    const auto errors = errors_of([&] { validate_spec(spec); });
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].pointer, "/executor/kind");
    EXPECT_NE(errors[0].reason.find("no Slurm executor"), std::string::npos) << errors[0].reason;
    EXPECT_THROW(run_process(spec, JobContext()), ValidationError);
    EXPECT_NO_THROW(validate_spec(with_executor({{"kind", "local"}})));
  }
  ScopedHost slurm{HostConfig{SlurmHost{}}};
  EXPECT_NO_THROW(validate_spec(spec));
}

// The finding's attack, through the engine: refused by validate_spec and by run_process, nothing runs.
TEST(ExecutorSpec, TheSubmitCommandAttackRunsNothing) {
  const fs::path d = fresh_dir("attack");
  const fs::path mark = d / "pwned";
  ScopedHost slurm{HostConfig{SlurmHost{}}};
  const auto spec = with_executor({{"kind", "slurm"}, {"submit_command", "touch " + mark.string() + "; exit 3 #"}});
  const auto errors = errors_of([&] { validate_spec(spec); });
  ASSERT_NE(at(errors, "/executor/submit_command"), nullptr);
  EXPECT_THROW(run_process(spec, JobContext()), ValidationError);
  EXPECT_FALSE(fs::exists(mark));
  fs::remove_all(d);
}

nlohmann::json tiny_slurm_study() {
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/study-slurm-tiny.json");
  return nlohmann::json::parse(in);
}

std::vector<fs::path> entries(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir)) found.push_back(e.path());
  return found;
}

// The host's programs run the study's array in a directory of its own under the host's work root: removed
// when the study succeeds, kept (with the task logs) when it fails.
TEST(ExecutorSpec, EachStudyGetsItsOwnWorkDirectoryUnderTheHostsRoot) {
  const fs::path d = fresh_dir("slurm-host");
  ::setenv("MILLKIN_DATA_DIR", (d / "data").c_str(), 1);  // the bed cache, away from the test's cwd
  ::setenv("OMP_NUM_THREADS", "1", 1);
  SlurmHost host;
  host.submit = {std::string(MILLKIN_TEST_DIR) + "/fake_sbatch.sh", "--wait"};
  host.millkin_run = MILLKIN_RUN;
  host.work_root = d / "root";
  {
    ScopedHost slurm{HostConfig{host}};
    const ProcessResult r = run_process(tiny_slurm_study(), JobContext());
    EXPECT_EQ(r.summary.at("performance").at("impacts"), 12);  // 3 beds, 4 packings of 1 impact
    EXPECT_TRUE(entries(host.work_root).empty()) << "a successful study leaves no work directory behind";
  }
  host.millkin_run = std::string(MILLKIN_TEST_DIR) + "/fake_millkin_run.sh";  // gives no impact record: tasks fail
  ScopedHost failing{HostConfig{host}};
  EXPECT_THROW(run_process(tiny_slurm_study(), JobContext()), std::runtime_error);
  const auto kept = entries(host.work_root);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].filename().string().rfind("study-", 0), 0u) << kept[0];
  EXPECT_TRUE(fs::exists(kept[0] / "job.sbatch"));
  std::ifstream script(kept[0] / "job.sbatch");
  const std::string text{std::istreambuf_iterator<char>(script), {}};
  EXPECT_NE(text.find("cd '" + kept[0].string() + "'"), std::string::npos) << text;
  ::unsetenv("MILLKIN_DATA_DIR");
  fs::remove_all(d);
}

}  // namespace
}  // namespace millkin::study
