#pragma once
// What a dem-impact will cost, before anything is allocated: particles, memory, time step, the range of
// steps (settling ends at rest, the impact when the ball has rebounded: only the upper bounds are fixed)
// and CPU seconds from measured rates. The rates are the one-core particle-steps per second of
// `bench/dem/run.sh scaling` (docs/dem.md, events on, Hertz-Mindlin with friction): 1.07e7 up to 14k
// particles, falling to 6.0e6 at 198k, interpolated in log(particles) between the measured sizes.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "dem/scene.hpp"

namespace millkin::dem {

struct StepRange {
  std::int64_t at_least = 0;
  std::int64_t at_most = 0;
};

struct ImpactCost {
  std::int64_t particles = 0;
  double memory_bytes = 0.0;
  double dt = 0.0;                  // s, the impact's step
  std::string dt_governed_by;       // "rayleigh" or "contact"
  bool bed_is_given = false;        // inline particles: nothing is settled
  StepRange settle_steps;           // 0 when the bed is given (a cached bed also skips them)
  StepRange impact_steps;
  double particle_steps_per_s = 0.0;  // the measured one-core rate at this size
  StepRange cpu_seconds;            // rounded up
};

// One core's measured particle-steps per second at n particles.
double measured_particle_steps_per_s(std::int64_t particles);

ImpactCost estimate_impact_cost(const Scene& scene);
nlohmann::json to_json(const ImpactCost& cost);

}  // namespace millkin::dem
