#pragma once
// Which impact tasks drop the ball on the same packing: those with the same bed section and classes (the
// packing's seed is in the bed section; the ball and its impact seed are not). They share one settled bed,
// so an executor settles it once and runs the impacts after it. A task whose bed is not settled and cached
// by the engine (none, inline, from a file, "cache": false) is a packing of its own.
#include <cstddef>
#include <vector>

#include "study/impact_executor.hpp"

namespace millkin::study {

struct PackingGroups {
  std::vector<std::size_t> packing;  // per task: its packing, numbered in order of first appearance
  std::vector<std::size_t> rank;     // per task: how many earlier tasks share its packing
  std::vector<std::size_t> first;    // per packing: its first task
  std::size_t packings() const { return first.size(); }
  bool any_shared() const;           // some packing has more than one task
};

PackingGroups packing_groups(const std::vector<ImpactTask>& tasks);

}  // namespace millkin::study
