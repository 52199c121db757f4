#include "output.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>

namespace millkin::client {

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Built in place: GCC 12 warns falsely (-Wrestrict) on the `a + "/" + b` form.
std::string child(const std::string& at, const std::string& token) {
  std::string out = at;
  out += '/';
  out += token;
  return out;
}

std::string str(const nlohmann::json& j, const char* key) { return j.contains(key) ? j.at(key).get<std::string>() : "-"; }

}  // namespace

void print_job_line(std::ostream& out, const nlohmann::json& j) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-32s  %-10s  %-10s  %3d%%  %-24s  %s", str(j, "jobID").c_str(),
                str(j, "processID").c_str(), str(j, "status").c_str(), j.value("progress", 0), str(j, "created").c_str(),
                j.value("message", "").c_str());
  out << buf << "\n";
}

void print_job_table(std::ostream& out, const nlohmann::json& jobs) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-32s  %-10s  %-10s  %4s  %-24s  %s", "JOB", "PROCESS", "STATUS", "PROG", "CREATED",
                "MESSAGE");
  out << buf << "\n";
  for (const auto& j : jobs) print_job_line(out, j);
}

void print_job_detail(std::ostream& out, const nlohmann::json& j) {
  for (const char* k : {"jobID", "processID", "status", "message", "created", "started", "finished", "engineVersion",
                        "inputHash", "reusedFrom"})
    if (j.contains(k)) out << k << ": " << j.at(k).get<std::string>() << "\n";
  out << "progress: " << j.value("progress", 0) << "%\nattempts: " << j.value("attempts", 0) << "\n";
}

void write_flat_csv(std::ostream& out, const nlohmann::json& value) {
  out << "pointer,value\n";
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& v,
                                                                            const std::string& at) {
    if (v.is_object()) {
      for (const auto& [k, x] : v.items()) walk(x, child(at, k));
    } else if (v.is_array()) {
      for (std::size_t i = 0; i < v.size(); ++i) walk(v[i], child(at, std::to_string(i)));
    } else {
      out << csv_field(at) << "," << csv_field(v.is_string() ? v.get<std::string>() : v.dump()) << "\n";
    }
  };
  walk(value, "");
}

std::string progress_line(const nlohmann::json& job, int width) {
  const int p = std::clamp(job.value("progress", 0), 0, 100);
  const int filled = p * width / 100;
  std::string bar(static_cast<std::size_t>(width + 2), '.');
  bar.front() = '[';
  bar.back() = ']';
  for (int i = 1; i <= filled; ++i) bar[static_cast<std::size_t>(i)] = '#';
  char buf[64];
  std::snprintf(buf, sizeof buf, " %3d%% %-10s ", p, job.value("status", "").c_str());
  std::string msg = job.value("message", "");
  if (msg.size() > 40) msg = msg.substr(0, 37) + "...";
  return bar + buf + msg;
}

}  // namespace millkin::client
