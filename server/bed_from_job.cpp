#include "server/bed_from_job.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <vector>

#include "common/fnv1a64.hpp"
#include "common/validation.hpp"

namespace millkin::server {

namespace {

constexpr const char* kField = "/bed/from_job";
constexpr int kMaxChain = 8;  // a job whose bed came from a job whose bed came from a job ...

[[noreturn]] void refuse(const std::string& pointer, const std::string& reason) {
  throw BedNotAvailable({{pointer, reason}});
}

struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Handle() {
    if (id >= 0) close(id);
  }
};

bool read_column(hid_t file, const char* name, hid_t type, std::size_t n, void* out) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return false;
  H5Handle set{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
  H5Handle space{H5Dget_space(set.id), H5Sclose};
  hsize_t size = 0;
  if (set.id < 0 || H5Sget_simple_extent_ndims(space.id) != 1 || H5Sget_simple_extent_dims(space.id, &size, nullptr) != 1 ||
      size != n)
    return false;
  return n == 0 || H5Dread(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
}

std::string read_definition(hid_t file) {
  if (H5Aexists(file, "definition") <= 0) return "";
  H5Handle attr{H5Aopen(file, "definition", H5P_DEFAULT), H5Aclose};
  H5Handle type{H5Aget_type(attr.id), H5Tclose};
  std::string text(H5Tget_size(type.id), '\0');
  H5Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mem.id, text.size());
  if (H5Aread(attr.id, mem.id, text.data()) < 0) return "";
  return text.substr(0, text.find('\0'));
}

// The DEM's settled-bed cache file (engine/dem/bed.cpp: save_bed_hdf5) as [x, y, z, radius, class] rows, or
// null when it is missing, unreadable or not the bed of that hash (the hash is FNV-1a of its definition, as
// dem::bed_hash names it).
nlohmann::json read_cached_bed(const std::filesystem::path& file, const std::string& hash) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return nullptr;
  H5E_auto2_t old_fn;
  void* old_data;
  H5Eget_auto2(H5E_DEFAULT, &old_fn, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  nlohmann::json rows = nullptr;
  {
    H5Handle f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    hsize_t n = 0;
    bool ok = f.id >= 0 && fnv1a64_hex(read_definition(f.id)) == hash && H5Lexists(f.id, "x", H5P_DEFAULT) > 0;
    if (ok) {
      H5Handle set{H5Dopen2(f.id, "x", H5P_DEFAULT), H5Dclose};
      H5Handle space{H5Dget_space(set.id), H5Sclose};
      ok = set.id >= 0 && H5Sget_simple_extent_ndims(space.id) == 1 && H5Sget_simple_extent_dims(space.id, &n, nullptr) == 1;
    }
    std::vector<double> x(n), y(n), z(n), radius(n);
    std::vector<std::int32_t> klass(n);
    ok = ok && read_column(f.id, "x", H5T_NATIVE_DOUBLE, n, x.data()) && read_column(f.id, "y", H5T_NATIVE_DOUBLE, n, y.data()) &&
         read_column(f.id, "z", H5T_NATIVE_DOUBLE, n, z.data()) &&
         read_column(f.id, "radius", H5T_NATIVE_DOUBLE, n, radius.data()) &&
         read_column(f.id, "class", H5T_NATIVE_INT32, n, klass.data());
    if (ok && n > 0) {
      rows = nlohmann::json::array();
      for (hsize_t k = 0; k < n; ++k) rows.push_back({x[k], y[k], z[k], radius[k], klass[k]});
    }
  }
  H5Eset_auto2(H5E_DEFAULT, old_fn, old_data);
  return rows;
}

bool is_hash(const std::string& s) {
  return s.size() == 16 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isxdigit(c) && !std::isupper(c); });
}

nlohmann::json diameters(const nlohmann::json& spec) {
  nlohmann::json d = nlohmann::json::array();
  if (spec.contains("classes") && spec["classes"].is_array())
    for (const auto& c : spec["classes"]) d.push_back(c.is_object() && c.contains("diameter") ? c["diameter"] : nlohmann::json(nullptr));
  return d;
}

