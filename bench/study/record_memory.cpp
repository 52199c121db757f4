// record-memory: what one impact record costs in memory on its way through a study, by stage.
//
//   record-memory [EVENTS] [PARTICLES]       (defaults: the paper-scale 1 mm mono, 1,370,000 and 22,900)
//
// A synthetic record of that size (random values, one class; the event count is what matters) is built in a
// child process per stage, so each stage's peak resident size (getrusage ru_maxrss) is its own:
//   record   the record alone (events × sizeof(ContactEvent) plus the particle arrays);
//   reduce   the record, then what the study keeps of it (breakage rate, energy balance, BedAnalysis digest);
//   store    the record, then its copy into the impact cache (study/impact_cache.hpp's format);
//   find     a cached record read back (no record built first).
// Peak resident counts the process's start-up too (a few MB), so read differences between rows.
// Also prints the size of the cache file the store stage wrote.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "breakage/energy_balance.hpp"
#include "breakage/impact_breakage_rate.hpp"
#include "study/bed_analysis.hpp"
#include "study/impact_cache.hpp"

namespace {

using namespace millkin;

dem::ImpactRecord synthetic_record(std::size_t events, std::size_t particles) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  dem::ImpactRecord r;
  r.particle_diameter.assign(particles, 1e-3);
  r.particle_mass.assign(particles, 1.3e-6);
  r.particle_class.assign(particles, 0);
  r.class_diameter = {1e-3};
  r.class_compliance = {1.5e-9};
  r.ball_compliance = r.plate_compliance = r.wall_compliance = 4.3e-10;
  r.ball_mass = 0.11;
  r.ball_impact_speed = 3.0;
  r.simulated_time = 0.01;
  r.events.resize(events);
  for (std::size_t k = 0; k < events; ++k) {
    dem::ContactEvent& e = r.events[k];
    e.kind = dem::ContactKind::ParticleParticle;
    e.a = static_cast<std::int32_t>(k % particles);
    e.b = static_cast<std::int32_t>((k * 7 + 1) % particles);
    e.class_a = e.class_b = 0;
    e.t_first = 0.01 * u(rng), e.duration = 1e-5 * u(rng), e.v_n = u(rng), e.m_eff = 6.5e-7;
    e.f_n_max = u(rng), e.overlap_max = 1e-6 * u(rng), e.elastic_work_max = 1e-7 * u(rng);
    e.energy_dissipated = 1e-7 * u(rng);
  }
  return r;
}

double peak_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kB on Linux
}

nlohmann::json scene() { return {{"bench", "record-memory"}}; }

// Runs one stage in a child; returns the child's peak resident size in MB (negative on failure).
template <class Stage>
double in_child(Stage stage) {
  int pipefd[2];
  if (pipe(pipefd) != 0) return -1.0;
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipefd[0]);
    stage();
    const double mb = peak_mb();
    (void)!write(pipefd[1], &mb, sizeof mb);
    _exit(0);
  }
  close(pipefd[1]);
  double mb = -1.0;
  if (read(pipefd[0], &mb, sizeof mb) != sizeof mb) mb = -1.0;
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? mb : -1.0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t events = argc > 1 ? std::stoul(argv[1]) : 1370000;
  const std::size_t particles = argc > 2 ? std::stoul(argv[2]) : 22900;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("record-memory-" + std::to_string(getpid()));
  const study::ImpactCache cache(dir.string(), "record-memory bench");
  const breakage::BreakageModel model;

  const double start = in_child([] {});
  const double record = in_child([&] { volatile auto n = synthetic_record(events, particles).events.size(); (void)n; });
  const double reduce = in_child([&] {
    auto r = synthetic_record(events, particles);
    const auto rate = breakage::impact_breakage(r, model);
    const auto balance = breakage::energy_balance(r, model.energy);
    const auto digest = study::digest_impact(r, rate, model.energy);
    volatile double keep = balance.collision_energy + digest.ball_energy;
    (void)keep;
  });
  const double store = in_child([&] { cache.store(scene(), synthetic_record(events, particles)); });
  const double find = in_child([&] {
    if (!cache.find(scene())) _exit(1);
  });
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(cache.path_of(scene()), ec);
  const double file_mb = ec ? -1.0 : file_bytes / 1048576.0;
  std::filesystem::remove_all(dir, ec);

  const double nominal = (events * sizeof(dem::ContactEvent) + particles * (2 * sizeof(double) + sizeof(std::int32_t))) / 1048576.0;
  std::printf("record of %zu events and %zu particles: %.0f MB of data (sizeof(ContactEvent) = %zu)\n", events, particles,
              nominal, sizeof(dem::ContactEvent));
  std::printf("cache file: %.0f MB (%.1f bytes an event)\n", file_mb, file_mb * 1048576.0 / double(events));
  std::printf("| stage | peak resident MB | above the empty process |\n|---|---:|---:|\n");
  for (const auto& [name, mb] : {std::pair{"empty process", start}, {"record", record}, {"record + reduce", reduce},
                                 {"record + cache store", store}, {"cache find", find}})
    std::printf("| %s | %.0f | %.0f |\n", name, mb, mb - start);
  return record < 0 || reduce < 0 || store < 0 || find < 0;
}
