#pragma once
// Size-aware binning for contact detection (the idea of LAMMPS `neighbor multi`): particles are split
// into levels of similar radius (each level spans at most a factor 2), and each level has its own cell
// grid sized by its largest particle. A particle looks for partners in every level through a box query,
// so a 10:1 mixture costs O(N) instead of every fine particle scanning cells sized by the coarse ones.
#include <cmath>
#include <cstdint>
#include <vector>

namespace millkin::dem {

struct Box {
  double Lx = 0.0, Ly = 0.0;
  bool periodic = true;  // periodic in x and y; otherwise the box is [0,Lx] x [0,Ly] (walls)
};

class CellGrid {
 public:
  // Bins `members` (particle indices) with cells at least `cell` wide. Positions are already wrapped.
  void build(const Box& box, const double* x, const double* y, const double* z, const std::vector<std::int32_t>& members,
             double cell);

  // Calls f(j, sx, sy) for each member whose cell intersects the box of half-width R around (cx, cy, cz).
  // (sx, sy) is the periodic image the member was found in (its position plus sx Lx, sy Ly), known from the
  // cell's unwrapped index, so callers need no rounding per candidate; kAnyImage when the box covers the
  // whole period on that axis (the caller then picks the nearest image itself).
  static constexpr int kAnyImage = -128;
  template <class F>
  void for_each_near(double cx, double cy, double cz, double R, F&& f) const {
    if (items_.empty()) return;
    int x_lo, x_hi, y_lo, y_hi;
    const bool x_all = axis_range(cx, R, cell_x_, nx_, x_lo, x_hi);
    const bool y_all = axis_range(cy, R, cell_y_, ny_, y_lo, y_hi);
    const int z_lo = clamp(static_cast<int>(std::floor((cz - R - zmin_) / cell_z_)), nz_);
    const int z_hi = clamp(static_cast<int>(std::floor((cz + R - zmin_) / cell_z_)), nz_);
    for (int iz = z_lo; iz <= z_hi; ++iz)
      for (int ky = y_lo; ky <= y_hi; ++ky) {
        const int iy = wrap(ky, ny_);
        const int sy = y_all ? kAnyImage : (ky - iy) / ny_;
        for (int kx = x_lo; kx <= x_hi; ++kx) {
          const int ix = wrap(kx, nx_);
          const int sx = x_all ? kAnyImage : (kx - ix) / nx_;
          const int c = (iz * ny_ + iy) * nx_ + ix;
          for (int s = start_[c]; s < start_[c + 1]; ++s) f(items_[s], sx, sy);
        }
      }
  }

 private:
  // The cell range [lo, hi] (unwrapped when periodic) on one axis; true when it covers the whole period.
  bool axis_range(double c, double R, double cell, int n, int& lo, int& hi) const {
    lo = static_cast<int>(std::floor((c - R) / cell));
    hi = static_cast<int>(std::floor((c + R) / cell));
    if (periodic_) {
      if (hi - lo + 1 >= n) {
        lo = 0, hi = n - 1;
        return true;
      }
    } else {
      lo = clamp(lo, n);
      hi = clamp(hi, n);
    }
    return false;
  }
  static int clamp(int k, int n) { return k < 0 ? 0 : (k >= n ? n - 1 : k); }
  int wrap(int k, int n) const {
    if (!periodic_) return k;
    k %= n;
    return k < 0 ? k + n : k;
  }
  int cell_of(double x, double y, double z) const;

  bool periodic_ = true;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  double cell_x_ = 1.0, cell_y_ = 1.0, cell_z_ = 1.0, zmin_ = 0.0;
  std::vector<std::int32_t> start_;  // cell c holds items_[start_[c] .. start_[c+1])
  std::vector<std::int32_t> items_;
};

// Radius levels: level 0 holds the largest particles; each level spans radii in (r_max/2, r_max].
struct RadiusLevels {
  std::vector<std::int8_t> level_of;          // by particle
  std::vector<double> r_max;                  // by level
  std::vector<std::vector<std::int32_t>> members;
  static RadiusLevels from_radii(const std::vector<double>& radius);
};

}  // namespace millkin::dem
