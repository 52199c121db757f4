#include "study/bed_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "study/dem_scene.hpp"

namespace millkin::study {

using breakage::Estimate;
using breakage::StopReason;
using breakage::StoppingRule;

std::vector<int> mono_bed_of_class(const std::vector<BedSpec>& beds, std::size_t classes) {
  std::vector<int> mono(classes, -1);
  for (std::size_t b = 0; b < beds.size(); ++b) {
    if (beds[b].family != BedFamily::Mono) continue;
    for (std::size_t i = 0; i < classes; ++i)
      if (beds[b].mass_fractions.at(i) == 1.0) mono[i] = static_cast<int>(b);
  }
  return mono;
}

namespace {

// Classes the bed holds: given a mass fraction and at least one particle in every packing.
std::vector<bool> present(const BedSpec& bed, const BedResult& result) {
  std::vector<bool> p(bed.mass_fractions.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = bed.mass_fractions[i] > 0.0 && result.fewest_particles[i] > 0;
  return p;
}

// Worst stop state over the classes a bed holds: the bed is finished when every class is.
StopReason combine(StopReason a, StopReason b) {
  if (a == StopReason::NotYet || b == StopReason::NotYet) return StopReason::NotYet;
  if (a == StopReason::MaxReplicates || b == StopReason::MaxReplicates) return StopReason::MaxReplicates;
  return StopReason::TargetReached;
}

// What the sweep keeps of one impact (its record, with the events, is dropped as soon as this is made).
struct ReducedImpact {
  breakage::ImpactBreakage rate;
  ImpactDigest analysis;
  breakage::EnergyBalance energy_balance;
};

ReducedImpact reduce(dem::ImpactRecord& record, const BedSpec& bed, const StudySpec& spec) {
  to_study_classes(record, present_classes(bed), spec);
  ReducedImpact r{breakage::impact_breakage(record, spec.breakage), {}, breakage::energy_balance(record, spec.breakage.energy)};
  r.analysis = digest_impact(record, r.rate, spec.breakage.energy);
  return r;
}

// Runs rounds over the listed beds until judge() says each is finished.
void run_rounds(const std::vector<std::size_t>& which, std::vector<BedResult>& results, const StudySpec& spec,
                const StoppingRule& rule, const SceneBuilder& scene, ImpactExecutor& executor,
                const std::function<StopReason(std::size_t bed)>& judge, const JobContext& ctx) {
  const std::vector<BedSpec>& beds = spec.beds;
  const std::size_t per_packing = spec.dem.fidelity.impacts_per_packing;
  // Whole packings, at least kMinPackings of them, never beyond the maximum.
  const auto whole_packings = [&](std::size_t impacts) {
    return std::min(rule.max_replicates, (impacts + per_packing - 1) / per_packing * per_packing);
  };
  const std::size_t first = whole_packings(std::max(rule.min_replicates, StoppingRule::kMinPackings * per_packing));
  std::vector<std::size_t> open = which;
  const double budget = double(which.size() * rule.max_replicates);
  double done = 0.0;
  while (!open.empty()) {
    ctx.throw_if_cancelled();
    // First round: the minimum; later: spread the executor's width over the open beds.
    std::vector<ImpactTask> tasks;
    std::vector<std::size_t> task_bed, task_replicate;
    const std::size_t later = std::max<std::size_t>(1, executor.parallelism() / open.size());
    for (std::size_t b : open) {
      const std::size_t have = results[b].replicates();
      const std::size_t want = have == 0 ? first : whole_packings(have + later);
      for (std::size_t r = have; r < want; ++r) {
        tasks.push_back({beds[b].name + "/rep-" + std::to_string(r), scene(b, r)});
        task_bed.push_back(b);
        task_replicate.push_back(r);
      }
    }
    // Each record reduced where and when it finishes (one slot per task, so workers never share one);
    // the reductions are then added in task order, so the result does not depend on which finished first.
    std::vector<ReducedImpact> reduced(tasks.size());
    executor.run_each(
        tasks, [&](std::size_t t, dem::ImpactRecord&& record) { reduced[t] = reduce(record, beds[task_bed[t]], spec); },
        ctx.sub(done / budget, (done + tasks.size()) / budget));
    done += double(tasks.size());
    for (std::size_t t = 0; t < reduced.size(); ++t) {
      const breakage::ImpactBreakage& k = reduced[t].rate;
      BedResult& result = results[task_bed[t]];
      result.k.add(task_replicate[t] / per_packing, k.k);
      result.analysis.add(task_replicate[t] / per_packing, reduced[t].analysis);
      result.energy_balance.add(reduced[t].energy_balance);
      for (std::size_t i = 0; i < k.particles.size(); ++i)
        if (result.fewest_particles[i] < 0 || k.particles[i] < result.fewest_particles[i])
          result.fewest_particles[i] = k.particles[i];
    }
    std::vector<std::size_t> still;
    for (std::size_t b : open) {
      results[b].stop = judge(b);
      if (results[b].stop == StopReason::NotYet) still.push_back(b);
    }
    open = std::move(still);
  }
}

}  // namespace

std::vector<BedResult> run_bed_sweep(const StudySpec& spec, const SceneBuilder& scene, ImpactExecutor& executor,
                                     const JobContext& ctx) {
  const std::vector<BedSpec>& beds = spec.beds;
  const StoppingRule& rule = spec.replicates;
  const std::size_t classes = spec.class_diameters.size();
  std::vector<BedResult> results(beds.size(), BedResult(classes));
  const auto mono = mono_bed_of_class(beds, classes);
  std::vector<std::size_t> monos, mixtures;
  for (std::size_t b = 0; b < beds.size(); ++b) (beds[b].family == BedFamily::Mono ? monos : mixtures).push_back(b);
  for (std::size_t b : mixtures)
    for (std::size_t i = 0; i < classes; ++i)
      if (beds[b].mass_fractions.at(i) > 0.0 && mono[i] < 0)
        throw std::invalid_argument("bed " + beds[b].name + " holds class " + std::to_string(i) + " without a mono bed");

  const double mono_share = beds.empty() ? 0.0 : double(monos.size()) / double(beds.size());
  const StoppingRule reference_rule = rule.for_reference();
  auto class_of_mono = [&](std::size_t b) {
    return std::size_t(std::find(mono.begin(), mono.end(), int(b)) - mono.begin());
  };
  run_rounds(monos, results, spec, reference_rule, scene, executor,
             [&](std::size_t b) {
               const std::size_t i = class_of_mono(b);
               return reference_rule.check(results[b].k.per_class()[i].estimate(), results[b].replicates(),
                                           results[b].packings());
             },
             ctx.sub(0.0, mono_share));

  std::vector<Estimate> reference(classes, Estimate{std::numeric_limits<double>::quiet_NaN(), 0.0});
  for (std::size_t i = 0; i < classes; ++i)
    if (mono[i] >= 0) reference[i] = results[mono[i]].k.per_class()[i].estimate();
  for (std::size_t b : monos) {
    // A mono bed against itself: F = 1 exactly, no error (the bed is its own reference).
    const std::size_t i = class_of_mono(b);
    results[b].F.assign(classes, Estimate{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()});
    results[b].F[i] = reference[i].mean > 0.0 ? Estimate{1.0, 0.0} : results[b].F[i];
  }

  auto judge_mixture = [&](std::size_t b) {
    results[b].F = breakage::mechanistic_effectiveness(results[b].k.per_class(), reference, present(beds[b], results[b]));
    StopReason s = StopReason::TargetReached;
    for (std::size_t i = 0; i < classes; ++i)
      // A class the bed holds too little of to get a particle, or whose reference never breaks, has no F
      // to converge: it is reported as NaN and does not hold the bed back.
      if (beds[b].mass_fractions[i] > 0.0 && !std::isnan(results[b].F[i].mean))
        s = combine(s, rule.check(results[b].F[i], results[b].replicates(), results[b].packings()));
    return s;
  };
  run_rounds(mixtures, results, spec, rule, scene, executor, judge_mixture, ctx.sub(mono_share, 1.0));
  return results;
}

}  // namespace millkin::study
