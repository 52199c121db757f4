#pragma once
// Time-step limits of method.md §3.2: the Rayleigh time of the smallest particle and the Hertz contact
// time at the largest expected impact speed. Default dt = min(0.2 t_R, t_c / 50).
#include <string>

#include "dem/scene.hpp"

namespace millkin::dem {

// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))   (Li et al. 2005)
double rayleigh_time(double radius, const MaterialProps& m);

struct TimeStepLimit {
  double rayleigh_time = 0.0;  // s, smallest particle (Hertz model only)
  double contact_time = 0.0;   // s, shortest contact at the largest expected speed
  double speed = 0.0;          // m/s used for contact_time
  double limit = 0.0;          // s, min(rayleigh_fraction t_R, contact_fraction t_c)
  std::string governed_by;     // "rayleigh" or "contact"
};

// r_min: smallest particle radius present (0: from the classes).
TimeStepLimit time_step_limit(const Scene& scene, double r_min = 0.0);

// The step to use: the scene's dt if given (refused with the numbers when above the limit and checked),
// else the limit. Throws ValidationError naming /time_step/dt.
double choose_time_step(const Scene& scene, const TimeStepLimit& limit);

}  // namespace millkin::dem
