#pragma once
// What every process (pbm, dem-impact, study) returns: a JSON summary and named bulk arrays.
// The server stores the summary in SQLite/JSON and the arrays in one HDF5 file per job.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace millkin {

struct ResultArray {
  std::string name;                 // HDF5 dataset path, e.g. "pbm/mass_fraction"
  std::vector<std::size_t> shape;   // row-major; product equals values.size()
  std::vector<double> values;
  std::string units;                // stored as an attribute, e.g. "1", "m", "s"
  std::string description;          // stored as an attribute
  std::vector<std::pair<std::string, std::string>> attributes = {};  // further string attributes (name, value)
};

struct ProcessResult {
  nlohmann::json summary;           // everything a user reads; small
  std::vector<ResultArray> arrays;  // everything bulky
};

}  // namespace millkin
