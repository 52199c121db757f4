#include "breakage/mechanistic_effectiveness.hpp"

#include <limits>
#include <stdexcept>

namespace millkin::breakage {

std::vector<Estimate> mechanistic_effectiveness(const std::vector<RunningStats>& bed_k,
                                                const std::vector<Estimate>& mono_k,
                                                const std::vector<bool>& present) {
  if (bed_k.size() != mono_k.size() || bed_k.size() != present.size())
    throw std::invalid_argument("mechanistic_effectiveness: bed, reference and presence differ in class count");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Estimate> f(bed_k.size(), Estimate{nan, nan});
  for (std::size_t i = 0; i < bed_k.size(); ++i) {
    if (!present[i] || bed_k[i].count() == 0 || !(mono_k[i].mean > 0.0)) continue;
    f[i] = ratio(bed_k[i].estimate(), mono_k[i]);
  }
  return f;
}

void ClassRateStats::add(const std::vector<double>& k) {
  if (k.size() != stats_.size()) throw std::invalid_argument("ClassRateStats::add: wrong number of classes");
  for (std::size_t i = 0; i < k.size(); ++i) stats_[i].add(k[i]);
}

std::vector<Estimate> ClassRateStats::estimates() const {
  std::vector<Estimate> e;
  e.reserve(stats_.size());
  for (const auto& s : stats_) e.push_back(s.estimate());
  return e;
}

}  // namespace millkin::breakage
