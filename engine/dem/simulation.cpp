#include "dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <omp.h>

#include "dem/contact/contact_kernel.hpp"
#include "dem/contact/effective_properties.hpp"
#include "dem/hot_loop.hpp"

namespace millkin::dem {

namespace {
constexpr int kPlate = 0, kBallSlot = 5;
}  // namespace

template <NormalModel M, bool F, bool R, bool Rec>
Simulation::ForcePass Simulation::pass() {
  return &Simulation::compute_forces<M, F, R, Rec>;
}

Simulation::Simulation(SimulationConfig config, Particles particles, Ball ball)
    : cfg_(std::move(config)), p_(std::move(particles)), ball_(ball) {
  const std::size_t n = p_.size();
  levels_ = RadiusLevels::from_radii(p_.radius);
  double r_min = ball_.present ? ball_.radius : 1.0;
  for (const double r : p_.radius) max_radius_ = std::max(max_radius_, r), r_min = std::min(r_min, r);
  if (cfg_.skin <= 0.0) cfg_.skin = 0.2 * r_min;
  ball_margin_ = 4.0 * cfg_.skin;
  friction_ = cfg_.table.any_friction();
  const bool rolling = cfg_.table.any_rolling();
  const bool rec = cfg_.record_events;
  // Every combination of the modes gets its own pair loop; the scene picks one here, once.
  using P = ForcePass;
  static const P hertz[2][2][2] = {
      {{pass<NormalModel::Hertz, false, false, false>(), pass<NormalModel::Hertz, false, false, true>()},
       {pass<NormalModel::Hertz, false, true, false>(), pass<NormalModel::Hertz, false, true, true>()}},
      {{pass<NormalModel::Hertz, true, false, false>(), pass<NormalModel::Hertz, true, false, true>()},
       {pass<NormalModel::Hertz, true, true, false>(), pass<NormalModel::Hertz, true, true, true>()}}};
  static const P linear[2][2][2] = {
      {{pass<NormalModel::Linear, false, false, false>(), pass<NormalModel::Linear, false, false, true>()},
       {pass<NormalModel::Linear, false, true, false>(), pass<NormalModel::Linear, false, true, true>()}},
      {{pass<NormalModel::Linear, true, false, false>(), pass<NormalModel::Linear, true, false, true>()},
       {pass<NormalModel::Linear, true, true, false>(), pass<NormalModel::Linear, true, true, true>()}}};
  const auto& table = cfg_.table.model() == NormalModel::Hertz ? hertz : linear;
  force_pass_ = table[friction_][rolling][rec];

  // Threads only pay off with a few thousand particles per thread; below that the barriers cost more than
  // the work (badly so on a loaded machine). Deterministic: depends only on N and OMP_NUM_THREADS.
  threads_ = cfg_.threads > 0 ? cfg_.threads
                              : static_cast<int>(std::clamp<std::size_t>(n / 2000, 1, static_cast<std::size_t>(omp_get_max_threads())));
  pair_stride_ = friction_ || rolling ? 6 : 3;
  direct_reactions_ = threads_ == 1;
  if (direct_reactions_) reaction_.assign(static_cast<std::size_t>(pair_stride_) * n, 0.0);
  thread_events_ = std::vector<std::vector<ContactEvent>>(static_cast<std::size_t>(threads_));
  top_moves_.assign(static_cast<std::size_t>(threads_), TopMoves{});
  boundary_touch_.assign(n, 0);
  for (int w = 0; w < kBoundaries; ++w) {
    const bool present = w == kPlate ? cfg_.plate : w == kBallSlot ? ball_.present : !cfg_.box.periodic;
    if (!present) continue;
    if (friction_) boundary_xi_[static_cast<std::size_t>(w)].assign(3 * n, 0.0);
    if (rec) boundary_track_[static_cast<std::size_t>(w)].assign(n, ContactTrack{});
  }
  rebuild();
  (this->*force_pass_)();
}

// The rows of thread t of `threads`: the same static split for every pass (results do not depend on it).
namespace {
std::pair<std::int64_t, std::int64_t> thread_rows(std::int64_t n, int t, int threads) {
  return {n * t / threads, n * (t + 1) / threads};
}
}  // namespace

void Simulation::kick(double h) {
  const auto n = static_cast<std::int64_t>(p_.size());
#pragma omp parallel num_threads(threads_)
  {
    const auto [lo, hi] = thread_rows(n, omp_get_thread_num(), threads_);
    half_kick(p_, lo, hi, h, cfg_.gravity);
  }
  if (ball_.present)
    for (int k = 0; k < 3; ++k) {
      ball_.v[k] += h * (ball_.f[k] * ball_.inv_mass + cfg_.gravity[k]);
      ball_.w[k] += h * ball_.t[k] * ball_.inv_inertia;
    }
}

void Simulation::step() {
  const double dt = cfg_.dt, h = 0.5 * dt;
  // First half kick and the drift in one pass over the particles, with each thread's two largest squared
  // moves since the last rebuild, then those over all threads.
  const auto n = static_cast<std::int64_t>(p_.size());
#pragma omp parallel num_threads(threads_)
  {
    const int t = omp_get_thread_num();
    const auto [lo, hi] = thread_rows(n, t, threads_);
    top_moves_[static_cast<std::size_t>(t)] =
        half_kick_and_drift(p_, ref_x_.data(), ref_y_.data(), ref_z_.data(), lo, hi, h, dt, cfg_.gravity);
  }
  TopMoves top;
  for (const TopMoves& t : top_moves_) top = merge(top, t);
  const double m1 = top.first, m2 = top.second;
  double ball_d2 = 0.0;
  if (ball_.present) {
    for (int k = 0; k < 3; ++k) {
      ball_.v[k] += h * (ball_.f[k] * ball_.inv_mass + cfg_.gravity[k]);
      ball_.w[k] += h * ball_.t[k] * ball_.inv_inertia;
      ball_.x[k] += dt * ball_.v[k];
      const double d = ball_.x[k] - ball_ref_[k];
      ball_d2 += d * d;
    }
  }
  time_ += dt;
  // A pair missing from the list was more than (contact + skin) apart at the rebuild; it can touch only once
  // the two particles together have moved a skin, so the list holds while the two largest moves sum to less
  // (any one particle has then moved less than a skin). This rebuilds less often than "any particle moved
  // half a skin" when a few particles move fast, as the ones the ball throws do.
  if (std::sqrt(m1) + std::sqrt(m2) > cfg_.skin) {
    rebuild();
  } else if (ball_.present) {
    // A particle may have moved up to a skin since the rebuild and, as the ball list can be newer than the
    // rebuild, up to two since the ball list was made.
    const double allowed = ball_margin_ - 2.0 * cfg_.skin;
    if (ball_d2 > allowed * allowed) rebuild_ball_list();
  }
  (this->*force_pass_)();
  kick(0.5 * dt);
  ++steps_;
}

void Simulation::rebuild() {
  const std::size_t n = p_.size();
  if (cfg_.box.periodic) {
    const double Lx = cfg_.box.Lx, Ly = cfg_.box.Ly;
    for (std::size_t i = 0; i < n; ++i) {
      p_.x[i] -= Lx * std::floor(p_.x[i] / Lx);
      p_.y[i] -= Ly * std::floor(p_.y[i] / Ly);
    }
    if (ball_.present) {
      ball_.x[0] -= Lx * std::floor(ball_.x[0] / Lx);
      ball_.x[1] -= Ly * std::floor(ball_.x[1] / Ly);
    }
  }
  ref_x_ = p_.x;
  ref_y_ = p_.y;
  ref_z_ = p_.z;
  const bool stored = !direct_reactions_;  // the gather of more threads reads the transpose
  list_.build(p_, cfg_.box, levels_, cfg_.skin, friction_, cfg_.record_events, stored, threads_);
  if (stored) {
    // Zero for every pair; the pair loop writes the touching ones before the gather reads them.
    const std::size_t shares = static_cast<std::size_t>(pair_stride_) * list_.pairs();
    if (pair_force_.capacity() < shares) pair_force_.reserve(shares + shares / 4);  // as the list's buffers
    pair_force_.assign(shares, 0.0);
  }
  rebuild_ball_list();
  ++rebuilds_;
}

void Simulation::rebuild_ball_list() {
  if (!ball_.present) return;
  for (int k = 0; k < 3; ++k) ball_ref_[k] = ball_.x[k];
  list_.near_sphere(p_, ball_.x, ball_.radius, ball_margin_, ball_near_, ball_sx_, ball_sy_);
}

// Contact of particle i with a boundary (plate, wall or ball) is assembled by the caller; this is the plate
// and walls variant where the other body is fixed and infinite.
template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
void Simulation::boundary_contact(std::int32_t i, int wall, const double n[3], double delta) {
  const int mat_other = wall == kPlate ? cfg_.plate_material : cfg_.wall_material;
  const PairCoefficients& c = cfg_.table.pair(p_.material[i], mat_other);
  const double ri = p_.radius[i];
  ContactInput in;
  for (int k = 0; k < 3; ++k) in.n[k] = n[k];
  in.delta = delta;
  in.R_star = ri;
  in.m_star = p_.mass[i];
  const double w[3] = {p_.wx[i], p_.wy[i], p_.wz[i]};
  // contact point velocity: v_i - r_i w_i x n
  in.v_rel[0] = p_.vx[i] - ri * (w[1] * n[2] - w[2] * n[1]);
  in.v_rel[1] = p_.vy[i] - ri * (w[2] * n[0] - w[0] * n[2]);
  in.v_rel[2] = p_.vz[i] - ri * (w[0] * n[1] - w[1] * n[0]);
  for (int k = 0; k < 3; ++k) in.w_rel[k] = w[k];
  in.inv_I_sum = p_.inv_inertia[i];
  in.r_i = ri;
  in.r_j = 0.0;
  double dummy[3] = {0, 0, 0};
  double* xi = kFriction ? boundary_spring(wall, static_cast<std::size_t>(i)) : dummy;
  ContactOutput out;
  evaluate_contact<kModel, kFriction, kRolling, kRecord>(c, in, cfg_.dt, cfg_.table.clip_normal_force(), xi, out);
  p_.fx[i] += out.f[0];
  p_.fy[i] += out.f[1];
  p_.fz[i] += out.f[2];
  p_.tx[i] += out.t_i[0];
  p_.ty[i] += out.t_i[1];
  p_.tz[i] += out.t_i[2];
  boundary_touch_[i] |= static_cast<std::uint8_t>(1u << wall);
  if constexpr (kRecord)
    track_contact(boundary_track(wall, static_cast<std::size_t>(i)), time_, in.m_star, out, delta, cfg_.dt);
}

template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
void Simulation::compute_forces() {
  const auto n = static_cast<std::int32_t>(p_.size());
  const int threads = threads_;
  // Static row ranges; the sums do not depend on them (see simulation.hpp).
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const auto [first, last] = thread_rows(n, t, threads);
    const auto lo = static_cast<std::int32_t>(first), hi = static_cast<std::int32_t>(last);
    pair_rows<kModel, kFriction, kRolling, kRecord>(t, lo, hi);
#pragma omp barrier
    boundary_rows<kModel, kFriction, kRolling, kRecord>(t, lo, hi);
  }
  ball_contacts<kModel, kFriction, kRolling, kRecord>();
}

