// How long a cache line takes to go from one core to another and back: two threads pinned to CPUs A and B pass
// a counter through one atomic, each waiting for the other's value. On a VM the two vCPUs may share an L3 or
// sit on different core complexes (or sockets), and which it is can change while the VM runs; a two-thread DEM
// step pays this for every line its threads share (docs/dem.md, "Two threads against what two cores give").
//   core-latency [CPU_A=0] [CPU_B=1] [ROUND_TRIPS=2000000]    prints "round trip N ns"
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

alignas(64) std::atomic<long> counter{0};

}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 1 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const long trips = argc > 3 ? std::atol(argv[3]) : 2000000;
  bool pinned_b = true;
  std::thread other([&] {
    pinned_b = pin(b);
    for (long i = 0; i < trips; ++i) {
      while (counter.load(std::memory_order_acquire) != 2 * i + 1) {}
      counter.store(2 * i + 2, std::memory_order_release);
    }
  });
  if (!pin(a)) std::fprintf(stderr, "core-latency: cannot pin to CPU %d\n", a);
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < trips; ++i) {
    counter.store(2 * i + 1, std::memory_order_release);
    while (counter.load(std::memory_order_acquire) != 2 * i + 2) {}
  }
  const auto t1 = std::chrono::steady_clock::now();
  other.join();
  if (!pinned_b) std::fprintf(stderr, "core-latency: cannot pin to CPU %d\n", b);
  std::printf("round trip %.1f ns (CPUs %d and %d)\n", std::chrono::duration<double, std::nano>(t1 - t0).count() / trips, a, b);
  return 0;
}
