#include "study/bed_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "dem/impact_record_json.hpp"

namespace millkin::study {

double ForceHistogram::lower_edge(int bin) { return kLowest * std::pow(10.0, double(bin) / kBinsPerDecade); }

int ForceHistogram::bin_of(double force) {
  if (!(force > kLowest)) return 0;
  const int b = static_cast<int>(std::floor(std::log10(force / kLowest) * kBinsPerDecade));
  return std::clamp(b, 0, kBins - 1);
}

std::string collision_label(const dem::ContactEvent& e) {
  const auto c = [](std::int32_t cls) { return std::string("c").append(std::to_string(cls)); };
  switch (e.kind) {
    case dem::ContactKind::BallParticle: return "ball-" + c(e.class_a);
    case dem::ContactKind::ParticleParticle:
      return c(std::min(e.class_a, e.class_b)) + "-" + c(std::max(e.class_a, e.class_b));
    case dem::ContactKind::ParticlePlate: return c(e.class_a) + "-plate";
    case dem::ContactKind::ParticleWall: return c(e.class_a) + "-wall";
    case dem::ContactKind::BallPlate: return "ball-plate";
  }
  return "unknown";
}

BedAnalysis::BedAnalysis(std::size_t classes)
    : classes_(classes), energy_(classes), specific_energy_(classes), energy_rate_(classes),
      force_hist_(classes * ForceHistogram::kBins, 0.0) {}

void BedAnalysis::add(const dem::ImpactRecord& record, const breakage::ImpactBreakage& breakage) {
  ++replicates_;
  std::vector<double> class_mass(classes_, 0.0);
  for (std::size_t p = 0; p < record.particle_class.size(); ++p) class_mass[record.particle_class[p]] += record.particle_mass[p];
  for (std::size_t i = 0; i < classes_ && i < breakage.energy.size(); ++i) {
    if (breakage.particles[i] == 0) continue;
    energy_[i].add(breakage.energy[i]);
    specific_energy_[i].add(breakage.energy[i] / class_mass[i]);
    if (record.simulated_time > 0.0) energy_rate_[i].add(breakage.energy[i] / record.simulated_time);
  }
  for (const auto& e : record.events) {
    collisions_[collision_label(e)] += 1.0;
    dissipated_[dem::contact_kind_name(e.kind)] += e.energy_dissipated;
    dissipated_total_ += e.energy_dissipated;
    const int bin = ForceHistogram::bin_of(e.f_n_max);
    for (const std::int32_t cls : {e.class_a, e.class_b})
      if (cls >= 0 && static_cast<std::size_t>(cls) < classes_) force_hist_[cls * ForceHistogram::kBins + bin] += 1.0;
  }
  ball_energy_ += 0.5 * record.ball_mass * record.ball_impact_speed * record.ball_impact_speed;
}

std::map<std::string, double> BedAnalysis::collisions_per_impact() const {
  auto m = collisions_;
  for (auto& [k, v] : m) v /= std::max<std::size_t>(replicates_, 1);
  return m;
}

std::map<std::string, double> BedAnalysis::dissipated_per_impact() const {
  auto m = dissipated_;
  for (auto& [k, v] : m) v /= std::max<std::size_t>(replicates_, 1);
  return m;
}

double BedAnalysis::dissipated_fraction_of_ball_energy() const {
  return ball_energy_ > 0.0 ? dissipated_total_ / ball_energy_ : 0.0;
}

std::vector<double> BedAnalysis::force_histogram_per_impact() const {
  auto h = force_hist_;
  for (auto& v : h) v /= std::max<std::size_t>(replicates_, 1);
  return h;
}

}  // namespace millkin::study