// Particle-particle contacts of rows [lo, hi): the row's own sum into the particle's force, the partner's
// share into the pair's slot.
template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
MILLKIN_HOT_LOOP void Simulation::pair_rows(int t, std::int32_t lo, std::int32_t hi) {
  const double Lx = cfg_.box.Lx, Ly = cfg_.box.Ly, dt = cfg_.dt;
  const bool clip = cfg_.table.clip_normal_force();
  const ContactTable& table = cfg_.table;
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vx.data();
  const double* __restrict vy = p_.vy.data();
  const double* __restrict vz = p_.vz.data();
  const double* __restrict wx = p_.wx.data();
  const double* __restrict wy = p_.wy.data();
  const double* __restrict wz = p_.wz.data();
  const double* __restrict rad = p_.radius.data();
  const std::int32_t* __restrict mat = p_.material.data();
  const std::int32_t* __restrict row = list_.row_start.data();
  const std::int32_t* __restrict nj = list_.j.data();
  const std::uint8_t* __restrict image = list_.image.data();
  double shift_x[9], shift_y[9];  // the periodic shift of each image code
  for (std::uint8_t c = 0; c < 9; ++c) shift_x[c] = image_sx(c) * Lx, shift_y[c] = image_sy(c) * Ly;
  double* __restrict hist = list_.xi.data();
  std::uint8_t* __restrict touching = list_.touching.data();
  const double* __restrict r_star = list_.r_star.data();
  const double* __restrict m_star = list_.m_star.data();
  ContactTrack* tracks = list_.track.data();

  // One thread: each reaction is added to the partner's sum at once (in slot order, so in the order the
  // gather of more threads adds them); more: stored at the pair's place in the transpose.
  const bool direct = direct_reactions_;
  double* __restrict reaction = reaction_.data();
  double* __restrict share = pair_force_.data();
  const std::int32_t* __restrict transposed = list_.transposed.data();
  constexpr std::size_t stride = kFriction || kRolling ? 6 : 3;
  auto& events = thread_events_[static_cast<std::size_t>(t)];
    for (std::int32_t i = lo; i < hi; ++i) {
      const double xi_ = x[i], yi_ = y[i], zi_ = z[i], ri = rad[i];
      double fi[6] = {0, 0, 0, 0, 0, 0}, *ti = fi + 3;  // force, then torque
      for (std::int32_t s = row[i]; s < row[i + 1]; ++s) {
        const std::int32_t j = nj[s];
        const double dx = xi_ - x[j] - shift_x[image[s]], dy = yi_ - y[j] - shift_y[image[s]], dz = zi_ - z[j];
        const double rs = ri + rad[j];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 >= rs * rs) {
          if (touching[s]) {  // separation: end the spring and the event, clear the partner's stored share
            touching[s] = 0;
            if (!direct) {
              double* sj = share + stride * static_cast<std::size_t>(transposed[s]);
              for (std::size_t k = 0; k < stride; ++k) sj[k] = 0.0;
            }
            if constexpr (kFriction) {
              double* h = hist + 3 * static_cast<std::size_t>(s);
              h[0] = h[1] = h[2] = 0.0;
            }
            if constexpr (kRecord) {
              if (tracks[s].active)
                events.push_back(finish_contact(tracks[s], ContactKind::ParticleParticle, i, j, p_.klass[i],
                                                p_.klass[j], time_));
            }
          }
          continue;
        }
        touching[s] = 1;
        const double d = std::sqrt(d2), inv_d = 1.0 / d;
        const double rj = rad[j];
        ContactInput in;
        in.n[0] = dx * inv_d;
        in.n[1] = dy * inv_d;
        in.n[2] = dz * inv_d;
        in.delta = rs - d;
        in.R_star = r_star[s];
        in.m_star = m_star[s];
        in.v_rel[0] = vx[i] - vx[j];
        in.v_rel[1] = vy[i] - vy[j];
        in.v_rel[2] = vz[i] - vz[j];
        if constexpr (kFriction) {
          // minus (r_i w_i + r_j w_j) x n: the rotation part of the contact-point velocity
          const double ax = ri * wx[i] + rj * wx[j], ay = ri * wy[i] + rj * wy[j], az = ri * wz[i] + rj * wz[j];
          in.v_rel[0] -= ay * in.n[2] - az * in.n[1];
          in.v_rel[1] -= az * in.n[0] - ax * in.n[2];
          in.v_rel[2] -= ax * in.n[1] - ay * in.n[0];
        }
        if constexpr (kRolling) {
          in.w_rel[0] = wx[i] - wx[j];
          in.w_rel[1] = wy[i] - wy[j];
          in.w_rel[2] = wz[i] - wz[j];
          in.inv_I_sum = p_.inv_inertia[i] + p_.inv_inertia[j];
        }
        in.r_i = ri;
        in.r_j = rj;
        double dummy[3];
        double* h = kFriction ? hist + 3 * static_cast<std::size_t>(s) : dummy;
        ContactOutput out;
        evaluate_contact<kModel, kFriction, kRolling, kRecord>(table.pair(mat[i], mat[j]), in, dt, clip, h, out);
        for (int k = 0; k < 3; ++k) fi[k] += out.f[k];
        if constexpr (kFriction || kRolling)
          for (int k = 0; k < 3; ++k) ti[k] += out.t_i[k];
        if (direct) {
          double* rj_sum = reaction + stride * static_cast<std::size_t>(j);
          for (int k = 0; k < 3; ++k) rj_sum[k] += -out.f[k];
          if constexpr (kFriction || kRolling)
            for (int k = 0; k < 3; ++k) rj_sum[3 + k] += out.t_j[k];
        } else {
          double* sj = share + stride * static_cast<std::size_t>(transposed[s]);
          for (int k = 0; k < 3; ++k) sj[k] = -out.f[k];
          if constexpr (kFriction || kRolling)
            for (int k = 0; k < 3; ++k) sj[3 + k] = out.t_j[k];
        }
        if constexpr (kRecord) track_contact(tracks[s], time_, in.m_star, out, in.delta, dt);
      }
      set_force(i, fi);
    }
}

