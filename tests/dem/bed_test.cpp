// Bed preparation and contact detection: insertion without overlaps, the text and HDF5 formats, the bed
// cache, the size-aware neighbour list against brute force at a 10:1 size ratio, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <thread>

#include "common/hdf5_section.hpp"
#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/contact/effective_properties.hpp"
#include "dem/simulation.hpp"
#include "dem/impact.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

Scene small_scene(double fine_fraction = 0.0, double fine_diameter = 0.0002) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 1e7, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 1e7, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.016, 0.016], "height": 0.004, "seed": 11, "plate_material": "steel", "settle": {"rest_speed": 0.005}},
    "ball": {"diameter": 0.006, "material": "steel", "speed": 1.0},
    "end": {"max_time": 0.01},
    "record": {"history_every": 50}
  })");
  if (fine_fraction > 0.0) {
    j["classes"][0]["mass_fraction"] = 1.0 - fine_fraction;
    j["classes"].push_back({{"diameter", fine_diameter}, {"material", "glass"}, {"mass_fraction", fine_fraction}});
  }
  return parse_scene(j);
}

double min_image(double d, double L) { return d - L * std::round(d / L); }

TEST(Bed, RandomInsertionHasNoOverlapsAndIsDeterministic) {
  const Scene s = small_scene(0.01);
  const BedParticles a = insert_random(s), b = insert_random(s);
  const auto counts = class_counts(s);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(counts[0] + counts[1]));
  ASSERT_GT(counts[1], 100);  // the fines are many: a real 10:1 mixture
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a.z[i], a.radius[i]);
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      const double dx = min_image(a.x[i] - a.x[j], s.bed.Lx), dy = min_image(a.y[i] - a.y[j], s.bed.Ly),
                   dz = a.z[i] - a.z[j];
      ASSERT_GE(std::sqrt(dx * dx + dy * dy + dz * dz), a.radius[i] + a.radius[j]) << i << " overlaps " << j;
    }
  }
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.z, b.z);
  Scene other = s;
  other.bed.seed = 12;
  EXPECT_NE(insert_random(other).x, a.x);
}

