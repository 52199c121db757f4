#include "common/process_result_json.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace millkin {

namespace {

nlohmann::json value_to_json(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return v;
}

double value_from_json(const nlohmann::json& v, const std::string& where) {
  if (v.is_number()) return v.get<double>();
  if (v == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (v == "Infinity") return std::numeric_limits<double>::infinity();
  if (v == "-Infinity") return -std::numeric_limits<double>::infinity();
  throw std::invalid_argument(where + " holds " + v.dump() + ", not a number");
}

const nlohmann::json& member(const nlohmann::json& object, const char* name, const std::string& where) {
  if (!object.is_object() || !object.contains(name)) throw std::invalid_argument(where + " has no '" + name + "'");
  return object.at(name);
}

std::string text_member(const nlohmann::json& object, const char* name, const std::string& where) {
  const auto& v = member(object, name, where);
  if (!v.is_string()) throw std::invalid_argument(where + "/" + name + " is not a string");
  return v.get<std::string>();
}

}  // namespace

nlohmann::json process_result_to_json(const ProcessResult& result) {
  nlohmann::json arrays = nlohmann::json::array();
  for (const auto& a : result.arrays) {
    nlohmann::json values = nlohmann::json::array();
    for (const double v : a.values) values.push_back(value_to_json(v));
    arrays.push_back({{"name", a.name}, {"shape", a.shape}, {"units", a.units}, {"description", a.description},
                      {"values", std::move(values)}});
  }
  return {{"summary", result.summary}, {"arrays", std::move(arrays)}};
}

ProcessResult process_result_from_json(const nlohmann::json& document) {
  ProcessResult r;
  r.summary = member(document, "summary", "result");
  const auto& arrays = member(document, "arrays", "result");
  if (!arrays.is_array()) throw std::invalid_argument("result/arrays is not an array");
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const std::string where = "result/arrays/" + std::to_string(i);
    const auto& a = arrays[i];
    ResultArray out;
    out.name = text_member(a, "name", where);
    out.units = text_member(a, "units", where);
    out.description = text_member(a, "description", where);
    const auto& shape = member(a, "shape", where);
    if (!shape.is_array()) throw std::invalid_argument(where + "/shape is not an array");
    for (const auto& d : shape) {
      if (!d.is_number_unsigned()) throw std::invalid_argument(where + "/shape holds " + d.dump() + ", not a size");
      out.shape.push_back(d.get<std::size_t>());
    }
    const auto& values = member(a, "values", where);
    if (!values.is_array()) throw std::invalid_argument(where + "/values is not an array");
    out.values.reserve(values.size());
    for (const auto& v : values) out.values.push_back(value_from_json(v, where + "/values"));
    r.arrays.push_back(std::move(out));
  }
  return r;
}

void write_process_result_file(const std::filesystem::path& path, const ProcessResult& result) {
  const std::filesystem::path part = path.string() + ".part";
  {
    std::ofstream out(part);
    out << process_result_to_json(result).dump() << "\n";
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + part.string());
  }
  std::filesystem::rename(part, path);
}

}  // namespace millkin
