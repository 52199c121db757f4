#pragma once
// The DEM time loop: velocity Verlet with rotation for the particles and the ball, contact forces from
// the neighbour list (particle-particle), the plate at z = 0, optional side walls, and the ball checked
// against the particle cells its bounding box covers.
//
// Determinism, whatever the thread count: a pair's force on the particle of its row is summed in that row,
// in slot order; its reactions on a particle are summed apart, from zero, in ascending slot order, and that
// sum is added to the row's; then the plate, walls and ball in a fixed order. With more than one thread each
// reaction is stored at the pair's place in the list's transpose and, after a barrier, each particle gathers
// its run of them; one thread visits the slots in ascending order anyway and adds each reaction to the
// partner's sum at once (the same additions in the same order, without the store, the transpose and the
// gather). Every particle's force is so summed in one order that the neighbour list alone fixes (LAMMPS's
// newton-off and GPU DEM codes get the same by computing each pair twice; here it is computed once).
#include <array>
#include <cstdint>
#include <vector>

#include "dem/cell_grid.hpp"
#include "dem/contact/contact_table.hpp"
#include "dem/contact_event.hpp"
#include "dem/contact_track.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"
#include "dem/verlet_passes.hpp"

namespace millkin::dem {

struct SimulationConfig {
  Box box;                       // lateral size; periodic or walled
  int plate_material = 0;
  int wall_material = 0;
  double gravity[3] = {0.0, 0.0, -9.81};
  double dt = 1e-6;              // s
  double skin = 0.0;             // m, Verlet skin (0: 0.1 x the smallest diameter)
  bool plate = true;             // rigid plate at z = 0
  bool record_events = false;
  int threads = 0;               // 0: OMP_NUM_THREADS, fewer for small systems (one per 2000 particles)
  ContactTable table;
};

class Simulation {
 public:
  Simulation(SimulationConfig config, Particles particles, Ball ball);

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return cfg_.dt; }
  const Particles& particles() const { return p_; }
  Particles& particles() { return p_; }
  const Ball& ball() const { return ball_; }
  const SimulationConfig& config() const { return cfg_; }

  double particle_kinetic_energy() const;   // J, translational + rotational
  double ball_kinetic_energy() const;       // J
  bool ball_touching() const { return ball_contacts_ > 0; }
  std::int64_t neighbor_rebuilds() const { return rebuilds_; }
  int threads() const { return threads_; }
  std::size_t pairs() const { return list_.pairs(); }
  std::size_t bytes() const;                // memory held by the state, lists and buffers

  // Finished contact events so far, plus the still-open ones closed at the current time when asked;
  // sorted by (first touch, kind, a, b), so the order is reproducible.
  std::vector<ContactEvent> events(bool close_open) const;

 private:
  using ForcePass = void (Simulation::*)();
  template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
  void compute_forces();
  template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
  void pair_rows(int thread, std::int32_t lo, std::int32_t hi);
  template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
  void boundary_rows(int thread, std::int32_t lo, std::int32_t hi);
  template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
  void ball_contacts();
  template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
  void boundary_contact(std::int32_t i, int wall, const double n[3], double delta);
  template <NormalModel M, bool F, bool R, bool Rec>
  static ForcePass pass();
  void rebuild();
  void rebuild_ball_list();
  void kick(double half_dt);
  // The force and torque on particle i (f[0..2], f[3..5]).
  void set_force(std::int64_t i, const double f[6]) {
    p_.fx[i] = f[0];
    p_.fy[i] = f[1];
    p_.fz[i] = f[2];
    p_.tx[i] = f[3];
    p_.ty[i] = f[4];
    p_.tz[i] = f[5];
  }
  SimulationConfig cfg_;
  Particles p_;
  Ball ball_;
  RadiusLevels levels_;
  NeighborList list_;
  ForcePass force_pass_ = nullptr;
  double time_ = 0.0;
  std::int64_t steps_ = 0, rebuilds_ = 0;
  double max_radius_ = 0.0;
  double ball_margin_ = 0.0;
  bool friction_ = false;
  int threads_ = 1;

  std::vector<double> ref_x_, ref_y_, ref_z_;  // positions at the last rebuild
  std::vector<TopMoves> top_moves_;            // per thread: the two largest squared moves since then
  double ball_ref_[3] = {0, 0, 0};
  std::vector<std::int32_t> ball_near_;
  std::vector<std::int8_t> ball_sx_, ball_sy_;
  int ball_contacts_ = 0;

  // The partner's share of each pair, -F and its torque, in transpose order (pair_stride_ doubles per slot;
  // 3 when neither friction nor rolling can make a torque): zero while the pair does not touch, so the
  // gather reads each particle's run straight through.
  std::vector<double> pair_force_;
  // One thread (direct_reactions_, set once): each particle's reaction sum so far this step (pair_stride_
  // doubles per particle), instead of the stored shares.
  bool direct_reactions_ = true;
  std::vector<double> reaction_;
  int pair_stride_ = 6;
  // Boundary springs and open events: [0] plate, [1..4] walls x-, x+, y-, y+, [5] ball, one array per
  // boundary indexed by particle, held only for the boundaries the scene has (no walls in a periodic bed, no
  // ball slot without a ball). Per boundary, so the plate's springs of neighbouring particles share cache
  // lines: interleaved per particle (6 x 64 B tracks, 6 x 24 B springs) each plate contact touched two lines
  // of its own, and past the L3 cache the plate contacts took 26 % of a step at 198k particles (docs/dem.md).
  static constexpr int kBoundaries = 6;
  double* boundary_spring(int wall, std::size_t i) { return boundary_xi_[static_cast<std::size_t>(wall)].data() + 3 * i; }
  ContactTrack& boundary_track(int wall, std::size_t i) { return boundary_track_[static_cast<std::size_t>(wall)][i]; }
  std::array<std::vector<double>, kBoundaries> boundary_xi_;          // 3 per particle (when friction)
  std::array<std::vector<ContactTrack>, kBoundaries> boundary_track_;  // 1 per particle (when recording)
  std::vector<std::uint8_t> boundary_touch_;   // bit w set while touching boundary w
  ContactTrack ball_plate_track_;
  double ball_plate_xi_[3] = {0, 0, 0};
  mutable std::vector<std::vector<ContactEvent>> thread_events_;
};

}  // namespace millkin::dem
