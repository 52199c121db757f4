// Issue 11, finding 4: the server bounds what it stores and frees what it no longer serves. DELETE of a
// finished job removes its file (a reused job keeps its own name for the data), a result over the per-file
// limit fails its job naming the limit, at the quota new jobs get 507 and nothing stored is lost, and the
// retention sweep dismisses old jobs and removes their files. Real server, test processes.
#include <gtest/gtest.h>

#include <thread>

#include "harness.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

json echo_spec(int n, double scale = 1.0) {
  json values = json::array();
  for (int i = 0; i < n; ++i) values.push_back(i);
  return {{"values", values}, {"scale", scale}};
}

std::vector<std::filesystem::path> result_files(const std::filesystem::path& data_dir) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(data_dir / "results"))
    if (e.path().extension() == ".h5") out.push_back(e.path());
  return out;
}

std::string finished_job(httplib::Client& c, const json& spec, const std::string& expect = "successful") {
  const json job = post_job(c, "echo", spec);
  const json end = wait_job(c, job.at("jobID"), is_finished);
  EXPECT_EQ(end.at("status"), expect) << end.dump();
  return end.at("jobID");
}

TEST(ResultStorage, DeleteOfAFinishedJobRemovesItsResultFile) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  const std::string id = finished_job(c, echo_spec(10));
  const auto file = dir.path() / "results" / (id + ".h5");
  ASSERT_TRUE(std::filesystem::exists(file));
  auto del = c.Delete(("/jobs/" + id).c_str());
  ASSERT_EQ(del->status, 200) << del->body;
  EXPECT_FALSE(std::filesystem::exists(file));
  // A dismissed job is gone as far as results go: 404, and the detail says why.
  auto r = c.Get(("/jobs/" + id + "/results").c_str());
  ASSERT_EQ(r->status, 404);
  EXPECT_NE(json::parse(r->body).at("detail").get<std::string>().find("dismissed"), std::string::npos);
  EXPECT_EQ(c.Get(("/jobs/" + id + "/results.h5").c_str())->status, 404);
}

TEST(ResultStorage, AReusedJobKeepsItsResultWhenTheFirstIsDismissed) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  const std::string first = finished_job(c, echo_spec(10));
  const json second = post_job(c, "echo", echo_spec(10));
  ASSERT_EQ(second.at("reusedFrom"), first);
  const std::string id = second.at("jobID");
  const auto checksum = c.Get(("/jobs/" + first + "/results.h5").c_str())->get_header_value("Millkin-Checksum");
  EXPECT_EQ(result_files(dir.path()).size(), 2u);  // two names, one file's data (a hard link)
  ASSERT_EQ(c.Delete(("/jobs/" + first).c_str())->status, 200);
  auto h5 = c.Get(("/jobs/" + id + "/results.h5").c_str());
  ASSERT_EQ(h5->status, 200) << h5->body;
  EXPECT_EQ(h5->get_header_value("Millkin-Checksum"), checksum);
  ASSERT_EQ(c.Delete(("/jobs/" + id).c_str())->status, 200);
  EXPECT_TRUE(result_files(dir.path()).empty());
}

TEST(ResultStorage, AResultOverThePerFileLimitFailsItsJobNamingTheLimit) {
  TempDir dir;
  auto cfg = test_config(dir.path());
  cfg.max_result_bytes = 20000;  // a 10-value result fits, a 1000-value one (16 kB of doubles) does not
  InProcessServer server(cfg);
  auto c = server.client();
  finished_job(c, echo_spec(10));  // a small one fits
  const json job = post_job(c, "echo", echo_spec(1000));
  const json end = wait_job(c, job.at("jobID"), is_finished);
  EXPECT_EQ(end.at("status"), "failed");
  const std::string message = end.at("message");
  EXPECT_NE(message.find("limit of 20000 bytes"), std::string::npos) << message;
  EXPECT_NE(message.find("--max-result-bytes"), std::string::npos) << message;
  EXPECT_EQ(result_files(dir.path()).size(), 1u);  // the refused file is not left behind
}

TEST(ResultStorage, AtTheQuotaNewJobsGet507AndNothingStoredIsLost) {
  TempDir dir;
  std::string kept;
  {
    InProcessServer server(test_config(dir.path()));
    auto c = server.client();
    kept = finished_job(c, echo_spec(100));
  }
  auto cfg = test_config(dir.path());
  cfg.result_quota_bytes = 1000;  // less than the one file already stored (counted at start)
  InProcessServer server(cfg);
  auto c = server.client();
  auto r = c.Post("/processes/echo/execution", echo_spec(3).dump(), "application/json");
  ASSERT_EQ(r->status, 507) << r->body;
  const std::string detail = json::parse(r->body).at("detail");
  EXPECT_NE(detail.find("quota of 1000 bytes"), std::string::npos) << detail;
  EXPECT_NE(detail.find("--result-quota-bytes"), std::string::npos) << detail;
  EXPECT_EQ(c.Get(("/jobs/" + kept + "/results.h5").c_str())->status, 200);  // stored results still served
  // Dismissing frees the space: the next job is accepted, and fails naming the quota its file would pass.
  ASSERT_EQ(c.Delete(("/jobs/" + kept).c_str())->status, 200);
  const json job = post_job(c, "echo", echo_spec(200));
  const json end = wait_job(c, job.at("jobID"), is_finished);
  EXPECT_EQ(end.at("status"), "failed");
  EXPECT_NE(end.at("message").get<std::string>().find("quota of 1000 bytes"), std::string::npos) << end.dump();
}

TEST(ResultStorage, TheRetentionSweepDismissesOldJobsAndRemovesTheirFiles) {
  TempDir dir;
  auto cfg = test_config(dir.path());
  cfg.retention = std::chrono::seconds(1);
  cfg.gc_interval = std::chrono::milliseconds(100);
  InProcessServer server(cfg);
  auto c = server.client();
  const std::string id = finished_job(c, echo_spec(10));
  const json end = wait_job(
      c, id, [](const json& j) { return j.at("status") == "dismissed"; }, std::chrono::seconds(10));
  EXPECT_NE(end.at("message").get<std::string>().find("expired"), std::string::npos) << end.dump();
  EXPECT_TRUE(result_files(dir.path()).empty());
}

}  // namespace
}  // namespace millkin::server::testing
