#pragma once
// Per-class aggregates of an impact's contact events (method.md §3.4): collision counts by kind and class
// pair, spectra of the mass-specific impact energy each particle was given, normal-force distributions,
// energy dissipated and the energy rate.
//
// The energy spectra use the job's energy accounting (method.md §4.1, breakage/collision_energy.hpp), the
// same W the breakage rate uses: a particle p of a collision c is binned at W_{c,p} = share_p · E_c / m_p,
// so each collision's energy is counted once (two equal spheres head-on at v: each v²/8, not v²/4).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "breakage/collision_energy.hpp"
#include "dem/contact_event.hpp"

namespace millkin::dem {

// Histogram on fixed logarithmic bins [lo, hi) so spectra of different runs compare bin by bin; values
// below lo (a contact that already touched when the ball arrived starts at v_n ≈ 0: W ≈ 0 under
// normal_kinetic) and at or above hi are counted apart.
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

// The fixed ranges of the spectra (any bins_per_decade): W in J/kg, maximum normal force in N.
inline constexpr double kImpactEnergyLow = 1e-8, kImpactEnergyHigh = 1e4;
inline constexpr double kNormalForceLow = 1e-6, kNormalForceHigh = 1e6;

struct ClassAggregate {
  std::array<std::int64_t, 5> collisions_by_kind{};  // events involving a particle of this class
  std::int64_t stressings = 0;                       // particle sides: a pair of two class-i particles counts 2
  LogHistogram impact_energy;                        // J/kg, W_{c,p} of each stressing
  LogHistogram normal_force;                         // N, maximum normal force of each stressing
  double impact_energy_sum = 0.0;                    // J/kg, Σ W_{c,p} over the class's stressings
  double energy_dissipated = 0.0;                    // J (a particle-particle event counts half to each side)
};

struct Aggregates {
  breakage::EnergyAccounting accounting;             // what W of the energy spectra is
  std::vector<ClassAggregate> classes;
  std::vector<std::int64_t> pair_counts;             // n x n particle-particle collisions by class pair
  std::array<std::int64_t, 5> by_kind{};
  double energy_dissipated = 0.0;                    // J
  double energy_rate = 0.0;                          // W: dissipated energy per simulated time
  double simulated_time = 0.0;
};

// Every event counts (whatever contacts the breakage rate selects). Throws std::invalid_argument if the
// record carries no compliances (breakage::event_compliances).
Aggregates aggregate_events(const ImpactRecord& record, int bins_per_decade, const breakage::EnergyAccounting& accounting);
nlohmann::json to_json(const Aggregates& a);

// What the energy spectra bin, in words, for result descriptions: "W = share_p E_c / m_p (E_c normal_kinetic,
// shared by compliance)".
std::string impact_energy_quantity(const breakage::EnergyAccounting& accounting);

}  // namespace millkin::dem
