#pragma once
// Impacts a study has simulated, kept on disk by their scene, so that a study stopped part way (a killed
// process, a restarted server, a cancelled job submitted again) goes on from the impacts it has; a finished
// study removes them (remove_used). Settled beds are cached the same way (dem/bed.cpp); an impact costs the
// rest.
//
// An impact is a deterministic function of its dem-impact scene and of the engine's code (1 and 2 threads
// give the same record, tests/dem/threads_test.cpp). The key is therefore the scene and the executable that
// simulates it (its bytes hashed once per process): a record is reused by the same build only, never across
// a rebuild that might have moved a trajectory. The file holds its own key; a file with another key, or one
// that cannot be read whole (a crash while writing leaves none: writes are a rename), is a miss.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"
#include "study/impact_executor.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

class ImpactCache {
 public:
  // dir: where the records lie (made when the first is stored). build: what identifies the simulating
  // code; by default this executable's bytes.
  explicit ImpactCache(std::string dir, std::string build = this_executable_identity());

  std::optional<dem::ImpactRecord> find(const nlohmann::json& scene) const;
  void store(const nlohmann::json& scene, const dem::ImpactRecord& record) const;
  std::string path_of(const nlohmann::json& scene) const;  // the file a scene's record lies in

  std::size_t hits() const { return hits_; }  // finds that returned a record

  // Removes every record this cache found or stored: what a finished study does, since a paper-scale impact
  // takes up to 135 MB (docs/study.md) and the record is there to resume a stopped study, not to archive.
  void remove_used() const;

  // FNV-1a of /proc/self/exe, hex; empty where it cannot be read (the cache then never hits nor stores).
  static std::string this_executable_identity();

 private:
  std::string definition(const nlohmann::json& scene) const;
  void used(const std::string& path) const;
  std::string dir_, build_;
  mutable std::atomic<std::size_t> hits_{0};
  mutable std::mutex used_mutex_;
  mutable std::set<std::string> used_;
};

// Where a study keeps its impacts: "impacts/" beside its settled beds (the data directory, or bed_cache_dir).
std::string impact_cache_dir(const StudySpec& spec);

// The runner, with every scene looked up first and every record it simulates stored as soon as it has it.
ImpactRunner cached_impact_runner(ImpactRunner runner, std::shared_ptr<const ImpactCache> cache);

}  // namespace millkin::study
