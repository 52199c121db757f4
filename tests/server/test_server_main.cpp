// millkin-test-server: the real server binary over the test processes, for the crash-recovery test,
// the contract test and the service benchmark. MILLKIN_TEST_KILL_AFTER_STORE=1 makes it SIGKILL itself
// right after storing a submitted job, before it answers (the idempotency crash test).
#include <csignal>
#include <cstdlib>
#include <string>

#include "server/server.hpp"
#include "test_processes.hpp"

int main(int argc, char** argv) {
  const char* kill_after_store = std::getenv("MILLKIN_TEST_KILL_AFTER_STORE");
  return millkin::server::server_main(argc, argv, millkin::server::testing::test_processes(),
                                      [&](millkin::server::ServerConfig& c) {
                                        if (kill_after_store && std::string(kill_after_store) == "1")
                                          c.after_job_stored = [](const std::string&) { std::raise(SIGKILL); };
                                      });
}
