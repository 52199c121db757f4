#pragma once
// Per-class aggregates of an impact's contact events (method.md §3.4): collision counts by kind and class
// pair, spectra of mass-specific impact energy W = 1/2 m* v_n^2 / m_p, normal-force distributions,
// energy dissipated and the energy rate.
#include <array>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"

namespace millkin::dem {

// Histogram on fixed logarithmic bins [lo, hi) so spectra of different runs compare bin by bin.
struct LogHistogram {
  double lo = 1e-8, hi = 1e4;
  int bins_per_decade = 5;
  std::vector<double> counts;
  double underflow = 0.0, overflow = 0.0;

  LogHistogram() = default;
  LogHistogram(double lo_, double hi_, int per_decade);
  void add(double value, double weight = 1.0);
  std::vector<double> edges() const;
  double total() const;
};

// W = 1/2 m* v_n^2 / m_p  (method.md §4.1, the default collision energy of particle p)
inline double mass_specific_impact_energy(double m_star, double v_n, double m_p) { return 0.5 * m_star * v_n * v_n / m_p; }

struct ClassAggregate {
  std::array<std::int64_t, 5> collisions_by_kind{};  // events involving a particle of this class
  LogHistogram impact_energy;                        // J/kg
  LogHistogram normal_force;                         // N
  double impact_energy_sum = 0.0;                    // J/kg, sum over the class's collisions
  double energy_dissipated = 0.0;                    // J (a particle-particle event counts half to each side)
};

struct Aggregates {
  std::vector<ClassAggregate> classes;
  std::vector<std::int64_t> pair_counts;             // n x n particle-particle collisions by class pair
  std::array<std::int64_t, 5> by_kind{};
  double energy_dissipated = 0.0;                    // J
  double energy_rate = 0.0;                          // W: dissipated energy per simulated time
  double simulated_time = 0.0;
};

Aggregates aggregate_events(const ImpactRecord& record, int bins_per_decade);
nlohmann::json to_json(const Aggregates& a);

}  // namespace millkin::dem
