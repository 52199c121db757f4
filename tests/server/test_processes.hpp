#pragma once
// Small processes that exercise the service without any engine: they make queueing, progress,
// cancellation, failure and crash recovery testable in milliseconds.
//   echo      - scales its input values; counts its runs (result reuse is visible)
//   steps     - sleeps step_ms per step, reports progress, honours cancel, fails at fail_at
//   bad-shape - returns an array whose shape does not match (the HDF5 writer must refuse it)
//   gate      - validation blocks until the test opens the gate (in-process only: see with_gate)
#include <atomic>
#include <vector>

#include "processes.hpp"

namespace millkin::server::testing {

const std::vector<ProcessInfo>& test_processes();
// test_processes() plus "gate".
const std::vector<ProcessInfo>& test_processes_with_gate();

std::atomic<int>& echo_runs();
// The gate: validation of a "gate" job signals `gate_entered` and waits until `open_gate()`.
void reset_gate();
bool wait_gate_entered();  // false after 10 s
void open_gate();

}  // namespace millkin::server::testing
