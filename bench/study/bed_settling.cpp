// bed-settling: cost and packing of bed preparation for one bed of a study, per settle variant and seed.
//
//   bed-settling STUDY.json --fractions 0.5,0.5 [--fidelity draft] [--seeds 1,2,3]
//                [--variant NAME:INSERTION_SOLID_FRACTION:STIFFNESS_SCALE[:REST_SPEED[:CONTACT_FRACTION_SCALE]] ...]
//                [--impact]
//
// The scene is the study's own (study::dem_scene_for, so softening, lateral scale and materials are the
// preset's) with bed.seed and bed.settle replaced. Per row: particles, seconds of insertion and of
// settling (process CPU time: run with OMP_NUM_THREADS=1 for one-core figures), simulated settle time (softened phase + relaxation), steps, rest state, and the packing
// (height, solid fraction, coordination, max overlap). --impact also times one impact on the settled bed.
// Prints a markdown table, then the per-variant means; nothing is cached.
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/impact.hpp"
#include "dem/time_step.hpp"
#include "study/dem_scene.hpp"
#include "study/study_spec.hpp"

namespace {

// Process CPU seconds: with OMP_NUM_THREADS=1 the one-core cost, whatever the machine's load.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);) out.push_back(item);
  return out;
}

struct Variant {
  std::string name;
  double insertion_solid_fraction;
  double stiffness_scale;
  double rest_speed;  // m/s
  double contact_fraction_scale;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace millkin;
  if (argc < 2) {
    std::cerr << "usage: bed-settling STUDY.json --fractions a,b[,c] [--fidelity NAME] [--seeds 1,2] "
                 "[--variant NAME:INSERT:SCALE[:REST_SPEED[:CONTACT_FRACTION_SCALE]] ...] [--impact]\n";
    return 2;
  }
  try {
    std::ifstream in(argv[1]);
    nlohmann::json spec_json = nlohmann::json::parse(in);
    std::vector<double> fractions;
    std::vector<std::uint64_t> seeds = {1, 2, 3};
    std::vector<Variant> variants;
    bool impact = false;
    for (int a = 2; a < argc; ++a) {
      const std::string arg = argv[a];
      auto value = [&]() -> std::string {
        if (a + 1 >= argc) throw std::runtime_error(arg + " needs a value");
        return argv[++a];
      };
      if (arg == "--fractions") {
        for (const auto& f : split(value(), ',')) fractions.push_back(std::stod(f));
      } else if (arg == "--fidelity") {
        spec_json["dem"]["fidelity"] = value();
      } else if (arg == "--seeds") {
        seeds.clear();
        for (const auto& s : split(value(), ',')) seeds.push_back(std::stoull(s));
      } else if (arg == "--variant") {
        const auto f = split(value(), ':');
        if (f.size() < 3 || f.size() > 5)
          throw std::runtime_error(
              "--variant NAME:INSERTION_SOLID_FRACTION:STIFFNESS_SCALE[:REST_SPEED[:CONTACT_FRACTION_SCALE]]");
        const dem::SettleSpec def;
        variants.push_back({f[0], std::stod(f[1]), std::stod(f[2]), f.size() >= 4 ? std::stod(f[3]) : def.rest_speed,
                            f.size() == 5 ? std::stod(f[4]) : def.contact_fraction_scale});
      } else if (arg == "--impact") {
        impact = true;
      } else {
        throw std::runtime_error("unknown argument " + arg);
      }
    }
    if (variants.empty()) {
      const dem::SettleSpec def;
      variants.push_back({"default", def.insertion_solid_fraction, def.stiffness_scale, def.rest_speed,
                          def.contact_fraction_scale});
    }
    spec_json.erase("executor");
    const study::StudySpec spec = study::parse_study_spec(spec_json);
    if (fractions.size() != spec.class_diameters.size())
      throw std::runtime_error("--fractions needs one mass fraction per class of the study");
    study::BedSpec bed;
    bed.name = "bench";
    bed.family = study::BedFamily::Polydisperse;
    bed.mass_fractions = fractions;

    std::printf("| variant | seed | particles | insert CPU s | settle CPU s | simulated s (soft + relax) | steps | dt µs: impact, soft, relax "
                "| at rest | rms v m/s | max v m/s | height mm | solid fraction | coordination | max overlap µm |%s\n",
                impact ? " impact CPU s | impact steps |" : "");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|%s\n", impact ? "---|---|" : "");
    struct Sum {
      double settle = 0, sim = 0, height = 0, phi = 0, z = 0, overlap = 0;
      int n = 0;
    };
    std::map<std::string, Sum> sums;
    for (const auto& v : variants)
      for (const auto seed : seeds) {
        nlohmann::json scene_json = study::dem_scene_for(spec, bed, 0, 0);
        scene_json["bed"]["seed"] = seed;
        scene_json["bed"]["cache"] = false;
        scene_json["bed"]["settle"] = {{"insertion_solid_fraction", v.insertion_solid_fraction},
                                       {"stiffness_scale", v.stiffness_scale},
                                       {"rest_speed", v.rest_speed},
                                       {"contact_fraction_scale", v.contact_fraction_scale}};
        const dem::Scene scene = dem::parse_scene(scene_json);
        const double dt = dem::choose_time_step(scene, dem::scene_time_step_limit(scene));
        double t0 = cpu_seconds();
        dem::BedParticles loose = dem::insert_random(scene);
        const double insert_s = (cpu_seconds() - t0);
        t0 = cpu_seconds();
        const dem::SettleResult r = dem::settle_bed(scene, std::move(loose), dt, {});
        const double settle_s = (cpu_seconds() - t0);
        const dem::PackingStatistics p = dem::packing_statistics(scene, r.bed);
        std::printf("| %s | %llu | %zu | %.2f | %.1f | %.4f (%.4f + %.4f) | %lld | %.3f, %.3f, %.3f | %s | %.1e | %.1e | %.3f | %.4f | %.3f | %.2f |",
                    v.name.c_str(), static_cast<unsigned long long>(seed), p.particles, insert_s, settle_s,
                    r.simulated_time, r.soft_time, r.simulated_time - r.soft_time, static_cast<long long>(r.steps),
                    1e6 * dt, 1e6 * r.time_steps.softened, 1e6 * r.time_steps.relax, r.at_rest ? "yes" : "no", r.rms_speed, r.max_speed, 1e3 * p.height, p.solid_fraction,
                    p.coordination, 1e6 * p.max_overlap);
        if (impact) {
          t0 = cpu_seconds();
          const dem::ImpactResult ir = dem::run_impact(scene, r.bed, dt, {});
          std::printf(" %.1f | %lld |", (cpu_seconds() - t0), static_cast<long long>(ir.performance.steps));
        }
        std::printf("\n");
        std::fflush(stdout);
        Sum& s = sums[v.name];
        s.settle += settle_s, s.sim += r.simulated_time, s.height += p.height, s.phi += p.solid_fraction;
        s.z += p.coordination, s.overlap += p.max_overlap, ++s.n;
      }
    std::printf("\n| variant (mean over seeds) | settle CPU s | simulated s | height mm | solid fraction | coordination | max overlap µm |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const auto& v : variants) {
      const Sum& s = sums[v.name];
      const double n = s.n;
      std::printf("| %s | %.1f | %.4f | %.3f | %.4f | %.3f | %.2f |\n", v.name.c_str(), s.settle / n, s.sim / n,
                  1e3 * s.height / n, s.phi / n, s.z / n, 1e6 * s.overlap / n);
    }
  } catch (const millkin::ValidationError& e) {
    for (const auto& f : e.errors()) std::cerr << f.pointer << ": " << f.reason << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