std::string job_name(const std::string& id) { return "job '" + (id.size() > 64 ? id.substr(0, 64) + "..." : id) + "'"; }

// The job named, if it can give a bed: a successful dem-impact.
JobRecord usable_job(const std::string& id, JobStore& store) {
  const auto job = store.get(id);
  if (!job || job->status == status::kDismissed) refuse(kField, "there is no " + job_name(id) + " (unknown or dismissed)");
  if (job->process != "dem-impact")
    refuse(kField, job_name(id) + " is a " + job->process + " job, which settles no bed: name a dem-impact job");
  if (job->status != status::kSuccessful)
    refuse(kField, job_name(id) + " is " + job->status + ", not successful: its bed is taken from its result once it has succeeded");
  return *job;
}

// The settled particles of a job's bed: those of its own spec (inline, or again from a job), or its cache file.
nlohmann::json particles_of(const JobRecord& job, JobStore& store, const std::filesystem::path& data_dir, int depth) {
  const nlohmann::json spec = nlohmann::json::parse(job.spec);
  const nlohmann::json& bed = spec.at("bed");
  if (bed.contains("from_job")) {
    if (depth >= kMaxChain) refuse(kField, job_name(job.id) + " takes its bed through more than " + std::to_string(kMaxChain) + " jobs");
    return particles_of(usable_job(bed["from_job"].get<std::string>(), store), store, data_dir, depth + 1);
  }
  if (bed.contains("particles")) return bed["particles"];
  const nlohmann::json summary = job.summary ? nlohmann::json::parse(*job.summary) : nlohmann::json::object();
  const std::string hash = summary.contains("bed") ? summary["bed"].value("hash", "") : "";
  const std::string path = summary.contains("bed") ? summary["bed"].value("path", "") : "";
  if (!is_hash(hash) || path.empty())
    refuse(kField, job_name(job.id) + " kept no settled bed (it ran with bed.cache false): run it again with the cache on");
  nlohmann::json rows = read_cached_bed(data_dir / "beds" / ("bed-" + hash + ".h5"), hash);
  if (rows.is_null()) refuse(kField, "the settled bed of " + job_name(job.id) + " (bed " + hash + ") is no longer stored on this server");
  return rows;
}

}  // namespace

nlohmann::json resolve_bed_from_job(const std::string& process, const nlohmann::json& spec, JobStore& store,
                                    const std::filesystem::path& data_dir) {
  if (process != "dem-impact" || !spec.is_object() || !spec.contains("bed") || !spec["bed"].is_object() ||
      !spec["bed"].contains("from_job"))
    return spec;
  const nlohmann::json& bed = spec["bed"];
  if (!bed["from_job"].is_string()) refuse(kField, "must be a job id (a string)");
  for (const char* other : {"particles", "from_file", "mass", "height"})
    if (bed.contains(other))
      throw ValidationError({{std::string("/bed/") + other,
                              std::string("give from_job or ") + other + ", not both: the particles come from that job"}});
  const std::string id = bed["from_job"].get<std::string>();
  const JobRecord job = usable_job(id, store);
  const nlohmann::json earlier = nlohmann::json::parse(job.spec);
  const nlohmann::json& earlier_bed = earlier.at("bed");
  const std::string named = job_name(id);
  if (bed.value("size", nlohmann::json()) != earlier_bed.value("size", nlohmann::json()))
    refuse("/bed/size", "must be that of the bed of " + named + ", " + earlier_bed.value("size", nlohmann::json()).dump() +
                            ": a packing is settled in its own box");
  if (bed.value("boundaries", "periodic") != earlier_bed.value("boundaries", "periodic"))
    refuse("/bed/boundaries", "must be that of the bed of " + named + ", \"" + earlier_bed.value("boundaries", "periodic") + "\"");
  if (diameters(spec) != diameters(earlier))
    refuse("/classes", "the classes' diameters must be those of " + named + ", " + diameters(earlier).dump() +
                           ", in the same order: its particles carry their class");
  const nlohmann::json rows = particles_of(job, store, data_dir, 0);
  nlohmann::json out = spec;
  out["bed"].erase("from_job");
  out["bed"]["particles"] = rows;
  return out;
}

}  // namespace millkin::server
