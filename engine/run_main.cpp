// millkin-run: runs one spec offline through the process registry, without the server.
//   millkin-run PROCESS SPEC.json [--json OUT.json | --json -] [--result OUT.json] [--quiet] [--slurm-* ...]
// Prints the process's readable table; writes the full JSON summary where asked, and with --result the
// summary and every bulk array (common/process_result_json.hpp: what the server's Slurm executor collects). The --slurm-* flags are
// this host's Slurm (common/host_config.hpp): a spec may choose "kind": "slurm" but never say what runs.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/host_config.hpp"
#include "common/process_result_json.hpp"
#include "common/validation.hpp"
#include "processes.hpp"

namespace {

int usage() {
  std::cerr << "usage: millkin-run PROCESS SPEC.json [--json OUT.json|-] [--result OUT.json] [--quiet]\n"
               "         [--slurm-sbatch PATH] [--slurm-squeue PATH] [--slurm-scancel PATH]\n"
               "         [--slurm-millkin-run PATH] [--slurm-work-root DIR] [--slurm-partition NAME]\n"
               "  the Slurm executor of a study (\"executor\": {\"kind\": \"slurm\"}) runs `PATH --parsable`, squeue and\n"
               "  scancel (default: from PATH); array tasks run --slurm-millkin-run (default: this program) in a\n"
               "  directory of their own inside --slurm-work-root (default: ./study-slurm)\n"
               "  processes:";
  for (const auto& p : millkin::processes()) std::cerr << " " << p.id;
  std::cerr << "\n";
  return 2;
}

// The offline runner offers Slurm by default: it runs as its user, on a machine that user chose.
millkin::SlurmHost default_slurm_host() {
  millkin::SlurmHost h;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);  // the same build on the nodes
  if (!ec) h.millkin_run = self.string();
  h.work_root = "study-slurm";
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const std::string process_id = argv[1];
  const std::string spec_path = argv[2];
  std::string json_out, result_out;
  bool quiet = false;
  millkin::SlurmHost slurm = default_slurm_host();
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    const bool has_value = a + 1 < argc;
    if (arg == "--json" && has_value) json_out = argv[++a];
    else if (arg == "--result" && has_value) result_out = argv[++a];
    else if (arg == "--quiet") quiet = true;
    else if (arg == "--slurm-sbatch" && has_value) slurm.submit = {argv[++a], "--parsable"};
    else if (arg == "--slurm-squeue" && has_value) slurm.queue = {argv[++a]};
    else if (arg == "--slurm-scancel" && has_value) slurm.cancel = {argv[++a]};
    else if (arg == "--slurm-millkin-run" && has_value) slurm.millkin_run = argv[++a];
    else if (arg == "--slurm-work-root" && has_value) slurm.work_root = argv[++a];
    else if (arg == "--slurm-partition" && has_value) slurm.default_partition = argv[++a];
    else return usage();
  }
  millkin::set_host_config({std::move(slurm), /*spec_paths=*/true});
  const millkin::ProcessInfo* process = millkin::find_process(process_id);
  if (!process) {
    std::cerr << "millkin-run: unknown process '" << process_id << "'\n";
    return usage();
  }
  std::ifstream in(spec_path);
  if (!in) {
    std::cerr << "millkin-run: cannot read " << spec_path << "\n";
    return 2;
  }
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    std::cerr << "millkin-run: " << spec_path << " is not valid JSON: " << e.what() << "\n";
    return 2;
  }
  try {
    process->validate(spec);
    millkin::JobContext ctx;
    if (!quiet)
      ctx = millkin::JobContext(
          [](double f, std::string_view msg) {
            std::fprintf(stderr, "\r[%5.1f%%] %-60.60s", 100.0 * f, std::string(msg).c_str());
            if (f >= 1.0) std::fputc('\n', stderr);
          },
          nullptr);
    const millkin::ProcessResult result = process->run(spec, ctx);
    if (!quiet) std::fputc('\n', stderr);
    if (json_out == "-") {
      std::cout << result.summary.dump(2) << "\n";
    } else {
      std::cout << process->text_report(result);
      if (!json_out.empty()) std::ofstream(json_out) << result.summary.dump(2) << "\n";
    }
    if (!result_out.empty()) millkin::write_process_result_file(result_out, result);
  } catch (const millkin::ValidationError& e) {
    std::cerr << "millkin-run: invalid spec\n";
    for (const auto& f : e.errors()) std::cerr << "  " << f.pointer << ": " << f.reason << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "millkin-run: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
