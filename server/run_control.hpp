#pragma once
// What the executor tells a running job: stop, and why (the why decides the job's end state).
#include <atomic>

namespace millkin::server {

enum class StopReason { kNone, kUserCancel, kTimeout, kShutdown };

struct RunControl {
  std::atomic<bool> cancel{false};  // handed to the engine's JobContext
  std::atomic<StopReason> reason{StopReason::kNone};

  void request_stop(StopReason why) {
    StopReason none = StopReason::kNone;
    reason.compare_exchange_strong(none, why);  // the first reason wins
    cancel.store(true);
  }
};

}  // namespace millkin::server
