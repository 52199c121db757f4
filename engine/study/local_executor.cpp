#include "study/local_executor.hpp"

#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace millkin::study {

LocalExecutor::LocalExecutor(ImpactRunner runner, std::size_t workers)
    : runner_(std::move(runner)), workers_(workers == 0 ? 1 : workers) {
  if (!runner_) throw std::invalid_argument("LocalExecutor: no impact runner");
}

std::vector<dem::ImpactRecord> LocalExecutor::run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) {
  const std::size_t n = tasks.size();
  std::vector<dem::ImpactRecord> records(n);
  std::vector<std::exception_ptr> failures(n);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;  // JobContext's callback need not be thread-safe

  auto work = [&] {
    for (std::size_t k = next.fetch_add(1); k < n; k = next.fetch_add(1)) {
      try {
        ctx.throw_if_cancelled();
        // Each task gets its own slice of the progress bar; only the sequential case reports inside a task.
        const JobContext task_ctx = workers_ == 1 ? ctx.sub(double(k) / n, double(k + 1) / n) : JobContext();
        records[k] = runner_(tasks[k].scene, task_ctx);
      } catch (...) {
        failures[k] = std::current_exception();
      }
      const std::size_t finished = ++done;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ctx.report(double(finished) / n, "impact " + tasks[k].id);
    }
  };
  if (workers_ == 1 || n <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < std::min(workers_, n); ++w) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  for (auto& f : failures)
    if (f) std::rethrow_exception(f);
  return records;
}

}  // namespace millkin::study
