#pragma once
// Verlet neighbour list with a skin, built from the size-aware cell grids (cell_grid.hpp). Each pair is
// stored once, in the row of one of its particles, rows sorted by partner index so the tangential spring
// history (and the open contact events) carry across rebuilds by a merge of old and new rows.
#include <cstdint>
#include <vector>

#include "dem/cell_grid.hpp"
#include "dem/contact_track.hpp"
#include "dem/particles.hpp"

namespace millkin::dem {

// A pair within a contact range is at most one period apart on each axis (the box exceeds two ranges), so
// its image (sx, sy) in {-1, 0, 1}^2 fits one byte, and the pair loop reads the shift from a 9-entry table.
inline std::uint8_t image_code(int sx, int sy) { return static_cast<std::uint8_t>((sx + 1) * 3 + (sy + 1)); }
inline int image_sx(std::uint8_t code) { return code / 3 - 1; }
inline int image_sy(std::uint8_t code) { return code % 3 - 1; }

class NeighborList {
 public:
  // Rebuilds from the current (wrapped) positions; pairs closer than r_i + r_j + skin are kept. The
  // transpose (below) only when asked: the threaded force gather reads it.
  void build(const Particles& p, const Box& box, const RadiusLevels& levels, double skin, bool with_history,
             bool with_tracks, bool with_transpose, int threads);

  // Particles whose centres lie within r_ball + r_j + margin of the point (via the same grids): used
  // for the ball, which is never binned. Positions may have moved up to a skin since the build.
  void near_sphere(const Particles& p, const double c[3], double r, double margin, std::vector<std::int32_t>& out,
                   std::vector<std::int8_t>& sx, std::vector<std::int8_t>& sy) const;

  std::size_t pairs() const { return j.size(); }
  std::size_t bytes() const;

  std::vector<std::int32_t> row_start;  // N + 1
  std::vector<std::int32_t> j;          // partner by slot
  std::vector<std::uint8_t> image;      // periodic image of j, image_code(sx, sy): d = x_i - x_j - (sx Lx, sy Ly)
  std::vector<std::uint8_t> touching;   // 1 while the pair overlaps: the only per-slot state a far pair reads
  std::vector<double> r_star, m_star;   // R* and m* of the pair, so a touching pair divides only once per step
  std::vector<double> xi;               // tangential spring, 3 per slot (when friction)
  std::vector<ContactTrack> track;      // open contact events, per slot (when recording)
  // The transpose, by partner: position q in [in_start[p], in_start[p + 1]) holds, in ascending slot order,
  // a slot whose partner is p; transposed[s] is slot s's position q. With threads, a particle's force is
  // gathered through it in an order fixed by the list alone. Empty when not asked for.
  std::vector<std::int32_t> in_start;    // N + 1
  std::vector<std::int32_t> transposed;  // by slot

 private:
  void build_transpose(std::int32_t n);

  // The list being built, kept from one build to the next (swapped with the live one), and each thread's
  // rows: a rebuild then writes into memory it already holds. Fresh vectors of this size come from mmap
  // (glibc), so every rebuild faulted in and zeroed its pages on one thread; the rebuilds took 12 % of the
  // run at 14k particles (docs/dem.md, which also says what it gained: one and two threads alike). The old
  // and the new list coexist during a build anyway, so the peak memory is about what it was (+4 %).
  struct Chunk {
    std::vector<std::int32_t> j, count;
    std::vector<std::uint8_t> image;
  };
  std::vector<Chunk> chunks_;
  std::vector<std::int32_t> next_start_, next_j_, next_in_;
  std::vector<std::uint8_t> next_image_, next_touching_;
  std::vector<double> next_xi_;
  std::vector<ContactTrack> next_track_;

  Box box_;
  double skin_ = 0.0;
  std::vector<CellGrid> grids_;
  std::vector<double> level_r_max_;
};

}  // namespace millkin::dem
