// Velocity Verlet's streaming passes (dem/verlet_passes.hpp) against the loop they replace, written out here:
// the same positions and velocities to the bit, and the two largest squared moves of any row range, across
// the passes' 256-row blocks and in every order the threads' results are merged.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include "dem/verlet_passes.hpp"

namespace millkin::dem {
namespace {

Particles random_particles(std::size_t n, std::uint64_t seed) {
  Particles p;
  p.resize(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
    for (double& e : *v) e = u(rng);
  for (std::size_t i = 0; i < n; ++i) {
    p.inv_mass[i] = 1.0 + 1e3 * (u(rng) + 1.0);
    p.inv_inertia[i] = 1.0 + 1e6 * (u(rng) + 1.0);
  }
  return p;
}

TEST(VerletPasses, KickAndDriftEqualTheFusedLoopBitForBitAndFindTheTwoLargestMoves) {
  const double g[3] = {0.1, -0.2, -9.81}, h = 3.7e-7, dt = 2.0 * h;
  for (const std::size_t n : {1u, 2u, 255u, 256u, 257u, 1000u, 4099u}) {
    Particles p = random_particles(n, n), q = p;
    std::vector<double> rx(p.x), ry(p.y), rz(p.z);
    std::mt19937_64 rng(7 * n);
    for (std::size_t i = 0; i < n; ++i) rx[i] -= 1e-3 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    // The loop of Simulation::step before the passes: half kick, drift, squared move, per row.
    std::vector<double> d2(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double im = q.inv_mass[i], iI = q.inv_inertia[i];
      q.vx[i] += h * (q.fx[i] * im + g[0]);
      q.vy[i] += h * (q.fy[i] * im + g[1]);
      q.vz[i] += h * (q.fz[i] * im + g[2]);
      q.wx[i] += h * q.tx[i] * iI;
      q.wy[i] += h * q.ty[i] * iI;
      q.wz[i] += h * q.tz[i] * iI;
      q.x[i] += dt * q.vx[i];
      q.y[i] += dt * q.vy[i];
      q.z[i] += dt * q.vz[i];
      const double dx = q.x[i] - rx[i], dy = q.y[i] - ry[i], dz = q.z[i] - rz[i];
      d2[i] = dx * dx + dy * dy + dz * dz;
    }
    // Three uneven "threads", merged in two orders.
    const std::int64_t a = static_cast<std::int64_t>(n) / 3, b = static_cast<std::int64_t>(n) * 3 / 4;
    const TopMoves t0 = half_kick_and_drift(p, rx.data(), ry.data(), rz.data(), 0, a, h, dt, g);
    const TopMoves t1 = half_kick_and_drift(p, rx.data(), ry.data(), rz.data(), a, b, h, dt, g);
    const TopMoves t2 = half_kick_and_drift(p, rx.data(), ry.data(), rz.data(), b, static_cast<std::int64_t>(n), h, dt, g);
    for (auto [v, w] : {std::pair{&p.x, &q.x}, {&p.y, &q.y}, {&p.z, &q.z}, {&p.vx, &q.vx}, {&p.vy, &q.vy},
                        {&p.vz, &q.vz}, {&p.wx, &q.wx}, {&p.wy, &q.wy}, {&p.wz, &q.wz}})
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ((*v)[i], (*w)[i]) << "n " << n << " row " << i;
    std::sort(d2.begin(), d2.end(), std::greater<>());
    const double second = n > 1 ? d2[1] : 0.0;
    for (const TopMoves& top : {merge(merge(t0, t1), t2), merge(merge(t2, t0), t1)}) {
      EXPECT_EQ(top.first, d2[0]) << "n " << n;
      EXPECT_EQ(top.second, second) << "n " << n;
    }
  }
}

TEST(VerletPasses, ClosingHalfKickIsVPlusHTimesForceOverMassPlusGravity) {
  const double g[3] = {0.0, 0.0, -9.81}, h = 1e-6;
  Particles p = random_particles(300, 3), q = p;
  half_kick(p, 10, 290, h, g);
  for (std::size_t i = 0; i < 300; ++i) {
    const bool in = i >= 10 && i < 290;
    EXPECT_EQ(p.vz[i], in ? q.vz[i] + h * (q.fz[i] * q.inv_mass[i] + g[2]) : q.vz[i]) << i;
    EXPECT_EQ(p.wx[i], in ? q.wx[i] + h * q.tx[i] * q.inv_inertia[i] : q.wx[i]) << i;
    EXPECT_EQ(p.x[i], q.x[i]) << i;  // no drift
  }
}

}  // namespace
}  // namespace millkin::dem
