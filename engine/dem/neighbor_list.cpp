#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <omp.h>

namespace millkin::dem {

namespace {
// The periodic image of a candidate: the one its cell was found in, or the nearest when the query box
// covered the whole period (then every image is in the box and the nearest is the one that can touch).
// v.resize(n) with room to spare: the pair count drifts up and down between builds, and a vector that grows
// past its capacity is a fresh allocation, its pages faulted in on one thread (see neighbor_list.hpp).
template <class V>
void resize_with_room(V& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 4);
  v.resize(n);
}

std::int8_t periodic_image(int found_in, double d, double L, bool periodic) {
  if (!periodic) return 0;
  return found_in != CellGrid::kAnyImage ? static_cast<std::int8_t>(found_in) : static_cast<std::int8_t>(std::lround(d / L));
}
}  // namespace

void NeighborList::build(const Particles& p, const Box& box, const RadiusLevels& levels, double skin,
                         bool with_history, bool with_tracks, bool with_transpose, int threads) {
  box_ = box;
  skin_ = skin;
  level_r_max_ = levels.r_max;
  const std::size_t n_levels = levels.r_max.size();
  if (grids_.size() != n_levels) grids_ = std::vector<CellGrid>(n_levels);
  for (std::size_t lv = 0; lv < n_levels; ++lv)
    grids_[lv].build(box, p.x.data(), p.y.data(), p.z.data(), levels.members[lv], 2.0 * levels.r_max[lv] + skin);

  const auto n = static_cast<std::int32_t>(p.size());
  chunks_.resize(static_cast<std::size_t>(threads));
  // Plain pointers: the compiler cannot tell that the row being filled does not alias the positions.
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict pz = p.z.data();
  const double* __restrict pr = p.radius.data();
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::int32_t lo = static_cast<std::int32_t>(static_cast<long>(n) * t / threads);
    const std::int32_t hi = static_cast<std::int32_t>(static_cast<long>(n) * (t + 1) / threads);
    Chunk& ch = chunks_[static_cast<std::size_t>(t)];
    ch.j.clear();
    ch.count.clear();
    ch.image.clear();
    std::vector<std::pair<std::int32_t, std::uint8_t>> row;
    for (std::int32_t i = lo; i < hi; ++i) {
      row.clear();
      const int li = levels.level_of[static_cast<std::size_t>(i)];
      const double xi_ = px[i], yi_ = py[i], zi_ = pz[i], ri = pr[i];
      for (std::size_t lv = static_cast<std::size_t>(li); lv < n_levels; ++lv) {
        const bool same = lv == static_cast<std::size_t>(li);
        const double R = ri + level_r_max_[lv] + skin;
        grids_[lv].for_each_near(xi_, yi_, zi_, R, [&](std::int32_t jj, int cx, int cy) {
          if (same && jj <= i) return;
          double dx = xi_ - px[jj], dy = yi_ - py[jj];
          // j found at x_j + c Lx: d = x_i - x_j - c Lx, so the stored image is c itself
          const std::int8_t ix = periodic_image(cx, dx, box.Lx, box.periodic), iy = periodic_image(cy, dy, box.Ly, box.periodic);
          dx -= ix * box.Lx;
          dy -= iy * box.Ly;
          const double dz = zi_ - pz[jj], cut = ri + pr[jj] + skin;
          if (dx * dx + dy * dy + dz * dz < cut * cut)
            row.emplace_back(jj, image_code(ix, iy));
        });
      }
      std::sort(row.begin(), row.end());
      ch.count.push_back(static_cast<std::int32_t>(row.size()));
      for (const auto& [jj, code] : row) {
        ch.j.push_back(jj);
        ch.image.push_back(code);
      }
    }
  }
  std::vector<std::int32_t>& new_start = next_start_;
  std::vector<std::int32_t>& new_j = next_j_;
  std::vector<std::uint8_t>& new_image = next_image_;
  new_start.resize(static_cast<std::size_t>(n) + 1);
  new_start[0] = 0;
  new_j.clear();
  new_image.clear();
  {
    std::size_t total = 0;
    for (const auto& ch : chunks_) total += ch.j.size();
    if (new_j.capacity() < total) new_j.reserve(total + total / 4);
    if (new_image.capacity() < total) new_image.reserve(total + total / 4);
    std::size_t row = 0;
    for (const auto& ch : chunks_) {
      for (const auto c : ch.count) {
        new_start[row + 1] = new_start[row] + c;
        ++row;
      }
      new_j.insert(new_j.end(), ch.j.begin(), ch.j.end());
      new_image.insert(new_image.end(), ch.image.begin(), ch.image.end());
    }
  }
  // Carry the spring history and open events of pairs present in both lists (rows sorted by partner); every
  // slot is written here, a new pair's state as zero, so the kept buffers need no clearing first.
  std::vector<std::uint8_t>& new_touching = next_touching_;
  std::vector<double>& new_xi = next_xi_;
  std::vector<ContactTrack>& new_track = next_track_;
  resize_with_room(new_touching, new_j.size());
  resize_with_room(new_xi, with_history ? 3 * new_j.size() : 0);
  resize_with_room(new_track, with_tracks ? new_j.size() : 0);
  const bool had = row_start.size() == static_cast<std::size_t>(n) + 1;
  const bool carry_xi = with_history && had && !xi.empty(), carry_track = with_tracks && had && !track.empty();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int32_t i = 0; i < n; ++i) {
    std::int32_t a = had ? row_start[i] : 0;
    const std::int32_t a_end = had ? row_start[i + 1] : 0;
    for (std::int32_t b = new_start[i]; b < new_start[i + 1]; ++b) {
      while (a < a_end && j[a] < new_j[b]) ++a;
      const bool kept = a < a_end && j[a] == new_j[b];
      new_touching[b] = kept ? touching[a] : 0;
      if (with_history)
        for (int k = 0; k < 3; ++k) new_xi[3 * b + k] = kept && carry_xi ? xi[3 * a + k] : 0.0;
      if (with_tracks) new_track[b] = kept && carry_track ? track[a] : ContactTrack{};
    }
  }
  // The pair's effective radius and mass do not change between rebuilds: two divisions per pair here
  // instead of two per touching pair and step.
  resize_with_room(r_star, new_j.size());
  resize_with_room(m_star, new_j.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int32_t i = 0; i < n; ++i)
    for (std::int32_t b = new_start[i]; b < new_start[i + 1]; ++b) {
      const auto jj = static_cast<std::size_t>(new_j[b]);
      const double ri = p.radius[i], rj = p.radius[jj], mi = p.mass[i], mj = p.mass[jj];
      r_star[b] = ri * rj / (ri + rj);
      m_star[b] = mi * mj / (mi + mj);
    }
  row_start.swap(new_start);
  j.swap(new_j);
  if (with_transpose) {
    build_transpose(n);
  } else {
    in_start.clear();
    transposed.clear();
  }
  image.swap(new_image);
  touching.swap(new_touching);
  xi.swap(new_xi);
  track.swap(new_track);
}

