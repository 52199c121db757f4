#include "breakage/mechanistic_effectiveness.hpp"

#include <algorithm>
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

void ClassRateStats::add(std::size_t packing, const std::vector<double>& k) {
  if (k.size() != classes_) throw std::invalid_argument("ClassRateStats::add: wrong number of classes");
  auto it = std::find_if(packings_.begin(), packings_.end(), [&](const Packing& p) { return p.label == packing; });
  if (it == packings_.end()) it = packings_.insert(packings_.end(), Packing{packing, 0, std::vector<double>(classes_, 0.0)});
  ++it->impacts;
  for (std::size_t i = 0; i < classes_; ++i) it->sum[i] += k[i];
  ++impacts_;
}

std::vector<RunningStats> ClassRateStats::per_class() const {
  std::vector<RunningStats> stats(classes_);
  for (const auto& p : packings_)
    for (std::size_t i = 0; i < classes_; ++i) stats[i].add(p.sum[i] / static_cast<double>(p.impacts));
  return stats;
}

std::vector<ClassRateStats::PackingMean> ClassRateStats::packing_means() const {
  std::vector<PackingMean> out;
  for (const auto& p : packings_) {
    PackingMean m{p.label, p.impacts, p.sum};
    for (double& k : m.k) k /= static_cast<double>(p.impacts);
    out.push_back(std::move(m));
  }
  std::sort(out.begin(), out.end(), [](const PackingMean& a, const PackingMean& b) { return a.packing < b.packing; });
  return out;
}

std::vector<Estimate> ClassRateStats::estimates() const {
  std::vector<Estimate> e;
  for (const auto& s : per_class()) e.push_back(s.estimate());
  return e;
}

}  // namespace millkin::breakage