// Rows [lo, hi): each particle's own row sum plus the sum of its partners' reactions (ascending slot, from
// zero: added at once by one thread, gathered from the stored shares by more), then its plate and walls.
template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
MILLKIN_HOT_LOOP void Simulation::boundary_rows(int t, std::int32_t lo, std::int32_t hi) {
  const double Lx = cfg_.box.Lx, Ly = cfg_.box.Ly;
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict rad = p_.radius.data();
  const bool walls = !cfg_.box.periodic;
  auto& events = thread_events_[static_cast<std::size_t>(t)];
  const bool direct = direct_reactions_;
  double* __restrict reaction = reaction_.data();
  const double* __restrict share = pair_force_.data();
  const std::int32_t* __restrict in_start = list_.in_start.data();
  constexpr std::size_t stride = kFriction || kRolling ? 6 : 3;
    for (std::int32_t i = lo; i < hi; ++i) {
      double r[6] = {0, 0, 0, 0, 0, 0};
      if (direct) {  // taken, and cleared for the next step
        double* ri_sum = reaction + stride * static_cast<std::size_t>(i);
        for (std::size_t k = 0; k < stride; ++k) r[k] = ri_sum[k], ri_sum[k] = 0.0;
      } else {  // zero for pairs not touching: adding +0.0 to a sum started at +0.0 leaves it as it is
        const double* sh = share + stride * static_cast<std::size_t>(in_start[i]);
        const double* sh_end = share + stride * static_cast<std::size_t>(in_start[i + 1]);
        for (; sh < sh_end; sh += stride)
          for (std::size_t k = 0; k < stride; ++k) r[k] += sh[k];
      }
      double f[6] = {p_.fx[i], p_.fy[i], p_.fz[i], p_.tx[i], p_.ty[i], p_.tz[i]};
      for (std::size_t k = 0; k < stride; ++k) f[k] += r[k];
      set_force(i, f);
      const std::uint8_t touched = boundary_touch_[i];
      if (touched & ~(1u << kBallSlot)) boundary_touch_[i] = touched & static_cast<std::uint8_t>(1u << kBallSlot);
      const double ri = rad[i];
      // One fixed face: its contact if overlapping, else the end of a contact that was open.
      auto face = [&](int wall, double delta, double nx, double ny, double nz) {
        if (delta > 0.0) {
          const double nrm[3] = {nx, ny, nz};
          boundary_contact<kModel, kFriction, kRolling, kRecord>(i, wall, nrm, delta);
        } else if (touched & (1u << wall)) {
          if constexpr (kFriction) {
            double* h = boundary_spring(wall, static_cast<std::size_t>(i));
            h[0] = h[1] = h[2] = 0.0;
          }
          if constexpr (kRecord) {
            ContactTrack& tr = boundary_track(wall, static_cast<std::size_t>(i));
            if (tr.active)
              events.push_back(finish_contact(tr, wall == kPlate ? ContactKind::ParticlePlate : ContactKind::ParticleWall, i,
                                              kNotAParticle, p_.klass[i], kNotAParticle, time_));
          }
        }
      };
      if (cfg_.plate) face(kPlate, ri - z[i], 0.0, 0.0, 1.0);
      if (walls) {
        face(1, ri - x[i], 1.0, 0.0, 0.0);
        face(2, ri - (Lx - x[i]), -1.0, 0.0, 0.0);
        face(3, ri - y[i], 0.0, 1.0, 0.0);
        face(4, ri - (Ly - y[i]), 0.0, -1.0, 0.0);
      }
    }
}

