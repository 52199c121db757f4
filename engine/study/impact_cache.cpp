#include "study/impact_cache.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

#include "common/fnv1a64.hpp"
#include "common/writer_private_path.hpp"
#include "dem/bed.hpp"
#include "dem/impact_record_json.hpp"

namespace millkin::study {

namespace fs = std::filesystem;

namespace {
// 2: CBOR; the record's events as one byte string, the ContactEvent array as this build lays it out in memory
// (the key's build identity pins the layout), the rest as impact_record_to_json writes it. Format 1 held the
// events as JSON columns too: storing a paper-scale record (1.37 M events, 115 MB) took 1.08 GB of memory and
// reading it back 0.94 GB (bench/study/record-memory), twice that with two workers.
constexpr int kImpactCacheFormat = 2;

static_assert(std::is_trivially_copyable_v<dem::ContactEvent>, "events are cached as their bytes");

nlohmann::json record_entry(const dem::ImpactRecord& r) {
  // Everything but the events (a few arrays per particle), field by field so the events are not copied;
  // ImpactCache.ReadsBackTheStoredRecordExactly compares every field of a record read back.
  dem::ImpactRecord rest;
  rest.particle_diameter = r.particle_diameter, rest.particle_mass = r.particle_mass;
  rest.particle_class = r.particle_class, rest.class_diameter = r.class_diameter;
  rest.class_compliance = r.class_compliance;
  rest.ball_compliance = r.ball_compliance, rest.plate_compliance = r.plate_compliance;
  rest.wall_compliance = r.wall_compliance, rest.ball_mass = r.ball_mass;
  rest.ball_impact_speed = r.ball_impact_speed, rest.simulated_time = r.simulated_time;
  nlohmann::json j = dem::impact_record_to_json(rest);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(r.events.data());
  j["event_bytes"] = nlohmann::json::binary(std::vector<std::uint8_t>(bytes, bytes + r.events.size() * sizeof(dem::ContactEvent)));
  return j;
}

// The record of an entry, or none where its event bytes are not whole events of known kinds (damage).
std::optional<dem::ImpactRecord> record_of_entry(const nlohmann::json& j) {
  if (!j.contains("event_bytes") || !j.at("event_bytes").is_binary()) return std::nullopt;
  const std::vector<std::uint8_t>& bytes = j.at("event_bytes").get_binary();
  if (bytes.size() % sizeof(dem::ContactEvent) != 0) return std::nullopt;
  dem::ImpactRecord record = dem::impact_record_from_json(j);  // its events columns are empty
  record.events.resize(bytes.size() / sizeof(dem::ContactEvent));
  std::memcpy(record.events.data(), bytes.data(), bytes.size());
  for (const auto& e : record.events)
    if (static_cast<int>(e.kind) > static_cast<int>(dem::ContactKind::BallPlate)) return std::nullopt;
  return record;
}
}  // namespace

std::string ImpactCache::this_executable_identity() {
  static const std::string identity = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    if (!in) return std::string();
    Fnv1a64 h;
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) h.update(std::string_view(buf, static_cast<std::size_t>(in.gcount())));
    return in.bad() ? std::string() : h.hex();
  }();
  return identity;
}

ImpactCache::ImpactCache(std::string dir, std::string build) : dir_(std::move(dir)), build_(std::move(build)) {}

std::string ImpactCache::definition(const nlohmann::json& scene) const {
  return nlohmann::json{{"format", kImpactCacheFormat}, {"build", build_}, {"scene", scene}}.dump();
}

namespace {
std::string file_name(const std::string& definition) { return "impact-" + fnv1a64_hex(definition) + ".cbor"; }
}  // namespace

std::string ImpactCache::path_of(const nlohmann::json& scene) const {
  return (fs::path(dir_) / file_name(definition(scene))).string();
}

std::optional<dem::ImpactRecord> ImpactCache::find(const nlohmann::json& scene) const {
  if (build_.empty()) return std::nullopt;
  const std::string key = definition(scene);
  std::ifstream in((fs::path(dir_) / file_name(key)).string(), std::ios::binary);
  if (!in) return std::nullopt;
  // A file that is not a whole entry of this scene and build (another format, a hash collision, damage) is a miss.
  // Parsed from the stream: no copy of the file's bytes beside the document.
  const nlohmann::json entry = nlohmann::json::from_cbor(in, true, false);
  if (entry.is_discarded() || !entry.is_object() || entry.value("definition", "") != key ||
      !entry.contains("record"))
    return std::nullopt;
  try {
    std::optional<dem::ImpactRecord> record = record_of_entry(entry.at("record"));
    if (!record) return std::nullopt;
    ++hits_;
    used((fs::path(dir_) / file_name(key)).string());
    return record;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void ImpactCache::store(const nlohmann::json& scene, const dem::ImpactRecord& record) const {
  if (build_.empty()) return;
  const std::string key = definition(scene);
  const std::string path = (fs::path(dir_) / file_name(key)).string();
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot keep an impact's record: its directory cannot be made (" + ec.message() + ")");
  const std::string tmp = writer_private_path(path);  // then a rename: a reader sees a whole file or none
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    // Written to the stream: no copy of the file's bytes beside the document.
    nlohmann::json::to_cbor({{"definition", key}, {"record", record_entry(record)}}, out);
    if (!out.flush()) {
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot keep an impact's record: writing " + fs::path(path).filename().string() + " failed");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot keep an impact's record " + fs::path(path).filename().string() + ": " + ec.message());
  }
  used(path);
}

void ImpactCache::used(const std::string& path) const {
  std::lock_guard<std::mutex> lock(used_mutex_);
  used_.insert(path);
}

void ImpactCache::remove_used() const {
  std::lock_guard<std::mutex> lock(used_mutex_);
  std::error_code ec;  // a record another study removed first is gone all the same
  for (const auto& path : used_) fs::remove(path, ec);
  used_.clear();
}

std::string impact_cache_dir(const StudySpec& spec) {
  return (spec.dem.bed_cache_dir.empty() ? dem::data_dir() : spec.dem.bed_cache_dir) + "/impacts";
}

ImpactRunner cached_impact_runner(ImpactRunner runner, std::shared_ptr<const ImpactCache> cache) {
  if (!runner || !cache) throw std::invalid_argument("cached_impact_runner: no runner or no cache");
  return [runner = std::move(runner), cache = std::move(cache)](const nlohmann::json& scene, const JobContext& ctx) {
    if (auto kept = cache->find(scene)) return std::move(*kept);
    dem::ImpactRecord record = runner(scene, ctx);
    cache->store(scene, record);
    return record;
  };
}

}  // namespace millkin::study
