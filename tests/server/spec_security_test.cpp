// What a spec can reach on the server (issue 11, findings 1 and 3): the real engine processes behind the
// real server. A study spec chooses an executor the server offers, by name; a program, shell fragment or
// path in a spec is refused with 400 naming the field, and nothing runs or is read.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "../common/scoped_host_config.hpp"
#include "harness.hpp"
#include "processes.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

json tiny_study(json executor) {
  std::ifstream in(std::string(MILLKIN_EXAMPLES_DIR) + "/study-slurm-tiny.json");
  json spec = json::parse(in);
  spec["executor"] = std::move(executor);
  return spec;
}

class SpecSecurity : public ::testing::Test {
 protected:
  TempDir dir;
  std::unique_ptr<InProcessServer> server;
  void start() {
    auto cfg = test_config(dir.path() / "data");
    cfg.schema_dir = std::string(MILLKIN_API_DIR) + "/schemas";
    server = std::make_unique<InProcessServer>(cfg, millkin::processes());
  }
  // POSTs a spec and returns the problem's reason for `pointer`; fails the test unless the answer is 400.
  std::string refusal(const json& spec, const std::string& pointer, const std::string& process = "study") {
    auto c = server->client();
    auto r = c.Post(("/processes/" + process + "/execution").c_str(), spec.dump(), "application/json");
    if (!r) {
      ADD_FAILURE() << "no response";
      return "";
    }
    EXPECT_EQ(r->status, 400) << r->body;
    const json p = json::parse(r->body);
    for (const auto& e : p.value("errors", json::array()))
      if (e.at("pointer") == pointer) return e.at("reason");
    ADD_FAILURE() << "no error at " << pointer << ": " << r->body;
    return "";
  }
  json jobs() {
    auto c = server->client();
    return body_of(c.Get("/jobs")).at("jobs");
  }
};

// The exact request of the finding, with Slurm offered: refused, no job, and the command never ran.
TEST_F(SpecSecurity, SubmitCommandAttackIsRefusedAndRunsNothing) {
  millkin::testing::ScopedHostConfig slurm{HostConfig{SlurmHost{}}};
  start();
  const auto mark = dir.path() / "x";
  const json attack = tiny_study({{"kind", "slurm"}, {"submit_command", "id > " + mark.string() + "; exit 3 #"}});
  const std::string reason = refusal(attack, "/executor/submit_command");
  EXPECT_NE(reason.find("server configuration"), std::string::npos) << reason;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // were it queued, a worker would have taken it
  EXPECT_FALSE(std::filesystem::exists(mark));
  EXPECT_TRUE(jobs().empty());
}

TEST_F(SpecSecurity, EveryProgramOrPathFieldIsRefusedAsServerConfiguration) {
  millkin::testing::ScopedHostConfig slurm{HostConfig{SlurmHost{}}};
  start();
  for (const char* field : {"queue_command", "cancel_command", "millkin_run", "work_dir"}) {
    const std::string reason = refusal(tiny_study({{"kind", "slurm"}, {field, "/bin/sh"}}), std::string("/executor/") + field);
    EXPECT_NE(reason.find("server configuration"), std::string::npos) << field << ": " << reason;
  }
  EXPECT_TRUE(jobs().empty());
}

// time_limit and partition end up in #SBATCH lines: a newline or quote in them is refused.
TEST_F(SpecSecurity, TimeLimitOrPartitionThatCouldBreakTheScriptIsRefused) {
  millkin::testing::ScopedHostConfig slurm{HostConfig{SlurmHost{}}};
  start();
  refusal(tiny_study({{"kind", "slurm"}, {"time_limit", "00:30:00\n#SBATCH --uid=0"}}), "/executor/time_limit");
  refusal(tiny_study({{"kind", "slurm"}, {"time_limit", "1:00:00'"}}), "/executor/time_limit");
  refusal(tiny_study({{"kind", "slurm"}, {"partition", "batch\n#SBATCH --uid=0"}}), "/executor/partition");
  refusal(tiny_study({{"kind", "slurm"}, {"partition", "a'b"}}), "/executor/partition");
  EXPECT_TRUE(jobs().empty());
}

// A server started without --slurm offers the local executor only.
TEST_F(SpecSecurity, SlurmStudyOnAServerWithoutSlurmIsRefused) {
  millkin::testing::ScopedHostConfig none{HostConfig{}};
  start();
  const std::string reason = refusal(tiny_study({{"kind", "slurm"}}), "/executor/kind");
  EXPECT_NE(reason.find("no Slurm executor"), std::string::npos) << reason;
  EXPECT_TRUE(jobs().empty());
}

json small_dem_impact() {
  std::ifstream in(std::string(MILLKIN_EXAMPLES_DIR) + "/dem-impact-small.json");
  return json::parse(in);
}

// Finding 3: a bed file or a cache directory named by a spec is refused, the same words whether the file
// exists or not, and nothing is created.
TEST_F(SpecSecurity, BedFilesAndCacheDirectoriesAreRefused) {
  start();
  std::string reasons[2];
  int k = 0;
  for (const char* file : {"/etc/passwd", "/nonexistent/bed.txt"}) {
    json spec = small_dem_impact();
    spec["bed"].erase("height");
    spec["bed"]["from_file"] = file;
    reasons[k++] = refusal(spec, "/bed/from_file", "dem-impact");
  }
  EXPECT_NE(reasons[0].find("names a file on the server"), std::string::npos) << reasons[0];
  EXPECT_EQ(reasons[0], reasons[1]);
  json spec = small_dem_impact();
  const auto cache = dir.path() / "elsewhere";
  spec["bed"]["cache_dir"] = cache.string();
  EXPECT_NE(refusal(spec, "/bed/cache_dir", "dem-impact").find("data directory"), std::string::npos);
  json study = tiny_study({{"kind", "local"}});
  study["dem"]["bed_cache_dir"] = cache.string();
  EXPECT_NE(refusal(study, "/dem/bed_cache_dir").find("data directory"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(cache));
  EXPECT_TRUE(jobs().empty());
}

// What the service offers instead of a bed file: the particles inline, through the schema and the engine.
TEST_F(SpecSecurity, AnInlineBedRunsThroughTheService) {
  start();
  json spec = small_dem_impact();
  spec["bed"].erase("height");
  spec["bed"]["particles"] = {{0.005, 0.005, 0.001, 0.001, 0}, {0.015, 0.015, 0.001, 0.001, 0}};
  spec["end"] = {{"max_time", 0.001}};
  auto c = server->client();
  const json job = post_job(c, "dem-impact", spec);
  const json end = wait_job(c, job.at("jobID"), is_finished, std::chrono::minutes(2));
  ASSERT_EQ(end.at("status"), "successful") << end.dump();
  const json results = body_of(c.Get(("/jobs/" + end.at("jobID").get<std::string>() + "/results").c_str()));
  EXPECT_EQ(results.at("summary").at("bed").at("source"), "inline");
  EXPECT_EQ(results.at("summary").at("particles"), 2);
}

}  // namespace
}  // namespace millkin::server::testing