// The ball: one body against the particles near it (serial; a few hundred candidates at most).
template <NormalModel kModel, bool kFriction, bool kRolling, bool kRecord>
void Simulation::ball_contacts() {
  if (!ball_.present) return;
  const double Lx = cfg_.box.Lx, Ly = cfg_.box.Ly, dt = cfg_.dt;
  const bool clip = cfg_.table.clip_normal_force();
  const ContactTable& table = cfg_.table;
  const double* x = p_.x.data();
  const double* y = p_.y.data();
  const double* z = p_.z.data();
  const double* wx = p_.wx.data();
  const double* wy = p_.wy.data();
  const double* wz = p_.wz.data();
  const double* vx = p_.vx.data();
  const double* vy = p_.vy.data();
  const double* vz = p_.vz.data();
  const double* rad = p_.radius.data();
  const std::int32_t* mat = p_.material.data();
  for (int k = 0; k < 3; ++k) ball_.f[k] = ball_.t[k] = 0.0;
  ball_contacts_ = 0;
  auto& events = thread_events_[0];
  const double rb = ball_.radius, mb = ball_.mass;
  for (std::size_t q = 0; q < ball_near_.size(); ++q) {
    const std::int32_t j = ball_near_[q];
    const double dx = x[j] - ball_.x[0] - ball_sx_[q] * Lx, dy = y[j] - ball_.x[1] - ball_sy_[q] * Ly,
                 dz = z[j] - ball_.x[2];
    const double rj = rad[j], rs = rb + rj, d2 = dx * dx + dy * dy + dz * dz;
    const auto pj = static_cast<std::size_t>(j);
    if (d2 >= rs * rs) {
      if (boundary_touch_[j] & (1u << kBallSlot)) {
        boundary_touch_[j] &= static_cast<std::uint8_t>(~(1u << kBallSlot));
        if constexpr (kFriction) {
          double* h = boundary_spring(kBallSlot, pj);
          h[0] = h[1] = h[2] = 0.0;
        }
        if constexpr (kRecord) {
          if (boundary_track(kBallSlot, pj).active)
            events.push_back(finish_contact(boundary_track(kBallSlot, pj), ContactKind::BallParticle, j, kNotAParticle,
                                            p_.klass[j], kNotAParticle, time_));
        }
      }
      continue;
    }
    ++ball_contacts_;
    boundary_touch_[j] |= static_cast<std::uint8_t>(1u << kBallSlot);
    const double d = std::sqrt(d2), inv_d = 1.0 / d;
    ContactInput in;
    in.n[0] = dx * inv_d;  // from the ball to particle j (j plays "i")
    in.n[1] = dy * inv_d;
    in.n[2] = dz * inv_d;
    in.delta = rs - d;
    in.R_star = rb * rj / rs;
    in.m_star = mb * p_.mass[j] / (mb + p_.mass[j]);
    const double ax = rj * wx[j] + rb * ball_.w[0], ay = rj * wy[j] + rb * ball_.w[1], az = rj * wz[j] + rb * ball_.w[2];
    in.v_rel[0] = vx[j] - ball_.v[0] - (ay * in.n[2] - az * in.n[1]);
    in.v_rel[1] = vy[j] - ball_.v[1] - (az * in.n[0] - ax * in.n[2]);
    in.v_rel[2] = vz[j] - ball_.v[2] - (ax * in.n[1] - ay * in.n[0]);
    in.w_rel[0] = wx[j] - ball_.w[0];
    in.w_rel[1] = wy[j] - ball_.w[1];
    in.w_rel[2] = wz[j] - ball_.w[2];
    in.inv_I_sum = p_.inv_inertia[j] + ball_.inv_inertia;
    in.r_i = rj;
    in.r_j = rb;
    double dummy[3] = {0, 0, 0};
    double* h = kFriction ? boundary_spring(kBallSlot, pj) : dummy;
    ContactOutput out;
    evaluate_contact<kModel, kFriction, kRolling, kRecord>(table.pair(mat[j], ball_.material), in, dt, clip, h, out);
    p_.fx[j] += out.f[0];
    p_.fy[j] += out.f[1];
    p_.fz[j] += out.f[2];
    p_.tx[j] += out.t_i[0];
    p_.ty[j] += out.t_i[1];
    p_.tz[j] += out.t_i[2];
    for (int k = 0; k < 3; ++k) {
      ball_.f[k] -= out.f[k];
      ball_.t[k] += out.t_j[k];
    }
    if constexpr (kRecord) track_contact(boundary_track(kBallSlot, pj), time_, in.m_star, out, in.delta, dt);
  }
  // Ball on the plate (a deep bed never lets it get there, a thin one might).
  const double delta = cfg_.plate ? rb - ball_.x[2] : -1.0;
  if (delta > 0.0) {
    ContactInput in;
    in.n[0] = in.n[1] = 0.0;
    in.n[2] = 1.0;
    in.delta = delta;
    in.R_star = rb;
    in.m_star = mb;
    const double* w = ball_.w;
    in.v_rel[0] = ball_.v[0] - rb * (w[1] * 1.0);
    in.v_rel[1] = ball_.v[1] + rb * (w[0] * 1.0);
    in.v_rel[2] = ball_.v[2];
    for (int k = 0; k < 3; ++k) in.w_rel[k] = w[k];
    in.inv_I_sum = ball_.inv_inertia;
    in.r_i = rb;
    in.r_j = 0.0;
    ContactOutput out;
    evaluate_contact<kModel, kFriction, kRolling, kRecord>(table.pair(ball_.material, cfg_.plate_material), in, dt, clip,
                                                  ball_plate_xi_, out);
    for (int k = 0; k < 3; ++k) {
      ball_.f[k] += out.f[k];
      ball_.t[k] += out.t_i[k];
    }
    if constexpr (kRecord) track_contact(ball_plate_track_, time_, mb, out, delta, dt);
  } else {
    ball_plate_xi_[0] = ball_plate_xi_[1] = ball_plate_xi_[2] = 0.0;
    if constexpr (kRecord) {
      if (ball_plate_track_.active)
        events.push_back(finish_contact(ball_plate_track_, ContactKind::BallPlate, kNotAParticle, kNotAParticle,
                                        kNotAParticle, kNotAParticle, time_));
    }
  }
}

