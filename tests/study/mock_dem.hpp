#pragma once
// A stand-in for the DEM engine in the study tests: reads the study's dem-impact scene and returns a
// random but reproducible contact log in which coarse particles are "cushioned" by fines (their energy
// falls with the fines mass fraction) and fines among coarse are stressed harder. Not physics: a known
// input to check the study's bookkeeping, statistics and order.
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"

namespace millkin::study::testing {

inline dem::ImpactRecord mock_impact(const nlohmann::json& scene) {
  std::mt19937_64 rng(scene.at("bed").at("seed").get<std::uint64_t>() ^ scene.at("ball").at("impact_seed").get<std::uint64_t>());
  const auto& classes = scene.at("classes");
  const double rho = scene.at("materials").at("particle").at("density").get<double>();
  dem::ImpactRecord r;
  double fines = 0.0;  // mass fraction of classes other than the coarsest present
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const double d = classes[c].at("diameter").get<double>();
    const double f = classes[c].at("mass_fraction").get<double>();
    if (c > 0) fines += f;
    r.class_diameter.push_back(d);
    // A mass fraction too small for one particle gets none, as in a real bed.
    const int n = static_cast<int>(std::lround(40.0 * f * std::pow(2e-3 / d, 2.0)));
    for (int k = 0; k < n; ++k) {
      r.particle_diameter.push_back(d);
      r.particle_mass.push_back(rho * M_PI * d * d * d / 6.0);
      r.particle_class.push_back(static_cast<std::int32_t>(c));
    }
  }
  std::exponential_distribution<double> unit(1.0);
  for (std::size_t p = 0; p < r.particle_class.size(); ++p) {
    const bool coarse = r.particle_class[p] == 0 && classes.size() > 1;
    const double scale = coarse ? 40.0 * (1.0 - 0.6 * fines) : 40.0 * (1.0 + 0.5 * (1.0 - fines));
    dem::ContactEvent e{};
    e.kind = dem::ContactKind::BallParticle;
    e.a = static_cast<std::int32_t>(p);
    e.b = dem::kNotAParticle;
    e.class_a = r.particle_class[p];
    e.class_b = dem::kNotAParticle;
    e.m_eff = r.particle_mass[p];
    e.v_n = std::sqrt(2.0 * (classes.size() > 1 ? scale : 40.0) * unit(rng));
    e.f_n_max = 10.0 * e.v_n;
    e.energy_dissipated = 1e-6;
    r.events.push_back(e);
  }
  r.ball_mass = 0.03;
  r.ball_impact_speed = scene.at("ball").at("speed").get<double>();
  r.simulated_time = 1e-3;
  return r;
}

}  // namespace millkin::study::testing
