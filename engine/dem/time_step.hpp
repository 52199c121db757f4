#pragma once
// Time-step limits of method.md §3.2: the Rayleigh time of the smallest particle and the Hertz contact
// time at the largest expected impact speed. Default dt = min(0.2 t_R, t_c / 50), with t_c / 100 for a pair
// whose restitution is below 0.3 (restitution_step_factor).
#include <string>

#include "dem/scene.hpp"

namespace millkin::dem {

// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))   (Li et al. 2005)
double rayleigh_time(double radius, const MaterialProps& m);

// Factor on the contact fraction for a pair of restitution e: 1/2 below e = 0.3, else 1. Why: with the
// damping corrected for the Verlet step (verlet_damping_coefficient) the mean achieved e is right at t_c/50,
// but where a contact starts within a step (its onset phase) moves one Hertz contact's e by up to +1.9 %
// at e = 0.1-0.2 and dt = t_c/50-t_c/57, and by < 0.95 % from t_c/100; at e >= 0.3 it stays < 0.95 % at t_c/50.
// Measured over 80 onset phases (docs/dem.md, "Restitution at the automatic step").
inline double restitution_step_factor(double e) { return e < 0.3 ? 0.5 : 1.0; }

struct TimeStepLimit {
  double rayleigh_time = 0.0;  // s, smallest particle (Hertz model only)
  double contact_time = 0.0;   // s, shortest contact at the largest expected speed
  double speed = 0.0;          // m/s used for contact_time
  double limit = 0.0;          // s, min(rayleigh_fraction t_R, contact_fraction factor(e) t_c) over the pairs
  bool low_restitution = false;  // the contact limit comes from a pair with e < 0.3 (t_c / 100 by default)
  std::string governed_by;     // "rayleigh" or "contact"
};

// r_min: smallest particle radius present (0: from the classes).
TimeStepLimit time_step_limit(const Scene& scene, double r_min = 0.0);

// The step to use: the scene's dt if given (refused with the numbers when above the limit and checked),
// else the limit. Throws ValidationError naming /time_step/dt.
double choose_time_step(const Scene& scene, const TimeStepLimit& limit);

}  // namespace millkin::dem