double Simulation::particle_kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double v2 = p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i];
    const double w2 = p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i];
    e += 0.5 * p_.mass[i] * v2 + 0.5 * w2 / p_.inv_inertia[i];
  }
  return e;
}

double Simulation::ball_kinetic_energy() const {
  if (!ball_.present) return 0.0;
  double v2 = 0.0, w2 = 0.0;
  for (int k = 0; k < 3; ++k) v2 += ball_.v[k] * ball_.v[k], w2 += ball_.w[k] * ball_.w[k];
  return 0.5 * ball_.mass * v2 + 0.5 * w2 / ball_.inv_inertia;
}

std::size_t Simulation::bytes() const {
  std::size_t b = 0;
  b += 19 * p_.x.capacity() * sizeof(double) + 2 * p_.klass.capacity() * sizeof(std::int32_t);
  b += 3 * ref_x_.capacity() * sizeof(double);
  b += (pair_force_.capacity() + reaction_.capacity()) * sizeof(double);
  for (int w = 0; w < kBoundaries; ++w)
    b += boundary_xi_[static_cast<std::size_t>(w)].capacity() * sizeof(double) +
         boundary_track_[static_cast<std::size_t>(w)].capacity() * sizeof(ContactTrack);
  b += boundary_touch_.capacity();
  b += list_.bytes();
  return b;
}