// A counting sort of the slots by partner; slots are visited in order, so each partner's run ascends.
void NeighborList::build_transpose(std::int32_t n) {
  in_start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const std::int32_t jj : j) ++in_start[static_cast<std::size_t>(jj) + 1];
  for (std::int32_t p = 0; p < n; ++p) in_start[p + 1] += in_start[p];
  resize_with_room(transposed, j.size());
  next_in_.assign(in_start.begin(), in_start.end() - 1);
  for (std::size_t s = 0; s < j.size(); ++s) transposed[s] = next_in_[static_cast<std::size_t>(j[s])]++;
}

void NeighborList::near_sphere(const Particles& p, const double c[3], double r, double margin,
                               std::vector<std::int32_t>& out, std::vector<std::int8_t>& osx,
                               std::vector<std::int8_t>& osy) const {
  out.clear();
  osx.clear();
  osy.clear();
  for (std::size_t lv = 0; lv < grids_.size(); ++lv) {
    const double R = r + level_r_max_[lv] + margin + skin_;  // j may have moved up to a skin from its cell
    grids_[lv].for_each_near(c[0], c[1], c[2], R, [&](std::int32_t jj, int cx, int cy) {
      double dx = p.x[jj] - c[0], dy = p.y[jj] - c[1];
      // here d = x_j - c_ball - s Lx with j found at x_j + cx Lx, so s = -cx
      const std::int8_t ix = periodic_image(cx == CellGrid::kAnyImage ? cx : -cx, dx, box_.Lx, box_.periodic),
                        iy = periodic_image(cy == CellGrid::kAnyImage ? cy : -cy, dy, box_.Ly, box_.periodic);
      dx -= ix * box_.Lx;
      dy -= iy * box_.Ly;
      const double dz = p.z[jj] - c[2], cut = r + p.radius[jj] + margin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) {
        out.push_back(jj);
        osx.push_back(ix);
        osy.push_back(iy);
      }
    });
  }
  // Sorted so that the ball's contacts are always summed in the same order.
  std::vector<std::size_t> order(out.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return out[a] < out[b]; });
  std::vector<std::int32_t> o2;
  std::vector<std::int8_t> x2, y2;
  for (const auto k : order) o2.push_back(out[k]), x2.push_back(osx[k]), y2.push_back(osy[k]);
  out.swap(o2);
  osx.swap(x2);
  osy.swap(y2);
}

std::size_t NeighborList::bytes() const {
  std::size_t b = row_start.capacity() * 4 + j.capacity() * 4 + touching.capacity() + image.capacity() +
                  (in_start.capacity() + transposed.capacity()) * 4 +
                  (xi.capacity() + r_star.capacity() + m_star.capacity()) * 8 +
                  track.capacity() * sizeof(ContactTrack);
  // The list being built, kept between builds (peak memory: the old and the new list meet in a build).
  b += (next_start_.capacity() + next_j_.capacity() + next_in_.capacity()) * 4 + next_image_.capacity() +
       next_touching_.capacity() + next_xi_.capacity() * 8 + next_track_.capacity() * sizeof(ContactTrack);
  for (const auto& ch : chunks_) b += (ch.j.capacity() + ch.count.capacity()) * 4 + ch.image.capacity();
  return b;
}

}  // namespace millkin::dem