TEST(Bed, TextFormatRoundTripsAndNamesBadLines) {
  const auto dir = std::filesystem::temp_directory_path() / "millkin_dem_text";
  std::filesystem::create_directories(dir);
  BedParticles b;
  b.x = {0.001, 0.003};
  b.y = {0.002, 0.004};
  b.z = {0.001, 0.0015};
  b.radius = {0.001, 0.0005};
  b.klass = {0, 1};
  save_bed_text((dir / "bed.txt").string(), b);
  const BedParticles r = load_bed_text((dir / "bed.txt").string(), 2);
  EXPECT_EQ(r.x, b.x);
  EXPECT_EQ(r.radius, b.radius);
  EXPECT_EQ(r.klass, b.klass);
  std::ofstream((dir / "bad.txt").string()) << "# comment\n0.1 0.1 0.1 0.001 0\n0.1 0.1 oops\n";
  try {
    load_bed_text((dir / "bad.txt").string(), 1);
    FAIL() << "bad line accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_bed_text((dir / "bed.txt").string(), 1), std::runtime_error);  // class 1 of 1 classes
}

TEST(Bed, ThreadsAskingForTheSameUncachedBedSettleItOnce) {
  // A study's replicates share packings: two workers starting them together must not settle twice.
  Scene s = small_scene();
  const auto dir = std::filesystem::temp_directory_path() / "millkin_dem_cache_race_test";
  std::filesystem::remove_all(dir);
  s.bed.cache_dir = dir.string();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  PreparedBed a, b;
  std::thread other([&] { b = prepare_bed(s, dt, {}); });
  a = prepare_bed(s, dt, {});
  other.join();
  const std::multiset<std::string> sources{a.source, b.source};
  EXPECT_EQ(sources, (std::multiset<std::string>{"cache", "prepared"}));
  EXPECT_EQ(a.bed.x, b.bed.x);
  EXPECT_EQ(a.bed.z, b.bed.z);
  std::filesystem::remove_all(dir);
}

TEST(Bed, BedsSettleAndCacheFromSeveralThreadsAtOnce) {
  // Packings settle in parallel (a study's workers, the server's jobs) and each writes and reads its own HDF5
  // file: the library must be thread-safe or its calls serialised (common/hdf5_section.hpp). Four beds of
  // four seeds, each settled, stored, read back from the cache, then saved and loaded 25 more times, all
  // threads at once; every read must give the bits that were written.
  RecordProperty("hdf5_threadsafe", hdf5_is_threadsafe() ? "yes" : "no (calls serialised)");
  const auto dir = std::filesystem::temp_directory_path() / "millkin_dem_cache_threads_test";
  std::filesystem::remove_all(dir);
  constexpr int kThreads = 4, kRoundTrips = 25;
  std::vector<std::string> failures(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      Scene s = small_scene();
      s.bed.seed = 21 + static_cast<std::uint64_t>(t);
      s.bed.cache_dir = dir.string();
      const double dt = choose_time_step(s, scene_time_step_limit(s));
      const PreparedBed settled = prepare_bed(s, dt, {});
      const PreparedBed cached = prepare_bed(s, dt, {});
      std::string& fail = failures[static_cast<std::size_t>(t)];
      if (settled.source != "prepared" || cached.source != "cache") fail += "sources " + settled.source + ", " + cached.source + "; ";
      if (cached.bed.x != settled.bed.x || cached.bed.z != settled.bed.z || cached.bed.klass != settled.bed.klass)
        fail += "the cached bed differs from the settled one; ";
      const std::string path = (dir / ("round-trip-" + std::to_string(t) + ".h5")).string();
      for (int k = 0; k < kRoundTrips && fail.empty(); ++k) {
        save_bed_hdf5(path, settled.bed, "round trip " + std::to_string(t));
        BedParticles back;
        if (!load_bed_hdf5(path, "round trip " + std::to_string(t), back) || back.x != settled.bed.x ||
            back.y != settled.bed.y || back.radius != settled.bed.radius || back.klass != settled.bed.klass)
          fail += "round trip " + std::to_string(k) + " lost the bed; ";
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(failures[static_cast<std::size_t>(t)], "") << "thread " << t;
  std::filesystem::remove_all(dir);
}

TEST(Bed, CacheStoresTheSettledBedAndReusesIt) {
  Scene s = small_scene();
  const auto dir = std::filesystem::temp_directory_path() / "millkin_dem_cache_test";
  std::filesystem::remove_all(dir);
  s.bed.cache_dir = dir.string();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const PreparedBed first = prepare_bed(s, dt, {});
  EXPECT_EQ(first.source, "prepared");
  EXPECT_TRUE(first.at_rest);
  EXPECT_TRUE(std::filesystem::exists(first.path));
  const PreparedBed second = prepare_bed(s, dt, {});
  EXPECT_EQ(second.source, "cache");
  EXPECT_EQ(second.bed.x, first.bed.x);
  EXPECT_EQ(second.bed.z, first.bed.z);
  EXPECT_EQ(second.bed.klass, first.bed.klass);
  // Another impact speed shares the bed; another seed does not.
  Scene faster = s;
  faster.ball.speed = 3.0;
  EXPECT_EQ(bed_hash(faster, dt), first.hash);
  Scene reseeded = s;
  reseeded.bed.seed = 99;
  EXPECT_NE(bed_hash(reseeded, dt), first.hash);
  // A file whose stored definition differs is not taken for this bed.
  BedParticles loaded;
  EXPECT_FALSE(load_bed_hdf5(first.path, bed_definition(reseeded, dt), loaded));
  // Settled: the bed is lower than the loose insertion and nothing is below the plate.
  EXPECT_LT(first.bed.top(), insert_random(s).top());
  for (std::size_t i = 0; i < first.bed.size(); ++i) EXPECT_GT(first.bed.z[i], 0.9 * first.bed.radius[i]);
}

// Hertz overlap of a particle on the plate carrying the bed's weight shared evenly by the plate contacts:
// the overlap scale gravity gives at the scene's stiffness. delta = (3 F / (4 E* sqrt(R)))^(2/3) (Hertz).
double gravity_overlap(const Scene& s, const BedParticles& bed, std::size_t plate_contacts) {
  const auto& p = s.materials[static_cast<std::size_t>(s.classes[0].material)].props;
  const auto& plate = s.materials[static_cast<std::size_t>(s.bed.plate_material)].props;
  double weight = 0.0;
  for (std::size_t i = 0; i < bed.size(); ++i) weight += p.rho * 4.0 / 3.0 * std::numbers::pi * std::pow(bed.radius[i], 3) * 9.81;
  const double F = weight / static_cast<double>(std::max<std::size_t>(1, plate_contacts));
  const double E_star = effective_modulus(p.E, p.nu, plate.E, plate.nu);
  return std::pow(3.0 * F / (4.0 * E_star * std::sqrt(0.5 * s.classes[0].diameter)), 2.0 / 3.0);
}

Scene soft_settling_scene() {
  Scene s = small_scene();
  s.bed.cache = false;
  s.bed.settle.stiffness_scale = 0.1;
  return s;
}

// As an impact sees a stored bed: its positions at the scene's E, from rest, springs from zero. After 2000
// steps (~40 contact oscillations) it must still be still: rms below rest_speed, no particle faster than
// 10 rest_speed (a relaxed bed that kept soft overlaps would spring apart at ~0.1 m/s).
void expect_stays_at_rest(const Scene& s, const BedParticles& bed, double dt) {
  Simulation sim(make_simulation_config(s, dt, false), make_particles(s, bed), Ball{});
  sim.run(2000);
  double mass = 0.0, v_max = 0.0;
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    mass += p.mass[i], v_max = std::max(v_max, std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]));
  EXPECT_LT(std::sqrt(2.0 * sim.particle_kinetic_energy() / mass), s.bed.settle.rest_speed);
  EXPECT_LT(v_max, 10.0 * s.bed.settle.rest_speed);
}

TEST(SettledBed, SoftenedSettlingEndsAtRestAndWithinGravityOverlapAtTheScenesStiffness) {
  const Scene s = soft_settling_scene();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const SettleResult r = settle_bed(s, insert_random(s), dt, {});
  ASSERT_TRUE(r.at_rest);
  EXPECT_GT(r.soft_time, 0.0);
  EXPECT_GT(r.simulated_time, r.soft_time) << "a relaxation at the scene's E follows the softened phase";
  EXPECT_LT(r.rms_speed, s.bed.settle.rest_speed);
  expect_stays_at_rest(s, r.bed, dt);
  // Overlaps: what the scene's E gives under gravity, not the softened phase's (4.6 x larger at E x 0.1).
  const PackingStatistics stats = packing_statistics(s, r.bed);
  const double delta_g = gravity_overlap(s, r.bed, stats.plate_contacts);
  EXPECT_LT(stats.max_overlap, 3.0 * delta_g) << "max overlap " << stats.max_overlap << " m, gravity " << delta_g;
  // The bound can tell: the same bed settled at E x 0.1 without the relaxation exceeds it.
  Scene soft_only = s;
  for (auto& m : soft_only.materials) m.props.E *= 0.1;
  soft_only.bed.settle.stiffness_scale = 1.0;
  const SettleResult unrelaxed =
      settle_bed(soft_only, insert_random(soft_only), choose_time_step(soft_only, scene_time_step_limit(soft_only)), {});
  EXPECT_GT(packing_statistics(s, unrelaxed.bed).max_overlap, 3.0 * delta_g);
}

// The settling steps (issue 12 §3): the impact's dt carried to the fall speed from the loose bed's top. Hertz
// contact time t_c ∝ v^(−1/5) E*^(−2/5), so where the contact limit governs, relax/dt = (v_ball / v_fall)^(1/5) and
// softened/relax = scale^(−2/5) exactly (softening scales every E, the ball's and the plate's too); a bed whose
// fall is faster than the ball settles at a shorter step.
TEST(SettledBed, SettlesAtTheContactLimitOfItsFallSpeed) {
  Scene s = soft_settling_scene();
  s.ball.speed = 3.0;
  const TimeStepLimit L = scene_time_step_limit(s);
  ASSERT_EQ(L.governed_by, "contact");
  const double dt = 0.8 * L.limit, top = 0.012;
  const SettleTimeSteps st = settle_time_steps(s, dt, top);
  const double v_fall = std::sqrt(2.0 * 9.81 * top);
  EXPECT_NEAR(st.fall_speed, v_fall, 1e-12);
  ASSERT_EQ(time_step_limit_at_speed(s, v_fall).governed_by, "contact");
  EXPECT_NEAR(st.relax / dt, std::pow(3.0 / v_fall, 0.2), 1e-12);
  EXPECT_NEAR(st.softened / st.relax, std::pow(0.1, -0.4), 1e-12);
  EXPECT_NEAR(settle_time_steps(s, dt, 1.0).relax / dt, std::pow(3.0 / std::sqrt(2.0 * 9.81), 0.2), 1e-12)
      << "a fall faster than the ball: a shorter step";
  // Without softening both phases are one.
  s.bed.settle.stiffness_scale = 1.0;
  EXPECT_EQ(settle_time_steps(s, dt, top).softened, settle_time_steps(s, dt, top).relax);
  // A top below one diameter (a monolayer) is taken as one diameter.
  const double v_min = std::sqrt(2.0 * 9.81 * s.min_diameter());
  EXPECT_NEAR(settle_time_steps(s, dt, 1e-6).relax, 0.8 * time_step_limit_at_speed(s, v_min).limit, 1e-18);
}

// settle.contact_fraction_scale multiplies the contact limit of both phases; the Rayleigh limit (0.2 t_R of the
// smallest particle at each phase's E, t_R ∝ E^(-1/2)) still caps them, at the same fraction of the limit as dt.
TEST(SettledBed, ContactFractionScaleLengthensBothPhasesUpToTheRayleighLimit) {
  Scene s = soft_settling_scene();
  s.ball.speed = 3.0;
  const double dt = 0.8 * scene_time_step_limit(s).limit, top = 0.012;
  const SettleTimeSteps base = settle_time_steps(s, dt, top);
  const double v_fall = std::sqrt(2.0 * 9.81 * top);
  ASSERT_EQ(time_step_limit_at_speed(s, v_fall).governed_by, "contact");
  const auto& glass = s.materials[static_cast<std::size_t>(s.classes[0].material)].props;
  const double r_min = 0.5 * s.classes[0].diameter * (1.0 - s.classes[0].spread);
  const double rayleigh = 0.8 * 0.2 * rayleigh_time(r_min, glass);
  const double rayleigh_soft = rayleigh / std::sqrt(s.bed.settle.stiffness_scale);
  for (const double scale : {0.5, 1.5, 2.5, 10.0}) {
    Scene scaled = s;
    scaled.bed.settle.contact_fraction_scale = scale;
    const SettleTimeSteps st = settle_time_steps(scaled, dt, top);
    EXPECT_NEAR(st.relax, std::min(scale * base.relax, rayleigh), 1e-12 * base.relax) << scale;
    EXPECT_NEAR(st.softened, std::min(scale * base.softened, rayleigh_soft), 1e-12 * base.softened) << scale;
  }
  Scene capped = s;
  capped.bed.settle.contact_fraction_scale = 10.0;
  ASSERT_LT(settle_time_steps(capped, dt, top).relax, 10.0 * base.relax) << "the Rayleigh limit must be reached here";
}

// Settling at 2.5 x the contact fraction (the standard preset's) ends at rest in fewer steps, and the bed it
// leaves stays at rest at the impact's own, shorter step; its packing is the default's within the seed scatter
// of this bed (height ±0.05 mm, solid fraction ±0.01: docs/dem.md "Bed preparation cost").
TEST(SettledBed, LongerSettlingStepsEndAtRestInAPackingThatStaysAtRest) {
  Scene s = soft_settling_scene();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const BedParticles loose = insert_random(s);
  const SettleResult base = settle_bed(s, loose, dt, {});
  Scene longer = s;
  longer.bed.settle.contact_fraction_scale = 2.5;
  const SettleResult r = settle_bed(longer, loose, dt, {});
  ASSERT_TRUE(base.at_rest);
  ASSERT_TRUE(r.at_rest);
  EXPECT_LT(r.steps, base.steps / 2) << r.steps << " against " << base.steps;
  expect_stays_at_rest(s, r.bed, dt);
  const PackingStatistics a = packing_statistics(s, base.bed), b = packing_statistics(s, r.bed);
  EXPECT_NEAR(b.height, a.height, 0.1e-3);
  EXPECT_NEAR(b.solid_fraction, a.solid_fraction, 0.02);
  EXPECT_LT(b.max_overlap, 3.0 * gravity_overlap(s, r.bed, b.plate_contacts));
}

TEST(SettledBed, SoftenedSettlingIsDeterministicPerSeed) {
  Scene s = soft_settling_scene();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const SettleResult a = settle_bed(s, insert_random(s), dt, {}), b = settle_bed(s, insert_random(s), dt, {});
  EXPECT_EQ(a.bed.x, b.bed.x);
  EXPECT_EQ(a.bed.z, b.bed.z);
  EXPECT_EQ(a.steps, b.steps);
  s.bed.seed = 12;
  EXPECT_NE(settle_bed(s, insert_random(s), dt, {}).bed.z, a.bed.z);
}

TEST(Bed, HashCoversEverySettingThatChangesThePacking) {
  const Scene s = small_scene();
  const double dt = 1e-5;
  const std::string base = bed_hash(s, dt);
  Scene denser = s, softer = s, faster_rest = s, longer_steps = s;
  denser.bed.settle.insertion_solid_fraction = 0.3;
  softer.bed.settle.stiffness_scale = 0.5;
  faster_rest.bed.settle.rest_speed = 0.01;
  longer_steps.bed.settle.contact_fraction_scale = 2.5;
  for (const Scene* o : {&denser, &softer, &faster_rest, &longer_steps}) EXPECT_NE(bed_hash(*o, dt), base);
  EXPECT_NE(bed_hash(denser, dt), bed_hash(softer, dt));
}

TEST(Bed, SettleOptionsOutOfRangeNameTheFieldAndLimit) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 1e7, "poisson_ratio": 0.2, "density": 2500}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.016, 0.016], "height": 0.004, "plate_material": "glass",
            "settle": {"stiffness_scale": 0, "insertion_solid_fraction": 0.5, "contact_fraction_scale": 11}},
    "ball": {"diameter": 0.006, "material": "glass", "speed": 1.0}
  })");
  try {
    parse_scene(j);
    FAIL() << "accepted";
  } catch (const ValidationError& e) {
    std::set<std::string> pointers;
    for (const auto& f : e.errors()) pointers.insert(f.pointer + " " + f.reason);
    const std::string all = [&] { std::string a; for (const auto& p : pointers) a += p + "\n"; return a; }();
    EXPECT_NE(all.find("/bed/settle/stiffness_scale must be in [0.0001, 1], got 0"), std::string::npos) << all;
    EXPECT_NE(all.find("/bed/settle/insertion_solid_fraction must be in [0.01, 0.35], got 0.5"), std::string::npos) << all;
    EXPECT_NE(all.find("/bed/settle/contact_fraction_scale must be in (0, 10], got 11"), std::string::npos) << all;
  }
}

