// The millkin CLI against the real server binary: outputs, plain-words errors and exit codes.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "harness.hpp"

namespace millkin::server::testing {
namespace {

struct ClientRun {
  int code;
  std::string out;  // stdout and stderr together
};

ClientRun run_client(int port, const std::string& args, const std::string& token = "tok") {
  const std::string cmd = std::string("MILLKIN_TOKEN=") + token + " " + MILLKIN_CLIENT_BIN +
                          " --server http://127.0.0.1:" + std::to_string(port) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

class Client : public ::testing::Test {
 protected:
  TempDir dir;
  ChildServer server{{"--port", "0", "--data-dir", dir.path().string(), "--schema-dir", MILLKIN_TEST_SCHEMA_DIR,
                      "--api-dir", MILLKIN_API_DIR, "--token", "tok", "--workers", "1"}};
  std::string write(const std::string& name, const std::string& text) {
    const auto f = dir.path() / name;
    std::ofstream(f) << text;
    return f.string();
  }
};

TEST_F(Client, SubmitWaitResultsDownloadAndList) {
  const auto spec = write("echo.json", R"({"values": [1, 2], "scale": 3})");
  const ClientRun submitted = run_client(server.port(), "submit echo " + spec + " --wait --quiet --format csv");
  EXPECT_EQ(submitted.code, 0) << submitted.out;
  EXPECT_NE(submitted.out.find("/sum,9.0\n"), std::string::npos) << submitted.out;

  const ClientRun id = run_client(server.port(), "submit echo " + spec + " --no-reuse");
  ASSERT_EQ(id.code, 0) << id.out;
  const std::string job = id.out.substr(0, id.out.find('\n'));
  EXPECT_EQ(run_client(server.port(), "wait " + job + " --quiet").code, 0);
  const ClientRun json = run_client(server.port(), "results " + job);
  EXPECT_EQ(nlohmann::json::parse(json.out).at("summary").at("sum"), 9.0);
  const auto file = (dir.path() / "r.h5").string();
  const ClientRun dl = run_client(server.port(), "download " + job + " -o " + file);
  EXPECT_EQ(dl.code, 0) << dl.out;
  EXPECT_TRUE(std::filesystem::file_size(file) > 0);
  const ClientRun list = run_client(server.port(), "list --all --limit 1");
  EXPECT_EQ(list.code, 0);
  EXPECT_NE(list.out.find(job), std::string::npos);
}

TEST_F(Client, ExitCodesAndPlainErrors) {
  const ClientRun bad = run_client(server.port(), "submit echo " + write("bad.json", R"({"values": [2, 1], "x": 0})"));
  EXPECT_EQ(bad.code, 3);
  EXPECT_NE(bad.out.find("/x: unknown field 'x'"), std::string::npos) << bad.out;
  EXPECT_EQ(run_client(server.port(), "submit echo " + write("broken.json", "{")).code, 3);
  EXPECT_EQ(run_client(server.port(), "submit echo /no/such/file.json").code, 9);
  const ClientRun unauthorized = run_client(server.port(), "submit echo " + write("ok.json", R"({"values": [1]})"), "wrong");
  EXPECT_EQ(unauthorized.code, 6);
  EXPECT_NE(unauthorized.out.find("Unauthorized"), std::string::npos);
  EXPECT_EQ(run_client(server.port(), "status 0000").code, 4);
  EXPECT_EQ(run_client(server.port(), "frobnicate").code, 2);

  const ClientRun failing = run_client(server.port(), "submit steps " + write("fail.json", R"({"steps": 3, "fail_at": 1})"));
  const std::string job = failing.out.substr(0, failing.out.find('\n'));
  const ClientRun waited = run_client(server.port(), "wait " + job + " --quiet");
  EXPECT_EQ(waited.code, 1);
  EXPECT_NE(waited.out.find("deliberate failure at step 1"), std::string::npos) << waited.out;
  EXPECT_EQ(run_client(server.port(), "results " + job).code, 4);

  const ClientRun slow = run_client(server.port(), "submit steps " + write("slow.json", R"({"steps": 1000, "step_ms": 10})"));
  const std::string slow_job = slow.out.substr(0, slow.out.find('\n'));
  EXPECT_EQ(run_client(server.port(), "wait " + slow_job + " --quiet --timeout 0.3").code, 8);
  const ClientRun cancelled = run_client(server.port(), "cancel " + slow_job);
  EXPECT_EQ(cancelled.code, 0);
  EXPECT_NE(cancelled.out.find("dismissed"), std::string::npos);
  EXPECT_EQ(run_client(server.port(), "wait " + slow_job + " --quiet").code, 1);

  const ClientRun down = run_client(1, "health");  // nothing listens on port 1
  EXPECT_EQ(down.code, 5);
  EXPECT_NE(down.out.find("cannot reach the millkin server"), std::string::npos);
}

}  // namespace
}  // namespace millkin::server::testing

namespace millkin::server::testing {
namespace {

TEST_F(Client, SubmitEstimateValidatesAndSubmitsNothing) {
  const auto spec = write("echo.json", R"({"values": [1, 2], "scale": 3})");
  const ClientRun est = run_client(server.port(), "submit echo " + spec + " --estimate");
  ASSERT_EQ(est.code, 0) << est.out;
  const auto j = nlohmann::json::parse(est.out);
  EXPECT_EQ(j.at("valid"), true);
  EXPECT_TRUE(j.at("estimate").is_null());  // the test process has no cost model, and says so
  EXPECT_TRUE(j.contains("note"));
  const auto bad = write("bad.json", R"({"values": [2, 1]})");
  const ClientRun refused = run_client(server.port(), "submit echo " + bad + " --estimate");
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.out.find("/values/1"), std::string::npos) << refused.out;
  const ClientRun list = run_client(server.port(), "list --all");
  EXPECT_EQ(list.out.find("echo"), std::string::npos) << "an estimate made a job: " << list.out;
}

}  // namespace
}  // namespace millkin::server::testing
