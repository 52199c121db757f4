// Issue 11, finding 7: slow clients must not stall the service. Each connection holds an HTTP thread
// while httplib reads its headers, so connections that send half a request and wait used to take every
// thread of the fixed pool and /health went unanswered until their read timeouts (50 s seen).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "server/elastic_thread_pool.hpp"

namespace millkin::server::testing {
namespace {

// A connection that sends the start of a request and then nothing.
int half_request(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return -1;
  const std::string start = "GET /health HTTP/1.1\r\nHost: x\r\n";
  ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
  return fd;
}

TEST(SlowClients, FortySlowConnectionsDoNotStallHealth) {
  TempDir dir;
  auto cfg = test_config(dir.path());  // 8 HTTP threads kept, io timeout 10 s
  InProcessServer server(cfg);
  std::vector<int> slow;
  for (int k = 0; k < 40; ++k) slow.push_back(half_request(server.port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the server take them all
  auto c = server.client();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = c.Get("/health");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(seconds, 1.0);
  EXPECT_EQ(post_job(c, "echo", {{"values", {1, 2}}}).at("status").is_string(), true);  // writes still go
  for (const int fd : slow) ::close(fd);
}

TEST(ElasticPool, GrowsToItsCapWhenBusyAndShrinksBackWhenIdle) {
  ElasticThreadPool pool(2, 6, std::chrono::milliseconds(100));
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  std::atomic<int> started{0}, done{0};
  for (int k = 0; k < 10; ++k)
    pool.enqueue([&] {
      ++started;
      std::unique_lock lock(m);
      cv.wait(lock, [&] { return release; });
      ++done;
    });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (started < 6 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(started.load(), 6);   // the cap: the other 4 wait their turn
  EXPECT_EQ(pool.threads(), 6u);
  {
    std::lock_guard lock(m);
    release = true;
  }
  cv.notify_all();
  while (done < 10 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  EXPECT_EQ(done.load(), 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(pool.threads(), 2u);  // the extra threads ended after 100 ms idle
  pool.shutdown();
  EXPECT_EQ(pool.threads(), 0u);
}

}  // namespace
}  // namespace millkin::server::testing