std::set<std::pair<int, int>> brute_force_pairs(const Particles& p, const Box& box, double skin) {
  std::set<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      if (box.periodic) dx = min_image(dx, box.Lx), dy = min_image(dy, box.Ly);
      const double dz = p.z[i] - p.z[j], cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) pairs.insert({static_cast<int>(i), static_cast<int>(j)});
    }
  return pairs;
}

TEST(NeighborList, SizeRatio10FindsExactlyTheBruteForcePairs) {
  for (const bool periodic : {true, false}) {
    Scene s = small_scene(0.01, 0.0002);  // 2 mm and 0.2 mm: 10:1
    s.bed.periodic = periodic;
    const BedParticles bed = insert_random(s);
    Particles p = make_particles(s, bed);
    // Push them together so that many pairs are within the skin.
    for (std::size_t i = 0; i < p.size(); ++i) p.z[i] *= 0.5;
    const Box box{s.bed.Lx, s.bed.Ly, periodic};
    const RadiusLevels levels = RadiusLevels::from_radii(p.radius);
    ASSERT_EQ(levels.r_max.size(), 2u);
    const double skin = 0.0001;
    NeighborList list;
    list.build(p, box, levels, skin, true, false, false, 1);
    std::set<std::pair<int, int>> found;
    for (std::size_t i = 0; i + 1 < list.row_start.size(); ++i)
      for (auto k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
        const int a = static_cast<int>(i), b = list.j[static_cast<std::size_t>(k)];
        EXPECT_TRUE(found.insert({std::min(a, b), std::max(a, b)}).second) << "pair listed twice";
      }
    const auto expected = brute_force_pairs(p, box, skin);
    EXPECT_GT(expected.size(), 100u);
    EXPECT_EQ(found, expected) << (periodic ? "periodic" : "walls");
    // The same with two threads.
    NeighborList list2;
    list2.build(p, box, levels, skin, true, false, true, 2);
    EXPECT_EQ(list2.j, list.j);
  }
}

