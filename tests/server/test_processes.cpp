#include "test_processes.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "common/validation.hpp"

namespace millkin::server::testing {

namespace {

struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool entered = false, open = false;
};
Gate& gate() {
  static Gate g;
  return g;
}

void validate_echo(const nlohmann::json& spec) {
  FieldErrors errors;
  const auto& v = spec.at("values");
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i].get<double>() < v[i - 1].get<double>())
      errors.add("/values/" + std::to_string(i), "must not be below the value before it (values ascend)");
  errors.throw_if_any();
}

ProcessResult run_echo(const nlohmann::json& spec, const JobContext& ctx) {
  ++echo_runs();
  const double scale = spec.value("scale", 1.0);
  ResultArray scaled{"echo/scaled", {}, {}, "1", "the input values times scale"};
  ResultArray table{"echo/table", {spec.at("values").size(), 2}, {}, "1", "rows of (value, scaled value)"};
  for (const auto& x : spec.at("values")) {
    scaled.values.push_back(scale * x.get<double>());
    table.values.push_back(x.get<double>());
    table.values.push_back(scale * x.get<double>());
  }
  ctx.report(1.0, "echoed");
  ProcessResult r;
  r.summary = {{"count", scaled.values.size()},
               {"sum", std::accumulate(scaled.values.begin(), scaled.values.end(), 0.0)},
               {"scaled", scaled.values}};
  r.arrays = {scaled, table};
  return r;
}

ProcessResult run_steps(const nlohmann::json& spec, const JobContext& ctx) {
  const int steps = spec.at("steps").get<int>();
  const int step_ms = spec.value("step_ms", 0);
  const int fail_at = spec.value("fail_at", -1);
  const bool ignore_cancel = spec.value("ignore_cancel", false);
  for (int i = 0; i < steps; ++i) {
    if (!ignore_cancel) ctx.throw_if_cancelled();
    if (i == fail_at) throw std::runtime_error("deliberate failure at step " + std::to_string(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(step_ms));
    ctx.report(static_cast<double>(i + 1) / steps, "step " + std::to_string(i + 1) + " of " + std::to_string(steps));
  }
  ProcessResult r;
  r.summary = {{"steps_done", steps}, {"label", spec.value("label", "")}};
  r.arrays = {{"steps/index", {static_cast<std::size_t>(steps)}, {}, "1", "step numbers"}};
  for (int i = 0; i < steps; ++i) r.arrays[0].values.push_back(i);
  return r;
}

ProcessResult run_bad_shape(const nlohmann::json&, const JobContext&) {
  ProcessResult r;
  r.summary = {{"ok", false}};
  r.arrays = {{"bad/array", {2, 3}, {1, 2, 3}, "1", "claims 6 values, holds 3"}};
  return r;
}

void validate_gate(const nlohmann::json&) {
  Gate& g = gate();
  std::unique_lock lock(g.m);
  g.entered = true;
  g.cv.notify_all();
  g.cv.wait_for(lock, std::chrono::seconds(10), [&] { return g.open; });
}

ProcessResult run_gate(const nlohmann::json&, const JobContext&) { return {{{"gate", "passed"}}, {}}; }

std::string no_report(const ProcessResult& r) { return r.summary.dump(2) + "\n"; }
void accept_all(const nlohmann::json&) {}

std::vector<ProcessInfo> base() {
  return {
      {"echo", "Echo", "Scales the input values (test process).", "echo.schema.json", validate_echo, run_echo, no_report},
      {"steps", "Steps", "Sleeps in steps with progress and cooperative cancel (test process).", "steps.schema.json",
       accept_all, run_steps, no_report},
      {"bad-shape", "Bad shape", "Returns a malformed array (test process).", "bad-shape.schema.json", accept_all,
       run_bad_shape, no_report},
  };
}

}  // namespace

std::atomic<int>& echo_runs() {
  static std::atomic<int> n{0};
  return n;
}

const std::vector<ProcessInfo>& test_processes() {
  static const std::vector<ProcessInfo> registry = base();
  return registry;
}

const std::vector<ProcessInfo>& test_processes_with_gate() {
  static const std::vector<ProcessInfo> registry = [] {
    auto r = base();
    r.push_back({"gate", "Gate", "Validation waits for the test (test process).", "gate.schema.json", validate_gate,
                 run_gate, no_report});
    return r;
  }();
  return registry;
}

void reset_gate() {
  std::lock_guard lock(gate().m);
  gate().entered = gate().open = false;
}

bool wait_gate_entered() {
  std::unique_lock lock(gate().m);
  return gate().cv.wait_for(lock, std::chrono::seconds(10), [] { return gate().entered; });
}

void open_gate() {
  std::lock_guard lock(gate().m);
  gate().open = true;
  gate().cv.notify_all();
}

}  // namespace millkin::server::testing
