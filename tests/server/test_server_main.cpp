// millkin-test-server: the real server binary over the test processes, for the crash-recovery test,
// the contract test and the service benchmark.
#include "server/server.hpp"
#include "test_processes.hpp"

int main(int argc, char** argv) {
  return millkin::server::server_main(argc, argv, millkin::server::testing::test_processes());
}
