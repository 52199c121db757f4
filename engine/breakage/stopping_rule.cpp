#include "breakage/stopping_rule.hpp"

#include <cmath>

namespace millkin::breakage {

std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::NotYet: return "not_yet";
    case StopReason::TargetReached: return "target_reached";
    case StopReason::MaxReplicates: return "max_replicates";
  }
  return "";
}

StopReason StoppingRule::check(const Estimate& f, std::size_t replicates, std::size_t packings) const {
  if (replicates >= min_replicates && packings >= kMinPackings && std::isfinite(f.se)) {
    if (target_se_absolute > 0.0 && f.se <= target_se_absolute) return StopReason::TargetReached;
    if (target_se_relative > 0.0 && f.se <= target_se_relative * std::fabs(f.mean)) return StopReason::TargetReached;
  }
  return replicates >= max_replicates ? StopReason::MaxReplicates : StopReason::NotYet;
}

StoppingRule StoppingRule::for_reference() const {
  StoppingRule r = *this;
  // An absolute target on F is read as a relative one on k, taking F ≈ 1 near the reference.
  const double rel = target_se_relative > 0.0 ? target_se_relative : target_se_absolute;
  r.target_se_relative = rel / std::sqrt(2.0);
  r.target_se_absolute = 0.0;
  return r;
}

}  // namespace millkin::breakage
