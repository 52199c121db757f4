// dem-bench: the DEM engine's own benchmarks (not in CI).
//   dem-bench scaling [MAX_PARTICLES] [events-off]   particle-steps/s from 1k to 200k particles, 1 and 2 threads
//   dem-bench tile K [REPS] [events-off]            one scaling row (K x K tiles), each repeat's wall s on a line:
//                                       for A/B runs of two builds, alternated by bench/dem/ab.sh
//   dem-bench accuracy [soft-only]      E softening x time-step fraction -> runtime, collisions, spectra
//                                       (soft-only: E/10 .. E/1000, skipping the slow real-E rows)
// A periodic settled bed tiles seamlessly, so the large beds of the scaling run are copies of one settled
// ~1k-particle tile (settling 200k particles would cost more than the benchmark itself).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dem/bed.hpp"
#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

using namespace millkin::dem;

namespace {

Scene base_scene(double E_glass, double fine_fraction) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 7e10, "poisson_ratio": 0.22, "density": 2500},
                  "steel": {"youngs_modulus": 2.1e11, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.6, "friction": 0.4},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.032, 0.032], "height": 0.006, "seed": 3, "plate_material": "steel", "cache_dir": "bench/out/dem/beds",
            "settle": {"rest_speed": 0.002}},
    "ball": {"diameter": 0.02, "material": "steel", "speed": 2.0},
    "end": {"max_time": 0.01},
    "record": {"history_every": 1000, "event_table": false}
  })");
  j["materials"]["glass"]["youngs_modulus"] = E_glass;
  j["materials"]["steel"]["youngs_modulus"] = E_glass * 3.0;
  if (fine_fraction > 0.0) {
    j["classes"][0]["mass_fraction"] = 1.0 - fine_fraction;
    j["classes"].push_back({{"diameter", 0.001}, {"material", "glass"}, {"mass_fraction", fine_fraction}});
  }
  return parse_scene(j);
}

