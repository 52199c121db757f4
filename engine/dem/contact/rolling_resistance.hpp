#pragma once
// Constant directional rolling resistance (method.md §3.1; Zhou et al. 1999 "model A").
#include <cmath>

namespace millkin::dem {

// tau_r = -mu_r |F_n| R* w_rel / |w_rel| (F_n: the elastic normal force, see contact_kernel.hpp), on body i (j gets the opposite). Near w_rel -> 0 the torque is
// limited to what stops the relative rotation within one step (never reverses it): |tau| <= |w_rel| / (dt
// (1/I_i + 1/I_j)) / 2, so a resting contact does not chatter.
inline void rolling_resistance_torque(double mu_r, double f_n_abs, double R_star, const double w_rel[3], double dt,
                                      double inv_I_sum, double tau[3]) {
  const double w = std::sqrt(w_rel[0] * w_rel[0] + w_rel[1] * w_rel[1] + w_rel[2] * w_rel[2]);
  if (w == 0.0) {
    tau[0] = tau[1] = tau[2] = 0.0;
    return;
  }
  double mag = mu_r * f_n_abs * R_star;
  const double stop = 0.5 * w / (dt * inv_I_sum);
  if (mag > stop) mag = stop;
  for (int k = 0; k < 3; ++k) tau[k] = -mag * w_rel[k] / w;
}

}  // namespace millkin::dem
