#pragma once
// What one bed's impacts looked like (method.md §3.4, the paper's analyses), averaged over replicates:
// impact energy (and its rate) by class, collision counts by kind and class pair, normal-force
// distributions by class, dissipated energy by kind.
#include <map>
#include <string>
#include <vector>

#include "breakage/impact_breakage_rate.hpp"
#include "breakage/replicate_statistics.hpp"
#include "dem/contact_event.hpp"

namespace millkin::study {

// Log-spaced bins of the maximum normal force of the events that stressed a particle of the class.
struct ForceHistogram {
  static constexpr double kLowest = 1e-4;      // N, lower edge of the first bin
  static constexpr int kBinsPerDecade = 4;
  static constexpr int kBins = 36;             // up to 1e5 N; forces outside go to the end bins
  static double lower_edge(int bin);
  static int bin_of(double force);
};

class BedAnalysis {
 public:
  explicit BedAnalysis(std::size_t classes);
  // One replicate: its record and the breakage evaluation of it.
  void add(const dem::ImpactRecord& record, const breakage::ImpactBreakage& breakage);

  std::size_t replicates() const { return replicates_; }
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
  // Counts per impact, class-major: histogram[class * kBins + bin].
  std::vector<double> force_histogram_per_impact() const;

 private:
  std::size_t classes_;
  std::size_t replicates_ = 0;
  std::vector<breakage::RunningStats> energy_, specific_energy_, energy_rate_;
  std::map<std::string, double> collisions_, dissipated_;
  std::vector<double> force_hist_;
  double ball_energy_ = 0.0, dissipated_total_ = 0.0;
};

// Label of a contact for the collision counts, e.g. "ball-c0", "c0-c2" (coarser class first), "c1-plate".
std::string collision_label(const dem::ContactEvent& e);

}  // namespace millkin::study
