#pragma once
// What one bed's impacts looked like (method.md §3.4, the paper's analyses), averaged over replicates:
// impact energy (and its rate) by class, collision counts by kind and class pair, the spectra of
// mass-specific impact energy and the normal-force distributions by class, dissipated energy by kind.
//
// The spectra are those of dem/aggregates.hpp (fixed log bins, W under the study's energy accounting, so
// a particle's binned W is its share of the collision energy over its mass), as mean counts per impact
// with their standard error over packings: impacts on one packing are not independent (ClassRateStats).
#include <map>
#include <string>
#include <vector>

#include "breakage/impact_breakage_rate.hpp"
#include "breakage/mechanistic_effectiveness.hpp"
#include "breakage/replicate_statistics.hpp"
#include "dem/aggregates.hpp"
#include "dem/contact_event.hpp"

namespace millkin::study {

// The spectra's bins: dem/aggregates.hpp's fixed ranges at this many bins per decade (48 energy bins from
// 1e-8 J/kg, 48 force bins from 1e-6 N), the same for every bed and study.
inline constexpr int kSpectrumBinsPerDecade = 4;

// Per class and bin: stressings of a particle of the class per impact, mean ± SE over packings; and the
// stressings outside the bins (below the first edge, at or above the last), the same way.
struct ClassSpectrum {
  std::vector<breakage::Estimate> counts;  // per bin
  breakage::Estimate below, above;
};

// What BedAnalysis keeps of one impact: per class its energy and binned spectra, the collisions and the
// dissipated energy by kind, none of the events. A sweep reduces each record to this as soon as it is
// simulated (a paper-scale impact's events are ~100 MB, its digest a few kB).
struct ImpactDigest {
  breakage::EnergyAccounting accounting;  // of the breakage evaluation; the spectra bin the same W
  std::vector<double> energy;             // J per class, from the breakage evaluation
  std::vector<int> particles;             // per class
  std::vector<double> class_mass;         // kg of each class in the bed
  double simulated_time = 0.0;
  std::map<std::string, double> collisions;  // events by collision_label
  std::map<std::string, double> dissipated;  // J by contact kind
  double dissipated_total = 0.0, ball_energy = 0.0;
  // [class * bins + bin], [class * 2 + (0 below, 1 above)], [class], as BedAnalysis groups them.
  std::vector<double> energy_counts, force_counts, energy_outside, force_outside, stressings, energy_sums;
};

// One impact's digest: its record, the breakage evaluation of it and the accounting that evaluation used.
ImpactDigest digest_impact(const dem::ImpactRecord& record, const breakage::ImpactBreakage& breakage,
                           const breakage::EnergyAccounting& accounting);

class BedAnalysis {
 public:
  explicit BedAnalysis(std::size_t classes);
  // One impact on packing `packing`. Throws if its class count or energy accounting differs from the others'.
  void add(std::size_t packing, const ImpactDigest& impact);

  std::size_t replicates() const { return replicates_; }
  std::size_t packings() const { return stressings_.packings(); }
  // Per class, per impact: energy delivered (J), its mass-specific value (J/kg of the class in the bed)
  // and its rate over the simulated time (W).
  const std::vector<breakage::RunningStats>& energy() const { return energy_; }
  const std::vector<breakage::RunningStats>& specific_energy() const { return specific_energy_; }
  const std::vector<breakage::RunningStats>& energy_rate() const { return energy_rate_; }
  // Mean number of events per impact by label: "ball-c0", "c0-c1", "c1-plate", "c0-wall", "ball-plate".
  std::map<std::string, double> collisions_per_impact() const;
  // Mean energy dissipated per impact by contact kind (J), and its total relative to the ball's kinetic energy.
  std::map<std::string, double> dissipated_per_impact() const;
  double dissipated_fraction_of_ball_energy() const;

  // The spectra, per class. Their bin edges: impact_energy_edges() (J/kg),
  // normal_force_edges() (N).
  std::vector<ClassSpectrum> impact_energy_spectra() const { return spectra(energy_counts_, energy_outside_, impact_energy_bins()); }
  std::vector<ClassSpectrum> normal_force_spectra() const { return spectra(force_counts_, force_outside_, normal_force_bins()); }
  // Per class: stressings per impact and Σ W over them per impact (J/kg), mean ± SE over packings.
  std::vector<breakage::Estimate> stressings_per_impact() const { return stressings_.estimates(); }
  std::vector<breakage::Estimate> impact_energy_sum_per_impact() const { return energy_sums_.estimates(); }
  const breakage::EnergyAccounting& accounting() const { return accounting_; }
  static std::vector<double> impact_energy_edges();
  static std::vector<double> normal_force_edges();
  static std::size_t impact_energy_bins();
  static std::size_t normal_force_bins();

 private:
  std::vector<ClassSpectrum> spectra(const breakage::ClassRateStats& counts, const breakage::ClassRateStats& outside,
                                     std::size_t bins) const;

  std::size_t classes_;
  std::size_t replicates_ = 0;
  std::vector<breakage::RunningStats> energy_, specific_energy_, energy_rate_;
  std::map<std::string, double> collisions_, dissipated_;
  double ball_energy_ = 0.0, dissipated_total_ = 0.0;
  // Grouped by packing: [class * bins + bin], [class * 2 + (0 below, 1 above)], [class].
  breakage::ClassRateStats energy_counts_, force_counts_, energy_outside_, force_outside_, stressings_, energy_sums_;
  breakage::EnergyAccounting accounting_;  // of every impact added (add refuses a second one)
};

// Label of a contact for the collision counts, e.g. "ball-c0", "c0-c2" (coarser class first), "c1-plate".
std::string collision_label(const dem::ContactEvent& e);

}  // namespace millkin::study
