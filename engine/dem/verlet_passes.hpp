#pragma once
// Velocity Verlet's streaming passes over the particle rows [lo, hi) of one thread (the force pass between
// them is simulation.cpp's): each row is its own, so results do not depend on the split. Compiled with an AVX2
// clone (common/avx2_clone.hpp): without FMA every element gets the same multiplies and adds in the same
// order as the portable version, so the results do not depend on the CPU either.
#include <algorithm>
#include <cstdint>

#include "dem/particles.hpp"

namespace millkin::dem {

// The two largest squared moves since the last neighbour rebuild (first >= second), which decide the next.
struct TopMoves {
  double first = 0.0, second = 0.0;
  void add(double d2) {
    if (d2 > second) {
      second = std::min(d2, first);
      first = std::max(d2, first);
    }
  }
};

// v += h (F/m + g), w += h tau/I
void half_kick(Particles& p, std::int64_t lo, std::int64_t hi, double h, const double gravity[3]);

// The half kick, then x += dt v; returns the rows' two largest squared moves from the reference positions.
TopMoves half_kick_and_drift(Particles& p, const double* ref_x, const double* ref_y, const double* ref_z,
                             std::int64_t lo, std::int64_t hi, double h, double dt, const double gravity[3]);

// The two largest of both (the rows of all threads, in any order).
TopMoves merge(TopMoves a, TopMoves b);

}  // namespace millkin::dem
