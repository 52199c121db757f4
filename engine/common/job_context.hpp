#pragma once
// What a running job may tell its caller (progress) and be told (cancel), without knowing who runs it.
#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace millkin {

class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("job cancelled") {}
};

class JobContext {
 public:
  using ProgressFn = std::function<void(double fraction, std::string_view message)>;

  JobContext() = default;
  JobContext(ProgressFn progress, const std::atomic<bool>* cancel_flag)
      : progress_(std::move(progress)), cancel_(cancel_flag) {}

  // fraction in [0, 1] of this context's share of the whole job.
  void report(double fraction, std::string_view message = {}) const;
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }
  // Engines call this at safe points (between steps, impacts, outputs): cancellation is cooperative.
  void throw_if_cancelled() const {
    if (cancelled()) throw Cancelled();
  }
  // A context whose [0, 1] maps onto [lo, hi] of this one: a study hands one to each stage.
  JobContext sub(double lo, double hi) const;

 private:
  ProgressFn progress_;
  const std::atomic<bool>* cancel_ = nullptr;
  double lo_ = 0.0, hi_ = 1.0;
};

}  // namespace millkin
