#include "dem/verlet_passes.hpp"

#include <algorithm>

#include "common/avx2_clone.hpp"

namespace millkin::dem {

namespace {

// Plain loops on raw pointers, so that both clones vectorise (GCC 12 does not vectorise them as members).
MILLKIN_AVX2_CLONE void kick_loop(std::int64_t lo, std::int64_t hi, double h, double gx, double gy, double gz,
                                  double* __restrict vx, double* __restrict vy, double* __restrict vz,
                                  double* __restrict wx, double* __restrict wy, double* __restrict wz,
                                  const double* __restrict fx, const double* __restrict fy,
                                  const double* __restrict fz, const double* __restrict tx,
                                  const double* __restrict ty, const double* __restrict tz,
                                  const double* __restrict inv_m, const double* __restrict inv_I) {
  for (std::int64_t i = lo; i < hi; ++i) {
    const double im = inv_m[i], iI = inv_I[i];
    vx[i] += h * (fx[i] * im + gx);
    vy[i] += h * (fy[i] * im + gy);
    vz[i] += h * (fz[i] * im + gz);
    wx[i] += h * tx[i] * iI;
    wy[i] += h * ty[i] * iI;
    wz[i] += h * tz[i] * iI;
  }
}

// x += dt v over [0, n), and each row's squared move from its reference position into d2.
MILLKIN_AVX2_CLONE void drift_loop(std::int64_t n, double dt, double* __restrict x, double* __restrict y,
                                   double* __restrict z, const double* __restrict vx, const double* __restrict vy,
                                   const double* __restrict vz, const double* __restrict rx,
                                   const double* __restrict ry, const double* __restrict rz,
                                   double* __restrict d2) {
  for (std::int64_t i = 0; i < n; ++i) {
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
    const double dx = x[i] - rx[i], dy = y[i] - ry[i], dz = z[i] - rz[i];
    d2[i] = dx * dx + dy * dy + dz * dz;
  }
}

}  // namespace

void half_kick(Particles& p, std::int64_t lo, std::int64_t hi, double h, const double g[3]) {
  kick_loop(lo, hi, h, g[0], g[1], g[2], p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(),
            p.wz.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data(),
            p.inv_mass.data(), p.inv_inertia.data());
}

TopMoves half_kick_and_drift(Particles& p, const double* ref_x, const double* ref_y, const double* ref_z,
                             std::int64_t lo, std::int64_t hi, double h, double dt, const double gravity[3]) {
  // In blocks that stay in L1, so the particles are read once as by a fused loop; the top two is a scalar
  // scan of each block's moves.
  constexpr std::int64_t kBlock = 256;
  double d2[kBlock];
  TopMoves top;
  for (std::int64_t b = lo; b < hi; b += kBlock) {
    const std::int64_t len = std::min(kBlock, hi - b);
    half_kick(p, b, b + len, h, gravity);
    drift_loop(len, dt, p.x.data() + b, p.y.data() + b, p.z.data() + b, p.vx.data() + b, p.vy.data() + b,
               p.vz.data() + b, ref_x + b, ref_y + b, ref_z + b, d2);
    for (std::int64_t k = 0; k < len; ++k) top.add(d2[k]);
  }
  return top;
}

TopMoves merge(TopMoves a, TopMoves b) {
  a.add(b.first);
  a.add(b.second);
  return a;
}

}  // namespace millkin::dem
