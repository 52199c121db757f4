#include "server/result_file.hpp"

#include <hdf5.h>

#include <stdexcept>

#include "common/hdf5_section.hpp"
#include "server/json_text.hpp"

namespace millkin::server {

namespace {

// HDF5 identifiers closed by scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const char* what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error(std::string("HDF5 ") + what + " failed");
  }
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("HDF5 ") + what + " failed");
}

Handle string_type(std::size_t length) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(t, length == 0 ? 1 : length), "H5Tset_size");
  check(H5Tset_strpad(t, H5T_STR_NULLPAD), "H5Tset_strpad");
  return t;
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  Handle type = string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle attr(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "H5Acreate2");
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr, type, padded.data()), "H5Awrite");
}

// Strings longer than an attribute allows (64 KiB) go in a dataset.
void write_string_dataset(hid_t file, const char* name, const std::string& value) {
  Handle type = string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle set(H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, "H5Dcreate2");
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()), "H5Dwrite");
}

void write_array(hid_t file, hid_t link_props, const ResultArray& a) {
  std::vector<hsize_t> dims(a.shape.begin(), a.shape.end());
  if (dims.empty()) dims.push_back(a.values.size());
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count != a.values.size())
    throw std::runtime_error("result array '" + a.name + "': shape holds " + std::to_string(count) +
                             " values but the array has " + std::to_string(a.values.size()));
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "H5Screate_simple");
  Handle set(H5Dcreate2(file, a.name.c_str(), H5T_IEEE_F64LE, space, link_props, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose, "H5Dcreate2");
  if (!a.values.empty())
    check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.values.data()), "H5Dwrite");
  write_string_attribute(set, "units", a.units);
  write_string_attribute(set, "description", a.description);
  for (const auto& [name, value] : a.attributes) write_string_attribute(set, name.c_str(), value);
}

}  // namespace

void write_result_file(const std::filesystem::path& path, const ProcessResult& result,
                       const ResultProvenance& p) {
  std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  try {
    const Hdf5Section hdf5;  // serialised with every other HDF5 user when the library is not thread-safe
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "H5Fcreate");
    Handle link_props(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "H5Pcreate");
    check(H5Pset_create_intermediate_group(link_props, 1), "H5Pset_create_intermediate_group");
    write_string_attribute(file, "job_id", p.job_id);
    write_string_attribute(file, "process", p.process);
    write_string_attribute(file, "engine_version", p.engine_version);
    write_string_attribute(file, "input_hash", p.input_hash);
    write_string_dataset(file, "/spec_json", p.spec);
    write_string_dataset(file, "/summary_json", to_json_text(result.summary));
    for (const auto& a : result.arrays) write_array(file, link_props, a);
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
  } catch (...) {
    std::filesystem::remove(tmp);
    throw;
  }
  std::filesystem::rename(tmp, path);
}

nlohmann::json describe_arrays(const ProcessResult& result) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& a : result.arrays) {
    std::vector<std::size_t> shape = a.shape;
    if (shape.empty()) shape.push_back(a.values.size());
    out.push_back({{"name", a.name}, {"shape", shape}, {"units", a.units}, {"description", a.description}});
  }
  return out;
}

}  // namespace millkin::server
