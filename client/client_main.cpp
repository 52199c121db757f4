// millkin: the command-line client of the millkin job service.
//   millkin [--server URL] [--token T] processes | submit | list | status | wait | results | download | cancel | health
// Exit codes: see exit_codes.hpp (also in --help).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "api_client.hpp"
#include "output.hpp"
#include "server/checksum.hpp"

namespace millkin::client {

namespace {

constexpr const char* kExitCodesHelp =
    "Exit codes: 0 ok; 1 job failed or dismissed; 2 usage; 3 invalid input (400/413/415/422); "
    "4 not found (404/410); 5 server unreachable; 6 unauthorized (401); 7 server busy or error (503/5xx); "
    "8 wait timed out; 9 local file error.";

std::string read_spec(const std::string& file) {
  std::stringstream s;
  if (file == "-") {
    s << std::cin.rdbuf();
  } else {
    std::ifstream in(file);
    if (!in) throw ClientError(kLocalFile, "cannot read the spec file " + file);
    s << in.rdbuf();
  }
  try {
    const nlohmann::json parsed = nlohmann::json::parse(s.str());  // refuse locally what the server would refuse
    (void)parsed;
  } catch (const nlohmann::json::parse_error& e) {
    throw ClientError(kInvalidInput, file + " is not valid JSON: " + e.what());
  }
  return s.str();
}

bool finished(const nlohmann::json& j) {
  const std::string s = j.value("status", "");
  return s == "successful" || s == "failed" || (s == "dismissed" && j.contains("finished"));
}

// Polls until the job ends; draws a progress bar on a terminal. Returns the last status.
nlohmann::json wait_for(ApiClient& api, const std::string& id, double timeout_s, bool quiet) {
  const bool tty = isatty(STDERR_FILENO) && !quiet;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string last_status;
  while (true) {
    const nlohmann::json j = api.get_json("/jobs/" + id);
    if (tty) {
      std::cerr << "\r" << progress_line(j) << "\033[K" << std::flush;
    } else if (!quiet && j.value("status", "") != last_status) {
      std::cerr << "job " << id << ": " << j.value("status", "") << "\n";
    }
    last_status = j.value("status", "");
    if (finished(j)) {
      if (tty) std::cerr << "\n";
      return j;
    }
    if (timeout_s > 0 && std::chrono::steady_clock::now() > deadline) {
      if (tty) std::cerr << "\n";
      throw ClientError(kTimedOut, "job " + id + " is still " + last_status + " after " +
                                       std::to_string(static_cast<int>(timeout_s)) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

int end_state_code(const nlohmann::json& j) {
  if (j.value("status", "") == "successful") return kOk;
  std::cerr << "millkin: job " << j.value("jobID", "") << " " << j.value("status", "") << ": "
            << j.value("message", "") << "\n";
  return kJobUnsuccessful;
}

void print_results(ApiClient& api, const std::string& id, const std::string& format, const std::string& output) {
  std::ofstream file;
  if (!output.empty()) {
    file.open(output);
    if (!file) throw ClientError(kLocalFile, "cannot write " + output);
  }
  std::ostream& out = output.empty() ? std::cout : file;
  if (format == "text") {
    out << api.get_text("/jobs/" + id + "/results?f=text");
    return;
  }
  const nlohmann::json r = api.get_json("/jobs/" + id + "/results");
  if (format == "csv") write_flat_csv(out, r.at("summary"));
  else out << r.dump(2) << "\n";
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{"millkin: submit, follow and fetch millkin simulation jobs"};
  app.footer(kExitCodesHelp);
  app.require_subcommand(1);
  std::string server = "http://127.0.0.1:8080", token;
  app.add_option("--server", server, "server URL (or env MILLKIN_SERVER)")->envname("MILLKIN_SERVER")->capture_default_str();
  app.add_option("--token", token, "bearer token for submit and cancel (or env MILLKIN_TOKEN)")->envname("MILLKIN_TOKEN");

  auto* processes = app.add_subcommand("processes", "list the processes the server runs");
  auto* health = app.add_subcommand("health", "check that the server answers");

  std::string process, spec_file, key;
  bool wait_after = false, no_reuse = false, quiet = false;
  double timeout_s = 0;
  std::string format = "json", output;
  auto* submit = app.add_subcommand("submit", "submit a spec (pbm, dem-impact) or a study file; prints the job id");
  submit->add_option("process", process, "process id: pbm, dem-impact, study")->required();
  submit->add_option("spec", spec_file, "spec JSON file, or - for stdin")->required();
  submit->add_option("--idempotency-key", key, "retrying with the same key never creates a second job");
  submit->add_flag("--no-reuse", no_reuse, "run even if an identical spec has stored results");
  submit->add_flag("--wait", wait_after, "wait for the job and print its results");
  submit->add_option("--format", format, "with --wait: json, csv or text")->check(CLI::IsMember({"json", "csv", "text"}));
  submit->add_flag("--quiet", quiet, "no progress output");
  bool estimate_only = false;
  submit->add_flag("--estimate", estimate_only, "validate only: print what the job would cost (particles, steps, memory, CPU s); submit nothing");

  std::string status_filter, process_filter;
  int limit = 50;
  bool all = false;
  auto* list = app.add_subcommand("list", "list jobs");
  list->add_option("--status", status_filter, "accepted, running, successful, failed or dismissed");
  list->add_option("--process", process_filter, "only this process");
  list->add_option("--limit", limit, "jobs per page")->check(CLI::Range(1, 1000))->capture_default_str();
  list->add_flag("--all", all, "follow the next links through every page");

  std::string job;
  bool as_json = false;
  auto* status = app.add_subcommand("status", "show one job");
  status->add_option("job", job, "job id")->required();
  status->add_flag("--json", as_json, "print the status document as JSON");

  auto* wait = app.add_subcommand("wait", "wait for a job to end, with a progress bar; exit code tells how it ended");
  wait->add_option("job", job, "job id")->required();
  wait->add_option("--timeout", timeout_s, "give up after this many seconds (0: never)");
  wait->add_flag("--quiet", quiet, "no progress output");

  auto* results = app.add_subcommand("results", "print a successful job's results");
  results->add_option("job", job, "job id")->required();
  results->add_option("--format", format,
                       "json (the results document), csv (pointer,value rows of the summary) or text (the process's report)")
      ->check(CLI::IsMember({"json", "csv", "text"}))->capture_default_str();
  results->add_option("-o,--output", output, "write to this file instead of stdout");

  auto* download = app.add_subcommand("download", "download a job's result arrays as HDF5");
  download->add_option("job", job, "job id")->required();
  download->add_option("-o,--output", output, "file to write (default: JOB.h5)");

  auto* cancel = app.add_subcommand("cancel", "cancel a queued or running job, or dismiss a finished one");
  cancel->add_option("job", job, "job id")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }

  try {
    ApiClient api(server, token);
    if (*health) {
      const auto h = api.get_json("/health");
      std::cout << "ok: engine " << h.value("engineVersion", "") << ", " << h.value("workers", 0) << " workers, "
                << h.value("queued", 0) << " queued, " << h.value("running", 0) << " running\n";
    } else if (*processes) {
      for (const auto& p : api.get_json("/processes").at("processes"))
        std::cout << p.value("id", "") << "\t" << p.value("title", "") << "\n";
    } else if (*submit && estimate_only) {
      std::cout << api.estimate(process, read_spec(spec_file)).dump(2) << "\n";
      return kOk;
    } else if (*submit) {
      const nlohmann::json j = api.submit(process, read_spec(spec_file), key, !no_reuse);
      const std::string id = j.at("jobID");
      if (!wait_after) {
        std::cout << id << "\n";
        return kOk;
      }
      std::cerr << "submitted job " << id << "\n";
      const nlohmann::json end = wait_for(api, id, timeout_s, quiet);
      const int rc = end_state_code(end);
      if (rc == kOk) print_results(api, id, format, "");
      return rc;
    } else if (*list) {
      std::string path = "/jobs?limit=" + std::to_string(limit);
      if (!status_filter.empty()) path += "&status=" + status_filter;
      if (!process_filter.empty()) path += "&process=" + process_filter;
      bool header = true;
      while (!path.empty()) {
        const auto page = api.get_json(path);
        if (header) print_job_table(std::cout, page.at("jobs"));
        else for (const auto& j : page.at("jobs")) print_job_line(std::cout, j);
        header = false;
        path.clear();
        if (all)
          for (const auto& l : page.at("links"))
            if (l.value("rel", "") == "next") path = l.value("href", "");
      }
    } else if (*status) {
      const auto j = api.get_json("/jobs/" + job);
      if (as_json) std::cout << j.dump(2) << "\n";
      else print_job_detail(std::cout, j);
    } else if (*wait) {
      return end_state_code(wait_for(api, job, timeout_s, quiet));
    } else if (*results) {
      print_results(api, job, format, output);
    } else if (*download) {
      if (output.empty()) output = job + ".h5";
      const std::string expected = api.download(job, output);
      const std::string got = millkin::server::file_checksum(output);
      if (!expected.empty() && got != expected)
        throw ClientError(kServerError, "downloaded " + output + " but its checksum " + got + " is not the server's " + expected);
      std::cout << output << " (" << got << ")\n";
    } else if (*cancel) {
      const auto j = api.cancel(job);
      std::cout << job << ": " << j.value("status", "") << " (" << j.value("message", "") << ")\n";
    }
  } catch (const ClientError& e) {
    std::cerr << "millkin: " << e.what() << "\n";
    return e.code();
  } catch (const std::exception& e) {
    std::cerr << "millkin: unexpected answer: " << e.what() << "\n";
    return kServerError;
  }
  return kOk;
}

}  // namespace millkin::client

int main(int argc, char** argv) { return millkin::client::run(argc, argv); }
