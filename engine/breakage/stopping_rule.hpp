#pragma once
// When to stop adding replicates: the user picks the accuracy (a target standard error, relative or
// absolute), the program picks the number of replicates, bounded by [min_replicates, max_replicates].
#include <cstddef>
#include <string_view>

#include "breakage/replicate_statistics.hpp"

namespace millkin::breakage {

enum class StopReason { NotYet, TargetReached, MaxReplicates };
std::string_view to_string(StopReason r);

struct StoppingRule {
  double target_se_relative = 0.05;  // se(F) / |F| ≤ this; ≤ 0 disables the relative target
  double target_se_absolute = 0.0;   // se(F) ≤ this; ≤ 0 disables the absolute target
  std::size_t min_replicates = 3;    // impacts: never judge the spread from fewer
  std::size_t max_replicates = 20;   // impacts
  // Packings (the independent unit; see ClassRateStats): an SE from fewer is too unsure to stop on.
  static constexpr std::size_t kMinPackings = 4;

  // Met when either enabled target is met (after min_replicates impacts on at least kMinPackings
  // packings), or at max_replicates impacts.
  StopReason check(const Estimate& f, std::size_t impacts, std::size_t packings) const;
  // The same rule for the reference (mono-bed) k: its relative SE must reach target/√2, so that the
  // ratio F = k_bed / k_mono, with two equal relative contributions, still meets the target.
  StoppingRule for_reference() const;
};

}  // namespace millkin::breakage
