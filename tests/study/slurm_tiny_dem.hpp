#pragma once
// A tiny real dem-impact scene (a given 25-particle layer, a light ball: a fraction of a second) and the
// field-by-field record comparison, shared by the fake-sbatch and the real-Slurm tests.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"

namespace millkin::study {

namespace fs = std::filesystem;

// A given 5 x 5 layer of 2 mm particles resting on the plate, 1 mm apart (loaded, not settled: that
// would take most of the test's time).
inline fs::path write_layer(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path path = dir / "layer.txt";
  std::ofstream out(path);
  out << "# x y z radius class\n";
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) out << (i + 0.5) * 3e-3 << " " << (j + 0.5) * 3e-3 << " 0.001 0.001 0\n";
  return path;
}

// Soft particles and a light ball aimed at (x, y): about a thousand steps, a fraction of a second.
inline nlohmann::json tiny_scene(const fs::path& layer, double x, double y) {
  nlohmann::json s = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 5e7, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 2e8, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.015, 0.015], "plate_material": "steel", "cache": false},
    "ball": {"diameter": 0.006, "material": "steel", "speed": 1.0},
    "end": {"max_time": 0.004},
    "record": {"events": true, "event_table": false, "aggregates": false, "history_every": 100000}
  })");
  s["bed"]["from_file"] = layer.string();
  s["ball"]["point"] = {x, y};
  return s;
}

inline void expect_same_record(const dem::ImpactRecord& got, const dem::ImpactRecord& want) {
  EXPECT_EQ(got.particle_class, want.particle_class);
  EXPECT_EQ(got.particle_diameter, want.particle_diameter);
  EXPECT_EQ(got.particle_mass, want.particle_mass);
  EXPECT_EQ(got.class_diameter, want.class_diameter);
  EXPECT_EQ(got.ball_mass, want.ball_mass);
  EXPECT_EQ(got.ball_impact_speed, want.ball_impact_speed);
  EXPECT_EQ(got.simulated_time, want.simulated_time);
  ASSERT_EQ(got.events.size(), want.events.size());
  for (std::size_t k = 0; k < got.events.size(); ++k) {
    const auto &g = got.events[k], &w = want.events[k];
    SCOPED_TRACE("event " + std::to_string(k));
    EXPECT_EQ(g.kind, w.kind);
    EXPECT_EQ(g.a, w.a);
    EXPECT_EQ(g.b, w.b);
    EXPECT_EQ(g.class_a, w.class_a);
    EXPECT_EQ(g.class_b, w.class_b);
    // JSON keeps doubles to the last bit and both runs take the same single-threaded path: exact.
    EXPECT_EQ(g.t_first, w.t_first);
    EXPECT_EQ(g.duration, w.duration);
    EXPECT_EQ(g.v_n, w.v_n);
    EXPECT_EQ(g.m_eff, w.m_eff);
    EXPECT_EQ(g.f_n_max, w.f_n_max);
    EXPECT_EQ(g.overlap_max, w.overlap_max);
    EXPECT_EQ(g.elastic_work_max, w.elastic_work_max);
    EXPECT_EQ(g.energy_dissipated, w.energy_dissipated);
  }
}

}  // namespace millkin::study
