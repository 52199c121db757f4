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

namespace millkin::server::testing {
namespace {

// Issue 11 §3: through the service a bed comes inline or from an earlier job's result, by job id.
json bed_from(const json& earlier_spec, const std::string& job_id) {
  json spec = earlier_spec;
  spec["bed"].erase("height");
  spec["bed"]["from_job"] = job_id;
  return spec;
}

json summary_of(httplib::Client& c, const std::string& id) {
  return body_of(c.Get(("/jobs/" + id + "/results").c_str())).at("summary");
}

// The bed a job settled, named by its id, is the bed the engine itself reuses from its cache: a faster ball
// on it gives exactly what the engine run directly on the cached bed gives; and a bed taken from a job whose
// bed came from a job is the same bed again.
TEST(EngineJobs, ABedFromAnEarlierJobIsTheBedThatJobSettled) {
  EngineServer s;
  auto c = s.server.client();
  const json spec = read_example("dem-impact-small.json");
  const std::string first = post_job(c, "dem-impact", spec).at("jobID");
  ASSERT_EQ(wait_job(c, first, is_finished, std::chrono::minutes(5)).at("status"), "successful");
  const json settled = summary_of(c, first);
  ASSERT_EQ(settled.at("bed").at("source"), "prepared");

  json faster = spec;
  faster["ball"]["speed"] = 3.0;
  const json by_id = bed_from(faster, first);
  auto est = c.Post("/processes/dem-impact/estimate", by_id.dump(), "application/json");
  ASSERT_EQ(est->status, 200) << est->body;
  EXPECT_EQ(json::parse(est->body).at("estimate").at("particles"), settled.at("particles"));
  EXPECT_EQ(json::parse(est->body).at("estimate").at("bed_is_given"), true);

  const std::string second = post_job(c, "dem-impact", by_id).at("jobID");
  const json end = wait_job(c, second, is_finished, std::chrono::minutes(5));
  ASSERT_EQ(end.at("status"), "successful") << end.dump();
  const json got = summary_of(c, second);
  EXPECT_EQ(got.at("bed").at("source"), "inline");
  EXPECT_EQ(got.at("particles"), settled.at("particles"));

  // The peer: the engine run directly on the bed the first job stored in the cache, read here by the test.
  const auto bed_file = s.dir.path() / settled.at("bed").at("path").get<std::string>();
  const auto x = read_dataset(bed_file, "x"), y = read_dataset(bed_file, "y"), z = read_dataset(bed_file, "z");
  const auto radius = read_dataset(bed_file, "radius"), klass = read_dataset(bed_file, "class");
  ASSERT_EQ(static_cast<json::number_integer_t>(x.size()), settled.at("particles").get<json::number_integer_t>());
  json inline_bed = faster;
  inline_bed["bed"].erase("height");
  for (std::size_t k = 0; k < x.size(); ++k)
    inline_bed["bed"]["particles"].push_back({x[k], y[k], z[k], radius[k], static_cast<int>(klass[k])});
  const ProcessResult direct = find_process("dem-impact")->run(inline_bed, JobContext());
  const std::set<std::string> differs = {"/performance/wall_s", "/performance/particle_steps_per_s"};
  for (const auto& d : json::diff(got, json::parse(direct.summary.dump())))
    EXPECT_TRUE(differs.count(d.at("path"))) << "differs: " << d.dump();
  EXPECT_NE(got.at("ball").at("final_velocity"), settled.at("ball").at("final_velocity"));  // another impact

  const std::string third = post_job(c, "dem-impact", bed_from(faster, second)).at("jobID");
  ASSERT_EQ(wait_job(c, third, is_finished, std::chrono::minutes(5)).at("status"), "successful");
  for (const auto& d : json::diff(summary_of(c, third), got))
    EXPECT_TRUE(differs.count(d.at("path"))) << "differs: " << d.dump();
}

// 422 naming the field when the job named cannot give a bed; 400 when the spec gives a bed besides.
TEST(EngineJobs, ABedFromAJobThatCannotGiveOneIsRefusedNamingTheField) {
  EngineServer s;
  auto c = s.server.client();
  const json spec = read_example("dem-impact-small.json");
  auto refusal = [&](const json& body, int status, const std::string& pointer) {
    auto r = c.Post("/processes/dem-impact/execution", body.dump(), "application/json");
    if (!r) return std::string("no response");
    EXPECT_EQ(r->status, status) << r->body;
    for (const auto& e : json::parse(r->body).value("errors", json::array()))
      if (e.at("pointer") == pointer) return e.at("reason").get<std::string>();
    ADD_FAILURE() << "no error at " << pointer << ": " << r->body;
    return std::string();
  };
  auto has = [](const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; };

  EXPECT_TRUE(has(refusal(bed_from(spec, "no-such-job"), 422, "/bed/from_job"), "there is no job 'no-such-job'"));
  json numeric = bed_from(spec, "x");
  numeric["bed"]["from_job"] = 7;  // the schema's reason, not the engine's "unknown field" (it never sees from_job)
  EXPECT_FALSE(has(refusal(numeric, 400, "/bed/from_job"), "unknown")) << "from_job called unknown";
  const std::string pbm = post_job(c, "pbm", read_example("pbm-linear.json")).at("jobID");
  ASSERT_EQ(wait_job(c, pbm, is_finished, std::chrono::minutes(2)).at("status"), "successful");
  EXPECT_TRUE(has(refusal(bed_from(spec, pbm), 422, "/bed/from_job"), "is a pbm job"));

  json slow = spec;  // a 170k-particle bed: still settling when it is named
  slow["classes"][0]["diameter"] = 0.00025;
  const std::string unsettled = post_job(c, "dem-impact", slow).at("jobID");
  EXPECT_TRUE(has(refusal(bed_from(slow, unsettled), 422, "/bed/from_job"), "not successful"));
  ASSERT_EQ(c.Delete(("/jobs/" + unsettled).c_str())->status, 200);
  EXPECT_TRUE(has(refusal(bed_from(slow, unsettled), 422, "/bed/from_job"), "unknown or dismissed"));

  json uncached = spec;
  uncached["bed"]["cache"] = false;
  const std::string nocache = post_job(c, "dem-impact", uncached).at("jobID");
  ASSERT_EQ(wait_job(c, nocache, is_finished, std::chrono::minutes(5)).at("status"), "successful");
  EXPECT_TRUE(has(refusal(bed_from(spec, nocache), 422, "/bed/from_job"), "kept no settled bed"));

  const std::string good = post_job(c, "dem-impact", spec).at("jobID");
  ASSERT_EQ(wait_job(c, good, is_finished, std::chrono::minutes(5)).at("status"), "successful");
  json wider = bed_from(spec, good);
  wider["bed"]["size"] = {0.03, 0.02};
  EXPECT_TRUE(has(refusal(wider, 422, "/bed/size"), "[0.02,0.02]"));
  json walls = bed_from(spec, good);
  walls["bed"]["boundaries"] = "walls";
  refusal(walls, 422, "/bed/boundaries");
  json coarser = bed_from(spec, good);
  coarser["classes"][0]["diameter"] = 0.003;
  refusal(coarser, 422, "/classes");
  json both = bed_from(spec, good);
  both["bed"]["height"] = 0.006;
  EXPECT_TRUE(has(refusal(both, 400, "/bed/height"), "not both"));

  std::filesystem::remove_all(s.dir.path() / "beds");  // the settled bed gone from the data directory
  EXPECT_TRUE(has(refusal(bed_from(spec, good), 422, "/bed/from_job"), "no longer stored"));
  EXPECT_EQ(body_of(c.Get("/jobs?process=dem-impact")).at("jobs").size(), 3u);  // nothing refused was stored
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

// Issue 11 §3: no absolute path in any response. The settled-bed cache cannot be written (DATA/beds is a
// file): the job fails saying so, naming the bed in the data directory, not where the data directory is.
TEST(EngineJobs, ABedCacheThatCannotBeWrittenFailsTheJobWithoutAServerPath) {
  EngineServer s;
  std::ofstream(s.dir.path() / "beds") << "not a directory\n";
  auto c = s.server.client();
  const std::string id = post_job(c, "dem-impact", read_example("dem-impact-small.json")).at("jobID");
  const json end = wait_job(c, id, is_finished, std::chrono::minutes(5));
  ASSERT_EQ(end.at("status"), "failed") << end.dump();
  const std::string message = end.at("message");
  EXPECT_NE(message.find("beds/bed-"), std::string::npos) << message;
  EXPECT_FALSE(has_absolute_path(message)) << message;
  for (const auto& r : {c.Get(("/jobs/" + id).c_str()), c.Get("/jobs"), c.Get(("/jobs/" + id + "/results").c_str())}) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->body.find(s.dir.path().string()), std::string::npos) << r->body;
    const json leaves = json::parse(r->body).flatten();
    for (const auto& leaf : leaves.items()) {
      const bool url = leaf.key().ends_with("/href") || leaf.key().ends_with("/instance");  // the API's own paths
      if (leaf.value().is_string() && !url) {
        EXPECT_FALSE(has_absolute_path(leaf.value())) << leaf.key() << ": " << leaf.value();
      }
    }
  }
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

// The study's validate-only estimate through the service: its cost model, not "no cost model"
// (the model against a real run: StudyCost.TheRunFallsInsideTheEstimatedRanges in tests/study).
TEST(EngineJobs, AStudyEstimateGivesItsBedsImpactsAndCpuSeconds) {
  EngineServer s;
  auto c = s.server.client();
  json spec = read_example("study-slurm-tiny.json");
  spec["executor"] = {{"kind", "local"}};
  auto r = c.Post("/processes/study/estimate", spec.dump(), "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  const json body = json::parse(r->body);
  EXPECT_FALSE(body.contains("note")) << body.dump();
  const json est = body.at("estimate");
  ASSERT_EQ(est.at("beds").size(), 3u) << est.dump();  // two mono beds and the binary one
  EXPECT_EQ(est.at("impacts").at("at_least"), 12);     // 4 per bed: the spec's min = max = 4
  EXPECT_EQ(est.at("impacts").at("at_most"), 12);
  EXPECT_GT(est.at("cpu_seconds").at("at_least").get<double>(), 0.0);
  EXPECT_TRUE(body_of(c.Get("/jobs")).at("jobs").empty());  // nothing stored
}

}  // namespace
}  // namespace millkin::server::testing
