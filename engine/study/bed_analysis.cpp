#include "study/bed_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/impact_record_json.hpp"

namespace millkin::study {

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

namespace {

dem::LogHistogram energy_bins() { return {dem::kImpactEnergyLow, dem::kImpactEnergyHigh, kSpectrumBinsPerDecade}; }
dem::LogHistogram force_bins() { return {dem::kNormalForceLow, dem::kNormalForceHigh, kSpectrumBinsPerDecade}; }

}  // namespace

std::vector<double> BedAnalysis::impact_energy_edges() { return energy_bins().edges(); }
std::vector<double> BedAnalysis::normal_force_edges() { return force_bins().edges(); }
std::size_t BedAnalysis::impact_energy_bins() { return energy_bins().counts.size(); }
std::size_t BedAnalysis::normal_force_bins() { return force_bins().counts.size(); }

BedAnalysis::BedAnalysis(std::size_t classes)
    : classes_(classes), energy_(classes), specific_energy_(classes), energy_rate_(classes),
      energy_counts_(classes * impact_energy_bins()), force_counts_(classes * normal_force_bins()),
      energy_outside_(classes * 2), force_outside_(classes * 2), stressings_(classes), energy_sums_(classes) {}

ImpactDigest digest_impact(const dem::ImpactRecord& record, const breakage::ImpactBreakage& breakage,
                           const breakage::EnergyAccounting& accounting) {
  const std::size_t classes = record.class_diameter.size();
  ImpactDigest d;
  d.accounting = accounting;
  d.energy = breakage.energy;
  d.particles = breakage.particles;
  d.class_mass.assign(classes, 0.0);
  for (std::size_t p = 0; p < record.particle_class.size(); ++p) d.class_mass.at(record.particle_class[p]) += record.particle_mass[p];
  d.simulated_time = record.simulated_time;
  for (const auto& e : record.events) {
    d.collisions[collision_label(e)] += 1.0;
    d.dissipated[dem::contact_kind_name(e.kind)] += e.energy_dissipated;
    d.dissipated_total += e.energy_dissipated;
  }
  d.ball_energy = 0.5 * record.ball_mass * record.ball_impact_speed * record.ball_impact_speed;

  const dem::Aggregates ag = dem::aggregate_events(record, kSpectrumBinsPerDecade, accounting);
  const std::size_t eb = BedAnalysis::impact_energy_bins(), fb = BedAnalysis::normal_force_bins();
  d.energy_counts.resize(classes * eb), d.force_counts.resize(classes * fb);
  d.energy_outside.resize(classes * 2), d.force_outside.resize(classes * 2);
  d.stressings.resize(classes), d.energy_sums.resize(classes);
  for (std::size_t i = 0; i < classes; ++i) {
    const dem::ClassAggregate& c = ag.classes[i];
    std::copy(c.impact_energy.counts.begin(), c.impact_energy.counts.end(), d.energy_counts.begin() + static_cast<std::ptrdiff_t>(i * eb));
    std::copy(c.normal_force.counts.begin(), c.normal_force.counts.end(), d.force_counts.begin() + static_cast<std::ptrdiff_t>(i * fb));
    d.energy_outside[2 * i] = c.impact_energy.underflow, d.energy_outside[2 * i + 1] = c.impact_energy.overflow;
    d.force_outside[2 * i] = c.normal_force.underflow, d.force_outside[2 * i + 1] = c.normal_force.overflow;
    d.stressings[i] = static_cast<double>(c.stressings);
    d.energy_sums[i] = c.impact_energy_sum;
  }
  return d;
}

void BedAnalysis::add(std::size_t packing, const ImpactDigest& impact) {
  const breakage::EnergyAccounting& accounting = impact.accounting;
  if (replicates_ > 0 && (accounting.definition != accounting_.definition || accounting.partition != accounting_.partition))
    throw std::logic_error("BedAnalysis: the impacts of one bed must share one energy accounting");
  if (impact.class_mass.size() != classes_)
    throw std::invalid_argument("BedAnalysis: the record has " + std::to_string(impact.class_mass.size()) +
                                " classes, the study " + std::to_string(classes_));
  accounting_ = accounting;
  ++replicates_;
  for (std::size_t i = 0; i < classes_ && i < impact.energy.size(); ++i) {
    if (impact.particles[i] == 0) continue;
    energy_[i].add(impact.energy[i]);
    specific_energy_[i].add(impact.energy[i] / impact.class_mass[i]);
    if (impact.simulated_time > 0.0) energy_rate_[i].add(impact.energy[i] / impact.simulated_time);
  }
  for (const auto& [label, n] : impact.collisions) collisions_[label] += n;
  for (const auto& [kind, e] : impact.dissipated) dissipated_[kind] += e;
  dissipated_total_ += impact.dissipated_total;
  ball_energy_ += impact.ball_energy;
  energy_counts_.add(packing, impact.energy_counts);
  force_counts_.add(packing, impact.force_counts);
  energy_outside_.add(packing, impact.energy_outside);
  force_outside_.add(packing, impact.force_outside);
  stressings_.add(packing, impact.stressings);
  energy_sums_.add(packing, impact.energy_sums);
}

std::vector<ClassSpectrum> BedAnalysis::spectra(const breakage::ClassRateStats& counts,
                                                const breakage::ClassRateStats& outside, std::size_t bins) const {
  const auto c = counts.estimates(), o = outside.estimates();
  std::vector<ClassSpectrum> out(classes_);
  for (std::size_t i = 0; i < classes_; ++i) {
    out[i].counts.assign(c.begin() + static_cast<std::ptrdiff_t>(i * bins), c.begin() + static_cast<std::ptrdiff_t>((i + 1) * bins));
    out[i].below = o[2 * i], out[i].above = o[2 * i + 1];
  }
  return out;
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

}  // namespace millkin::study
