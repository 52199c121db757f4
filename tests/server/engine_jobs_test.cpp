// The real engine processes through the real server: a small PBM and a tiny DEM impact submitted over
// HTTP must give exactly what the same process gives when run directly (the service adds nothing and
// loses nothing), and the HDF5 download must hold the engine's arrays bit for bit.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <set>

#include "harness.hpp"
#include "processes.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

json read_example(const std::string& name) {
  std::ifstream in(std::string(MILLKIN_EXAMPLES_DIR) + "/" + name);
  if (!in) throw std::runtime_error("missing example " + name);
  return json::parse(in);
}

std::vector<double> read_dataset(const std::filesystem::path& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot open " + file.string());
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) {
    H5Fclose(f);
    throw std::runtime_error("no dataset " + name);
  }
  const hid_t space = H5Dget_space(d);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return v;
}

// The real server with the real engine processes on a fresh data directory, which also holds the engines'
// caches, as millkin-server's main sets it (MILLKIN_DATA_DIR, an absolute path; unset again at the end).
struct EngineServer {
  TempDir dir;
  ServerConfig config = [this] {
    auto c = test_config(dir.path());
    c.schema_dir = std::string(MILLKIN_API_DIR) + "/schemas";
    ::setenv("MILLKIN_DATA_DIR", std::filesystem::absolute(dir.path()).c_str(), 1);
    return c;
  }();
  InProcessServer server{config, millkin::processes()};
  ~EngineServer() { ::unsetenv("MILLKIN_DATA_DIR"); }
};

void expect_service_matches_engine(const std::string& process, const std::string& example) {
  EngineServer s;
  auto c = s.server.client();
  const json spec = read_example(example);
  const json job = post_job(c, process, spec);
  const json end = wait_job(c, job.at("jobID"), is_finished, std::chrono::minutes(5));
  ASSERT_EQ(end.at("status"), "successful") << end.dump();
  const std::string id = end.at("jobID");
  const json results = body_of(c.Get(("/jobs/" + id + "/results").c_str()));

  const ProcessResult direct = find_process(process)->run(spec, JobContext());
  // Equal except for what measures the run itself (wall times, and whether a DEM bed came from the cache).
  const std::set<std::string> run_dependent = {"/solver/wall_seconds", "/performance/wall_s",
                                               "/performance/particle_steps_per_s", "/bed/source"};
  const json diff = json::diff(results.at("summary"), json::parse(direct.summary.dump()));
  for (const auto& d : diff) EXPECT_TRUE(run_dependent.count(d.at("path"))) << "differs: " << d.dump();
  // No response says where the server keeps its files (issue 11, finding 3): no absolute path anywhere.
  const json leaves = results.at("summary").flatten();
  for (const auto& leaf : leaves.items()) {
    if (leaf.value().is_string()) {
      EXPECT_NE(leaf.value().get<std::string>().rfind('/', 0), 0u) << leaf.key() << ": " << leaf.value();
    }
  }
  if (process == "dem-impact") {
    EXPECT_EQ(results.at("summary").at("bed").at("path").get<std::string>().rfind("beds/bed-", 0), 0u);
  }
  ASSERT_EQ(results.at("arrays").size(), direct.arrays.size());

  auto h5 = c.Get(("/jobs/" + id + "/results.h5").c_str());
  ASSERT_EQ(h5->status, 200);
  const auto file = s.dir.path() / "download.h5";
  std::ofstream(file, std::ios::binary) << h5->body;
  for (const auto& a : direct.arrays) EXPECT_EQ(read_dataset(file, a.name), a.values) << a.name;
}

TEST(EngineJobs, SmallPbmThroughTheServiceMatchesTheEngine) { expect_service_matches_engine("pbm", "pbm-linear.json"); }

TEST(EngineJobs, TinyDemImpactThroughTheServiceMatchesTheEngine) {
  expect_service_matches_engine("dem-impact", "dem-impact-small.json");
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

// Issue 11, finding 4: DELETE stops a DEM job in its set-up phase too. A 0.25 mm bed of ~170,000
// particles takes seconds per 200 settling steps (the block between two rest checks, where the engine
// used to look for a cancel); the cancel must end the job within 1 s of the request.
TEST(EngineJobs, CancelDuringSettlingEndsTheJobWithinOneSecond) {
  EngineServer s;
  auto c = s.server.client();
  json spec = read_example("dem-impact-small.json");
  spec["classes"][0]["diameter"] = 0.00025;
  spec["bed"]["seed"] = 1234567;  // not in any cache
  const std::string id = post_job(c, "dem-impact", spec).at("jobID");
  wait_job(
      c, id, [](const json& j) { return j.at("message").get<std::string>().find("settling") != std::string::npos; },
      std::chrono::seconds(60));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(c.Delete(("/jobs/" + id).c_str())->status, 200);
  const json end = wait_job(c, id, is_finished, std::chrono::seconds(10));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(end.at("status"), "dismissed");
  EXPECT_EQ(end.at("message"), "cancelled while running");
  EXPECT_LT(seconds, 1.0);
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

// The validate-only estimate of a real dem-impact, then the job itself: the particles and the time step
// it estimated are the run's, and the run's impact steps lie in the estimated range.
TEST(EngineJobs, DemImpactEstimateMatchesTheRunItEstimates) {
  EngineServer s;
  auto c = s.server.client();
  const json spec = read_example("dem-impact-small.json");
  auto r = c.Post("/processes/dem-impact/estimate", spec.dump(), "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  const json est = json::parse(r->body).at("estimate");
  EXPECT_TRUE(body_of(c.Get("/jobs")).at("jobs").empty());  // nothing stored
  json bad = spec;
  bad["bed"]["size"] = {0.02, -1.0};
  auto refused = c.Post("/processes/dem-impact/estimate", bad.dump(), "application/json");
  EXPECT_EQ(refused->status, 400) << refused->body;

  const json job = post_job(c, "dem-impact", spec);
  const json end = wait_job(c, job.at("jobID"), is_finished, std::chrono::minutes(5));
  ASSERT_EQ(end.at("status"), "successful") << end.dump();
  const json summary = body_of(c.Get(("/jobs/" + end.at("jobID").get<std::string>() + "/results").c_str())).at("summary");
  EXPECT_EQ(est.at("particles"), summary.at("performance").at("particles"));
  EXPECT_EQ(est.at("dt_s"), summary.at("dt"));
  const auto steps = summary.at("performance").at("steps").get<std::int64_t>();
  EXPECT_GE(steps, est.at("impact_steps").at("at_least").get<std::int64_t>());
  EXPECT_LE(steps, est.at("impact_steps").at("at_most").get<std::int64_t>());
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

// Issue 11, finding 9: a bad field inside a oneOf (the breakage rate's Austin branch) is reported once, at
// its pointer with its limit, not once per branch tried plus a summary.
TEST(EngineJobs, AFieldInsideAOneOfIsReportedOnceForTheBranchTheSpecChose) {
  EngineServer s;
  auto c = s.server.client();
  json spec = read_example("pbm-nonlinear.json");
  spec["breakage_rate"]["A"] = -1;
  auto r = c.Post("/processes/pbm/execution", spec.dump(), "application/json");
  ASSERT_EQ(r->status, 400) << r->body;
  const json errors = json::parse(r->body).at("errors");
  ASSERT_EQ(errors.size(), 1u) << errors.dump();
  EXPECT_EQ(errors[0].at("pointer"), "/breakage_rate/A");
  EXPECT_NE(errors[0].at("reason").get<std::string>().find("-1"), std::string::npos) << errors.dump();
}

}  // namespace
}  // namespace millkin::server::testing
