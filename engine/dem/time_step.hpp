#pragma once
// Time-step limits of method.md §3.2: the Rayleigh time of the smallest particle and the Hertz contact
// time at the largest expected impact speed. Default dt = min(0.2 t_R, t_c / 50), shorter for a pair whose
// restitution is below 0.45 (restitution_step_factor).
#include <string>

#include "dem/scene.hpp"

namespace millkin::dem {

// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))   (Li et al. 2005)
double rayleigh_time(double radius, const MaterialProps& m);

// Factor on the contact fraction for a pair of restitution e. Why: velocity Verlet evaluates the damping with
// the half-kicked velocity, which raises the damping ratio by 1 + c dt/(4 m*) to first order, so the achieved
// e falls short in proportion to dt/t_c (-4.8 % at e = 0.1, t_c/57), and where a contact starts within a step
// (its onset phase) adds scatter. Every Hertz contact is within 1 % with t_c/350 below e = 0.15, t_c/200
// below 0.25, t_c/100 below 0.45 and t_c/50 above (measured over 16 onset phases, docs/dem.md "Restitution
// at the automatic step"). A damping coefficient corrected for the step was measured too and not kept.
inline double restitution_step_factor(double e) { return e < 0.15 ? 1.0 / 7.0 : e < 0.25 ? 0.25 : e < 0.45 ? 0.5 : 1.0; }

struct TimeStepLimit {
  double rayleigh_time = 0.0;  // s, smallest particle (Hertz model only)
  double contact_time = 0.0;   // s, shortest contact at the largest expected speed
  double speed = 0.0;          // m/s used for contact_time
  double limit = 0.0;          // s, min(rayleigh_fraction t_R, contact_fraction factor(e) t_c) over the pairs
  bool low_restitution = false;  // the contact limit comes from a pair with e < 0.45 (restitution_step_factor)
  std::string governed_by;     // "rayleigh" or "contact"
};

// The limit before any bed exists: each class's smallest particle is its diameter less the spread. What
// chooses the step (choose_time_step) for impacts; settling takes its steps from it (settle_time_steps).
TimeStepLimit scene_time_step_limit(const Scene& scene);

// The limit when the fastest collision is at `speed` (m/s, > 0; no 1 m/s floor): a settling bed's, whose
// fastest collision is a particle landing from the top of the loose bed (settle_time_steps, dem/bed.hpp).
TimeStepLimit time_step_limit_at_speed(const Scene& scene, double speed);

// The limit of a bed whose smallest particle has radius r_min (> 0), as an impact's result reports it: a
// class's radius is min(r_min, the scene's). A stored or given bed may hold particles below the spread.
TimeStepLimit bed_time_step_limit(const Scene& scene, double r_min);

// The step to use: the scene's dt if given (refused with the numbers when above the limit and checked),
// else the limit. Throws ValidationError naming /time_step/dt.
double choose_time_step(const Scene& scene, const TimeStepLimit& limit);

}  // namespace millkin::dem