TEST(Determinism, SameSeedSameImpactBitForBit) {
  Scene s = small_scene();
  s.bed.cache = false;
  const auto a = run_impact(s), b = run_impact(s);
  ASSERT_GT(a.record.events.size(), 10u);
  ASSERT_EQ(a.record.events.size(), b.record.events.size());
  for (std::size_t k = 0; k < a.record.events.size(); ++k) {
    EXPECT_EQ(a.record.events[k].t_first, b.record.events[k].t_first);
    EXPECT_EQ(a.record.events[k].f_n_max, b.record.events[k].f_n_max);
  }
  EXPECT_EQ(a.history.ke, b.history.ke);
  EXPECT_EQ(a.history.ball_z, b.history.ball_z);
}

TEST(Determinism, TwoThreadsGiveTheSameBitsEveryRun) {
  Scene s = small_scene(0.05, 0.0005);
  const BedParticles bed = insert_random(s);
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  auto run = [&](int threads) {
    SimulationConfig c = make_simulation_config(s, dt, true);
    c.threads = threads;
    Simulation sim(c, make_particles(s, bed), place_ball(s, bed));
    sim.run(1000);
    return std::make_pair(sim.particles().x, sim.events(true).size());
  };
  const auto a = run(2), b = run(2);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  const auto one = run(1);
  for (std::size_t i = 0; i < one.first.size(); ++i) EXPECT_NEAR(one.first[i], a.first[i], 1e-3);
}

}  // namespace
}  // namespace millkin::dem

namespace millkin::dem {
namespace {

// Issue 11, finding 4: a cancel is honoured while a bed is being made, not only between impacts.
TEST(BedCancel, InsertionAndSettlingStopAtACancel) {
  const Scene s = soft_settling_scene();
  std::atomic<bool> cancel{true};
  const JobContext cancelled({}, &cancel);
  Scene many = s;
  many.classes[0].diameter *= 0.25;  // ~64x the particles: thousands of placements
  EXPECT_THROW(insert_random(many, cancelled), Cancelled);
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  EXPECT_THROW(settle_bed(s, insert_random(s), dt, cancelled), Cancelled);
  // Without a cancel the same calls finish (the check is not what makes them throw).
  EXPECT_NO_THROW(insert_random(many));
}

}  // namespace
}  // namespace millkin::dem