BedParticles tile(const BedParticles& b, double Lx, double Ly, int k) {
  BedParticles t;
  for (int a = 0; a < k; ++a)
    for (int c = 0; c < k; ++c)
      for (std::size_t i = 0; i < b.size(); ++i) {
        t.x.push_back(b.x[i] + a * Lx);
        t.y.push_back(b.y[i] + c * Ly);
        t.z.push_back(b.z[i]);
        t.radius.push_back(b.radius[i]);
        t.klass.push_back(b.klass[i]);
      }
  return t;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int scaling(std::size_t max_particles, bool events) {
  Scene s = base_scene(5e8, 0.0);  // softened glass, as the peers' comparison scene
  s.record.events = s.record.aggregates = events;
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const PreparedBed tile_bed = prepare_bed(s, dt, {});
  std::printf("# scaling: tile of %zu particles (%s), Hertz-Mindlin with friction, ball 20 mm at 2 m/s, dt %.3g s, "
              "300 steps from first touch, events %s; median of 3\n",
              tile_bed.bed.size(), tile_bed.source.c_str(), dt, events ? "on" : "off");
  std::printf("| particles | threads | wall s | particle-steps/s | cost per particle-step vs best (1 thread) |\n");
  std::printf("|---:|---:|---:|---:|---:|\n");
  struct Row {
    std::size_t n;
    int threads;
    double wall, rate;
  };
  std::vector<Row> rows;
  double best = 0.0;
  const int max_threads = omp_get_max_threads();
  for (const int k : {1, 2, 4, 8, 12, 15}) {  // 880 ... 198,000 particles
    const BedParticles bed = tile(tile_bed.bed, s.bed.Lx, s.bed.Ly, k);
    if (bed.size() > max_particles) break;
    Scene sk = s;
    sk.bed.Lx *= k;
    sk.bed.Ly *= k;
    sk.end.max_steps = 300;
    sk.ball.gap = 0.0;  // touching at the start: every step is an impact step
    for (int threads = 1; threads <= std::min(2, max_threads); ++threads) {
      omp_set_num_threads(threads);
      std::vector<double> walls;
      for (int rep = 0; rep < 3; ++rep) walls.push_back(run_impact(sk, bed, dt).performance.wall_s);
      const double w = median(walls);
      const double rate = static_cast<double>(bed.size()) * 300.0 / w;
      if (threads == 1) best = std::max(best, rate);
      rows.push_back({bed.size(), threads, w, rate});
    }
  }
  for (const auto& r : rows)
    if (r.threads == 1)
      std::printf("| %zu | 1 | %.3f | %.3g | %.2f |\n", r.n, r.wall, r.rate, best / r.rate);
    else
      std::printf("| %zu | %d | %.3f | %.3g | |\n", r.n, r.threads, r.wall, r.rate);
  std::printf("\nspeed-up on 2 threads:");
  for (std::size_t i = 0; i + 1 < rows.size(); ++i)
    if (rows[i].threads == 1 && rows[i + 1].threads == 2 && rows[i + 1].n == rows[i].n)
      std::printf(" %zu: %.2fx;", rows[i].n, rows[i + 1].rate / rows[i].rate);
  std::printf("\n");
  omp_set_num_threads(max_threads);
  return 0;
}

// One row of the scaling run, every repeat printed (no median): the unit an A/B comparison alternates.
int one_tile(int k, int reps, bool events) {
  Scene s = base_scene(5e8, 0.0);
  s.record.events = s.record.aggregates = events;
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const BedParticles bed = tile(prepare_bed(s, dt, {}).bed, s.bed.Lx, s.bed.Ly, k);
  s.bed.Lx *= k;
  s.bed.Ly *= k;
  s.end.max_steps = 300;
  s.ball.gap = 0.0;
  for (int rep = 0; rep < reps; ++rep)
    std::printf("%zu %d %.4f\n", bed.size(), omp_get_max_threads(), run_impact(s, bed, dt).performance.wall_s);
  return 0;
}

int accuracy(bool with_real_E) {
  // One binary bed (2 mm + 1 mm, 30% fines by mass), settled at rest at each softening's own stiffness
  // (softened settling + relaxation, dem/bed.hpp) and shared by that softening's time steps, so a stiff row
  // does not start from the larger overlaps of a softer bed.
  const double E_real = 7e10;
  auto bed_scene = [&](double E) {
    Scene b = base_scene(E, 0.3);
    b.bed.Lx = b.bed.Ly = 0.025;
    b.bed.height = 0.004;
    return b;
  };
  std::printf("# accuracy: binary bed (2 mm + 1 mm, 30%% fines, 25 x 25 mm, 4 mm high), ball 20 mm steel at 2 m/s, until "
              "the ball has rebounded and the bed is at rest (max 4 ms); 1 thread; each E settles its own bed\n");
  std::printf("| E glass | dt / t_R | dt s | steps | wall s | ball-particle | coarse p-p | fine p-p | coarse sum W J/kg | "
              "fine sum W J/kg | fine collisions W > 0.1 J/kg | rebound vz m/s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  omp_set_num_threads(1);
  for (const double soft : {1.0, 10.0, 100.0, 1000.0}) {
    if (soft == 1.0 && !with_real_E) continue;
    const Scene settle_scene = bed_scene(E_real / soft);
    const PreparedBed bed = prepare_bed(settle_scene, choose_time_step(settle_scene, scene_time_step_limit(settle_scene)), {});
    for (const double frac : {0.05, 0.1, 0.2, 0.4}) {
      Scene s = bed_scene(E_real / soft);
      s.end.max_time = 0.004;
      s.time_step.rayleigh_fraction = frac;
      s.time_step.contact_fraction = 1.0;  // the Rayleigh fraction is the variable here
      const TimeStepLimit L = scene_time_step_limit(s);
      s.time_step.dt = frac * L.rayleigh_time;
      s.time_step.check = false;
      const ImpactResult r = run_impact(s, bed.bed, s.time_step.dt);
      const Aggregates& a = *r.aggregates;
      double fine_hi = 0.0;
      const auto& h = a.classes[1].impact_energy;
      const auto edges = h.edges();
      for (std::size_t k = 0; k < h.counts.size(); ++k)
        if (edges[k] >= 0.1) fine_hi += h.counts[k];
      fine_hi += h.overflow;
      std::printf("| E/%g | %.2f | %.3g | %lld | %.2f | %lld | %lld | %lld | %.4g | %.4g | %.0f | %.3f |\n", soft, frac,
                  s.time_step.dt, static_cast<long long>(r.performance.steps), r.performance.wall_s,
                  static_cast<long long>(a.by_kind[0]), static_cast<long long>(a.pair_counts[0]),
                  static_cast<long long>(a.pair_counts[3]), a.classes[0].impact_energy_sum, a.classes[1].impact_energy_sum,
                  fine_hi, r.ball_final_velocity[2]);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "scaling")
    return scaling(argc > 2 ? std::stoul(argv[2]) : 200000, !(argc > 3 && std::string(argv[3]) == "events-off"));
  if (mode == "tile" && argc > 2)
    return one_tile(std::stoi(argv[2]), argc > 3 ? std::stoi(argv[3]) : 1, !(argc > 4 && std::string(argv[4]) == "events-off"));
  if (mode == "accuracy") return accuracy(!(argc > 2 && std::string(argv[2]) == "soft-only"));
  std::fprintf(stderr, "usage: dem-bench scaling [MAX_PARTICLES] [events-off] | tile K [REPS] [events-off] | accuracy [soft-only]\n");
  return 2;
}
