#include "dem/cell_grid.hpp"

#include <algorithm>

namespace millkin::dem {

int CellGrid::cell_of(double x, double y, double z) const {
  const int ix = clamp(static_cast<int>(std::floor(x / cell_x_)), nx_);
  const int iy = clamp(static_cast<int>(std::floor(y / cell_y_)), ny_);
  const int iz = clamp(static_cast<int>(std::floor((z - zmin_) / cell_z_)), nz_);
  return (iz * ny_ + iy) * nx_ + ix;
}

void CellGrid::build(const Box& box, const double* x, const double* y, const double* z,
                     const std::vector<std::int32_t>& members, double cell) {
  periodic_ = box.periodic;
  nx_ = std::max(1, static_cast<int>(box.Lx / cell));
  ny_ = std::max(1, static_cast<int>(box.Ly / cell));
  cell_x_ = box.Lx / nx_;
  cell_y_ = box.Ly / ny_;
  cell_z_ = cell;
  items_.assign(members.size(), 0);
  if (members.empty()) {
    start_.assign(2, 0);
    return;
  }
  double zlo = z[members[0]], zhi = zlo;
  for (const auto i : members) zlo = std::min(zlo, z[i]), zhi = std::max(zhi, z[i]);
  zmin_ = zlo;
  // Particles thrown far up share the top layer instead of growing the grid without bound.
  const long layers_needed = static_cast<long>((zhi - zlo) / cell_z_) + 1;
  const long layer_cap = std::max<long>(1, 4 * static_cast<long>(members.size()) / (nx_ * ny_) + 2);
  nz_ = static_cast<int>(std::min(layers_needed, layer_cap));
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  start_.assign(cells + 1, 0);
  std::vector<std::int32_t> cell_index(members.size());
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto i = members[k];
    cell_index[k] = cell_of(x[i], y[i], z[i]);
    ++start_[static_cast<std::size_t>(cell_index[k]) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t k = 0; k < members.size(); ++k) items_[static_cast<std::size_t>(fill[cell_index[k]]++)] = members[k];
}

RadiusLevels RadiusLevels::from_radii(const std::vector<double>& radius) {
  RadiusLevels L;
  L.level_of.assign(radius.size(), 0);
  std::vector<double> sorted(radius);
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  for (const double r : sorted)
    if (L.r_max.empty() || r <= 0.5 * L.r_max.back()) L.r_max.push_back(r);
  L.members = std::vector<std::vector<std::int32_t>>(L.r_max.size());
  for (std::size_t i = 0; i < radius.size(); ++i) {
    std::size_t lv = 0;
    while (lv + 1 < L.r_max.size() && radius[i] <= L.r_max[lv + 1]) ++lv;
    L.level_of[i] = static_cast<std::int8_t>(lv);
    L.members[lv].push_back(static_cast<std::int32_t>(i));
  }
  return L;
}

}  // namespace millkin::dem
