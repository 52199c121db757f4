#include "study/packing_groups.hpp"

#include <algorithm>
#include <map>
#include <string>

namespace millkin::study {

bool PackingGroups::any_shared() const {
  return std::any_of(rank.begin(), rank.end(), [](std::size_t r) { return r > 0; });
}

namespace {
// A bed worth sharing: generated and settled by the engine, and kept in the bed cache (a bed given inline or
// from a file is not settled; an uncached one would be prepared again by every impact anyway).
bool settled_and_cached(const nlohmann::json& scene) {
  if (!scene.is_object() || !scene.contains("bed") || !scene["bed"].is_object()) return false;
  const auto& bed = scene["bed"];
  return !bed.contains("from_file") && !bed.contains("particles") && !(bed.contains("cache") && bed["cache"] == false);
}
}  // namespace

PackingGroups packing_groups(const std::vector<ImpactTask>& tasks) {
  PackingGroups g;
  std::map<std::string, std::size_t> by_key;
  std::vector<std::size_t> seen;  // per packing: its tasks so far
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const auto& scene = tasks[k].scene;
    std::size_t p = g.first.size();
    if (settled_and_cached(scene)) {
      const auto [it, added] = by_key.try_emplace(scene["bed"].dump() + scene.value("classes", nlohmann::json()).dump(), p);
      p = it->second;
      if (added) g.first.push_back(k);
    } else {
      g.first.push_back(k);
    }
    if (p == seen.size()) seen.push_back(0);
    g.packing.push_back(p);
    g.rank.push_back(seen[p]++);
  }
  return g;
}

}  // namespace millkin::study
