#pragma once
// Mechanistic effectiveness factor (method.md §4.2): F_i(bed) = k_i(bed) / k_i(mono bed of class i),
// the mono bed having the same ball, impact speed and bed mass (or height). Replicate means and their
// standard errors are propagated through the ratio (the bed and the reference are independent runs).
#include <vector>

#include "breakage/replicate_statistics.hpp"

namespace millkin::breakage {

// One F per class; classes absent from the bed (bed_k[i].count() == 0 or mass fraction 0, flagged by
// present[i] == false) get NaN. The reference estimates are per class, from the mono beds.
std::vector<Estimate> mechanistic_effectiveness(const std::vector<RunningStats>& bed_k,
                                                const std::vector<Estimate>& mono_k,
                                                const std::vector<bool>& present);

// Per-class replicate statistics of k, fed one impact (a vector of k_i) at a time.
class ClassRateStats {
 public:
  explicit ClassRateStats(std::size_t classes) : stats_(classes) {}
  void add(const std::vector<double>& k);
  const std::vector<RunningStats>& per_class() const { return stats_; }
  std::vector<Estimate> estimates() const;
  std::size_t replicates() const { return stats_.empty() ? 0 : stats_.front().count(); }

 private:
  std::vector<RunningStats> stats_;
};

}  // namespace millkin::breakage