std::vector<ContactEvent> Simulation::events(bool close_open) const {
  std::vector<ContactEvent> all;
  for (const auto& v : thread_events_) all.insert(all.end(), v.begin(), v.end());
  if (close_open && cfg_.record_events) {
    for (std::size_t i = 0; i + 1 < list_.row_start.size(); ++i)
      for (auto s = list_.row_start[i]; s < list_.row_start[i + 1]; ++s)
        if (list_.track[static_cast<std::size_t>(s)].active) {
          ContactTrack tr = list_.track[static_cast<std::size_t>(s)];
          const auto j = list_.j[static_cast<std::size_t>(s)];
          all.push_back(finish_contact(tr, ContactKind::ParticleParticle, static_cast<std::int32_t>(i), j,
                                       p_.klass[i], p_.klass[static_cast<std::size_t>(j)], time_));
        }
    for (std::size_t i = 0; i < p_.size(); ++i)
      for (int w = 0; w < kBoundaries; ++w) {
        if (boundary_track_[static_cast<std::size_t>(w)].empty()) continue;  // a boundary the scene does not have
        ContactTrack tr = boundary_track_[static_cast<std::size_t>(w)][i];
        if (!tr.active) continue;
        const ContactKind kind = w == kPlate ? ContactKind::ParticlePlate
                                 : w == kBallSlot ? ContactKind::BallParticle
                                                  : ContactKind::ParticleWall;
        all.push_back(finish_contact(tr, kind, static_cast<std::int32_t>(i), kNotAParticle, p_.klass[i], kNotAParticle,
                                     time_));
      }
    if (ball_plate_track_.active) {
      ContactTrack tr = ball_plate_track_;
      all.push_back(finish_contact(tr, ContactKind::BallPlate, kNotAParticle, kNotAParticle, kNotAParticle,
                                   kNotAParticle, time_));
    }
  }
  std::sort(all.begin(), all.end(), [](const ContactEvent& a, const ContactEvent& b) {
    return std::tie(a.t_first, a.kind, a.a, a.b) < std::tie(b.t_first, b.kind, b.a, b.b);
  });
  return all;
}

}  // namespace millkin::dem
