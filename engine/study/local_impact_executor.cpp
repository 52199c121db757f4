#include "study/local_impact_executor.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>

#include <omp.h>

#include "study/packing_groups.hpp"

namespace millkin::study {

PackingSchedule packing_schedule(const std::vector<ImpactTask>& tasks) {
  // Every packing's first impact first (study/packing_groups.hpp): parallel workers then settle different
  // packings instead of racing to settle the same one.
  const PackingGroups g = packing_groups(tasks);
  PackingSchedule s{std::vector<std::size_t>(tasks.size()), g.packings()};
  std::iota(s.order.begin(), s.order.end(), std::size_t{0});
  std::stable_sort(s.order.begin(), s.order.end(), [&](std::size_t a, std::size_t b) { return g.rank[a] < g.rank[b]; });
  return s;
}

LocalImpactExecutor::LocalImpactExecutor(ImpactRunner runner, std::size_t workers)
    : runner_(std::move(runner)), workers_(workers == 0 ? 1 : workers) {
  if (!runner_) throw std::invalid_argument("LocalImpactExecutor: no impact runner");
}

void LocalImpactExecutor::run_each(const std::vector<ImpactTask>& tasks, const RecordSink& take, const JobContext& ctx) {
  const std::size_t n = tasks.size();
  std::vector<std::exception_ptr> failures(n);
  // Never more workers than packings: an extra one would only wait for a packing another is settling,
  // so its cores go to the OpenMP threads of the others. One worker keeps the given order (each
  // packing's later impacts then read the cache at once).
  const PackingSchedule schedule = packing_schedule(tasks);
  const std::size_t workers = std::max<std::size_t>(1, std::min(workers_, schedule.packings));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (workers > 1) order = schedule.order;
  const int threads_per_worker = std::max(1, omp_get_max_threads() / static_cast<int>(workers));
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;  // JobContext's callback need not be thread-safe

  auto work = [&] {
    if (workers > 1) omp_set_num_threads(threads_per_worker);  // this thread's own OpenMP setting
    for (std::size_t slot = next.fetch_add(1); slot < n; slot = next.fetch_add(1)) {
      const std::size_t k = order[slot];
      try {
        ctx.throw_if_cancelled();
        // Each task gets its own slice of the progress bar; only the sequential case reports inside a task.
        const JobContext task_ctx = workers == 1 ? ctx.sub(double(k) / n, double(k + 1) / n) : JobContext();
        // Handed on from this worker, outside any lock: the sink reduces it while the others simulate.
        take(k, runner_(tasks[k].scene, task_ctx));
      } catch (...) {
        failures[k] = std::current_exception();
      }
      const std::size_t finished = ++done;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ctx.report(double(finished) / n, "impact " + tasks[k].id);
    }
  };
  if (workers == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  for (auto& f : failures)
    if (f) std::rethrow_exception(f);
}

}  // namespace millkin::study
