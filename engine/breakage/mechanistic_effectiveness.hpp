#pragma once
// Mechanistic effectiveness factor (method.md §4.2): F_i(bed) = k_i(bed) / k_i(mono bed of class i),
// the mono bed having the same ball, impact speed and bed mass (or height). Replicate means and their
// standard errors are propagated through the ratio (the bed and the reference are independent runs).
// The SE of ln F, how F enters the kinetics, is se_F / F to first order (the same delta method).
#include <cstddef>
#include <vector>

#include "breakage/replicate_statistics.hpp"

namespace millkin::breakage {

// One F per class; classes absent from the bed (bed_k[i].count() == 0 or mass fraction 0, flagged by
// present[i] == false) get NaN. The reference estimates are per class, from the mono beds.
std::vector<Estimate> mechanistic_effectiveness(const std::vector<RunningStats>& bed_k,
                                                const std::vector<Estimate>& mono_k,
                                                const std::vector<bool>& present);

// Per-class statistics of k over a bed's impacts, grouped by the packing each impact hit. Impacts on one
// packing share its particle arrangement and are not independent replicates: the packing is the unit,
// so the mean and its standard error come from the per-packing means (a cluster estimate). With one
// impact per packing this is the plain mean and s/√n.
class ClassRateStats {
 public:
  explicit ClassRateStats(std::size_t classes) : classes_(classes) {}
  // One impact on packing `packing` (any label; impacts of a packing need not arrive together).
  void add(std::size_t packing, const std::vector<double>& k);
  // Over the packing means, per class.
  std::vector<RunningStats> per_class() const;
  std::vector<Estimate> estimates() const;
  // Each packing's own mean k per class, in label order: what pairs two runs of one study packing by
  // packing (the same label is the same seed), and shows how far packings scatter.
  struct PackingMean {
    std::size_t packing;
    std::size_t impacts;
    std::vector<double> k;
  };
  std::vector<PackingMean> packing_means() const;
  std::size_t impacts() const { return impacts_; }
  std::size_t packings() const { return packings_.size(); }

 private:
  struct Packing {
    std::size_t label;
    std::size_t impacts = 0;
    std::vector<double> sum;
  };
  std::size_t classes_;
  std::size_t impacts_ = 0;
  std::vector<Packing> packings_;  // in order of first impact, so the result does not depend on labels
};

}  // namespace millkin::breakage
