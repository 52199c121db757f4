#pragma once
// One contact evaluated from its geometry: the normal law first (it sets |F_n|), then the tangential spring
// reads it, then rolling resistance (MercuryDPM's order, written down once here). Each law is its own small
// function (hertz_normal, linear_normal, viscous_damping, mindlin_tangential, rolling_resistance); this file
// only composes them, the tangential law being the one the contact model's entry names (contact_models.hpp),
// chosen at compile time. The modes are template flags so the pair loop of a scene without friction or
// rolling carries none of their code.
#include <cmath>

#include "dem/contact/contact_models.hpp"
#include "dem/contact/contact_table.hpp"
#include "dem/contact/hertz_normal.hpp"
#include "dem/contact/linear_normal.hpp"
#include "dem/contact/mindlin_tangential.hpp"
#include "dem/contact/rolling_resistance.hpp"
#include "dem/contact/viscous_damping.hpp"

namespace millkin::dem {

struct ContactInput {
  double n[3];       // unit normal from body j to body i
  double delta;      // overlap, > 0
  double R_star;     // m
  double m_star;     // kg
  double v_rel[3];   // velocity of i's contact point relative to j's
  double w_rel[3];   // omega_i - omega_j (read only with rolling)
  double inv_I_sum;  // 1/I_i + 1/I_j (read only with rolling)
  double r_i, r_j;   // lever arms from the centres to the contact point (0 for a wall)
};

struct ContactOutput {
  double f[3];                // force on i; j gets -f
  double t_i[3], t_j[3];      // torques on i and j
  double f_n;                 // total normal force as applied (positive repulsive)
  double approach_speed;      // d(delta)/dt
  double elastic_energy;      // J, stored normal elastic energy
  double dissipation_power;   // W, damping + friction + rolling
};

// kEnergy: also fill elastic_energy and dissipation_power (only event recording reads them).
template <NormalModel kModel, bool kFriction, bool kRolling, bool kEnergy = true>
[[gnu::always_inline]] inline void evaluate_contact(const PairCoefficients& c, const ContactInput& in, double dt, bool clip, double xi[3],
                             ContactOutput& out) {
  const double* n = in.n;
  const double vn = in.v_rel[0] * n[0] + in.v_rel[1] * n[1] + in.v_rel[2] * n[2];
  const double approach = -vn;
  double f_el, c_n, S_t = 0.0, c_t = 0.0;
  [[maybe_unused]] double a = 0.0;  // Hertz contact radius
  if constexpr (kModel == NormalModel::Hertz) {
    a = hertz_contact_radius(in.R_star, in.delta);
    const double S_n = hertz_normal_stiffness(c.E_star, a);
    f_el = hertz_normal_force_from_stiffness(S_n, in.delta);
    c_n = hertz_damping_coefficient(c.beta, S_n, in.m_star);
    if constexpr (kEnergy) out.elastic_energy = hertz_elastic_energy(f_el, in.delta);
  } else {
    f_el = linear_normal_force(c.k_n, in.delta);
    c_n = linear_damping_coefficient(c.zeta, c.k_n, in.m_star);
    if constexpr (kEnergy) out.elastic_energy = linear_elastic_energy(f_el, in.delta);
  }
  if constexpr (kFriction) {
    if constexpr (tangential_law_of(kModel) == TangentialLaw::Mindlin) {
      S_t = mindlin_tangential_stiffness(c.G_star, a);
      c_t = damping_coefficient_at_scaled_stiffness(c_n, c.sqrt_St_over_Sn);
    } else {
      S_t = c.k_t;
      c_t = linear_damping_coefficient(c.zeta, c.k_t, in.m_star);
    }
  }
  double f_n = f_el + c_n * approach;
  if (clip && f_n < 0.0) f_n = 0.0;
  out.f_n = f_n;
  out.approach_speed = approach;
  [[maybe_unused]] double power = c_n * approach * approach;
  for (int k = 0; k < 3; ++k) {
    out.f[k] = f_n * n[k];
    out.t_i[k] = 0.0;
    out.t_j[k] = 0.0;
  }
  if constexpr (kFriction) {
    double v_t[3];
    for (int k = 0; k < 3; ++k) v_t[k] = in.v_rel[k] - vn * n[k];
    project_onto_tangent_plane(xi, n);
    for (int k = 0; k < 3; ++k) xi[k] += v_t[k] * dt;
    double f_t[3];
    // The Coulomb limit uses the elastic normal force: the damping force (a function of delta times
    // d(delta)/dt) integrates to zero over a contact, so the friction impulse of a sliding impact is exactly
    // mu times the normal impulse, as in the rigid-body limit. |F_n total| would add the attractive tail of
    // an unclipped contact (+6.7% at e = 0.5).
    [[maybe_unused]] const bool sliding = mindlin_tangential_force(S_t, c_t, c.mu_s, f_el, xi, v_t, f_t);
    if constexpr (kEnergy) {
      const double ftv = f_t[0] * v_t[0] + f_t[1] * v_t[1] + f_t[2] * v_t[2];
      power += sliding ? -ftv : c_t * (v_t[0] * v_t[0] + v_t[1] * v_t[1] + v_t[2] * v_t[2]);
    }
    // torque = arm x force; the contact point is at -r_i n from i and +r_j n from j (force -f_t on j).
    const double nxf[3] = {n[1] * f_t[2] - n[2] * f_t[1], n[2] * f_t[0] - n[0] * f_t[2],
                           n[0] * f_t[1] - n[1] * f_t[0]};
    for (int k = 0; k < 3; ++k) {
      out.f[k] += f_t[k];
      out.t_i[k] = -in.r_i * nxf[k];
      out.t_j[k] = -in.r_j * nxf[k];
    }
  }
  if constexpr (kRolling) {
    if (c.mu_r > 0.0) {
      double tau[3];
      rolling_resistance_torque(c.mu_r, f_el, in.R_star, in.w_rel, dt, in.inv_I_sum, tau);
      if constexpr (kEnergy) power -= tau[0] * in.w_rel[0] + tau[1] * in.w_rel[1] + tau[2] * in.w_rel[2];
      for (int k = 0; k < 3; ++k) {
        out.t_i[k] += tau[k];
        out.t_j[k] -= tau[k];
      }
    }
  }
  if constexpr (kEnergy) out.dissipation_power = power;
}

}  // namespace millkin::dem
