#pragma once
// Bed preparation: random non-overlapping insertion above the plate, settling under gravity until at
// rest (deterministic for a seed, on any thread count), and a cache of settled beds in HDF5 keyed by a hash
// of everything that defines the bed, so impacts at other speeds or points reuse it.
#include <string>

#include "common/job_context.hpp"
#include "common/validation.hpp"
#include "dem/scene.hpp"
#include "dem/setup.hpp"

namespace millkin::dem {

// Plain text: '#' comment lines, then "x y z radius class" per particle (SI). Throws runtime_error naming
// the line; classes must be < n_classes.
BedParticles load_bed_text(const std::string& path, std::size_t n_classes);
void save_bed_text(const std::string& path, const BedParticles& bed);

// Particle counts per class from mass fractions and the bed mass or height (or the given counts).
std::vector<std::int64_t> class_counts(const Scene& scene);

// What a bed costs before anything is allocated: its particles and the memory the simulation will hold
// for them. kBytesPerParticle is the RSS growth per particle measured by
// Memory.TwoHundredThousandParticlesFitAndStep (200k particles, events on; docs/dem.md).
inline constexpr std::int64_t kMaxParticles = 2'000'000;  // ≈ 2.3 GB: a 2-core, 24 GB server runs a few at once
inline constexpr double kBytesPerParticle = 1126.0;
struct BedEstimate {
  std::int64_t particles = 0;
  double memory_bytes = 0.0;
};
BedEstimate estimate_bed(const Scene& scene);
// Adds an error at /bed (with the estimate and the limit) when the bed would hold more than kMaxParticles.
void check_bed_size(const Scene& scene, FieldErrors& errors);

// A copy of the scene with every material's E (and a linear model's k_n) scaled: a softer bed settles
// with a longer time step; the packing is then relaxed at the scene's own stiffness.
Scene softened_scene(const Scene& scene, double scale);

// Random sequential insertion without overlaps in a loose box above the plate.
BedParticles insert_random(const Scene& scene, const JobContext& ctx = {});

// The steps a bed settles at (issue 12 §3). No ball is present while a bed settles: its fastest collision is
// a particle landing from the top of the loose bed at v = sqrt(2 g top), not the ball's impact speed that sets
// dt, and a contact-limited step grows as v^(-1/5) (Hertz). Each phase runs at the same fraction of its own
// limit at that speed as dt is of the scene's limit: the softened phase at the softened stiffness, the
// relaxation at the scene's (each limit the smaller of Rayleigh's and the contact's at that speed, the
// contact's fraction times settle.contact_fraction_scale).
struct SettleTimeSteps {
  double fall_speed = 0.0;  // m/s
  double softened = 0.0;    // s, the fall and first rest (at E x settle.stiffness_scale)
  double relax = 0.0;       // s, the relaxation at the scene's E (= softened without softening)
};
SettleTimeSteps settle_time_steps(const Scene& scene, double dt, double top);

struct SettleResult {
  BedParticles bed;
  bool at_rest = false;
  double simulated_time = 0.0;  // s, both phases
  std::int64_t steps = 0;       // both phases
  double soft_time = 0.0;       // s and steps of the softened phase (0 without softening)
  std::int64_t soft_steps = 0;
  double rms_speed = 0.0;       // m/s at the end, at the scene's stiffness
  double max_speed = 0.0;       // m/s, fastest particle at the end
  SettleTimeSteps time_steps;   // what each phase ran at
};
// Settles `loose` under gravity at the scene's stiffness until at rest (settle.rest_speed after the
// free-fall time, or settle.max_time). With settle.stiffness_scale < 1 the fall and rest run with E x scale
// (longer dt), then the packing relaxes at the scene's E until at rest again; the steps from dt by
// settle_time_steps.
SettleResult settle_bed(const Scene& scene, BedParticles loose, double dt, const JobContext& ctx);

// What a packing looks like: height = 2 x the mean particle centre height (exact for a uniform bed),
// solid fraction over that height, mean particle-particle coordination (contacts with overlap > 0),
// largest overlap of any contact including the plate (m). O(n^2): for checks and benchmarks.
struct PackingStatistics {
  std::size_t particles = 0;
  double height = 0.0;
  double solid_fraction = 0.0;
  double coordination = 0.0;
  std::size_t plate_contacts = 0;
  double max_overlap = 0.0;
};
PackingStatistics packing_statistics(const Scene& scene, const BedParticles& bed);

// Canonical description of what defines a settled bed, and its 64-bit FNV-1a hash as 16 hex digits.
std::string bed_definition(const Scene& scene, double dt);
std::string bed_hash(const Scene& scene, double dt);
std::string bed_cache_dir(const Scene& scene);
// Where the engine keeps its files: $MILLKIN_DATA_DIR (millkin-server sets it to its --data-dir), else ./data.
std::string data_dir();

// HDF5 (C API): datasets x, y, z, radius, class; attributes definition and hash. Written to a temporary
// name, then renamed, so a reader never sees half a file.
void save_bed_hdf5(const std::string& path, const BedParticles& bed, const std::string& definition);
bool load_bed_hdf5(const std::string& path, const std::string& definition, BedParticles& bed);

struct PreparedBed {
  BedParticles bed;
  std::string source;  // "file", "cache", "prepared"
  std::string hash;
  std::string path;
  bool at_rest = true;
  double settle_time = 0.0;
};
// The bed for a scene: from_file, the cache, or insertion + settling (stored in the cache when enabled;
// threads of one process asking for the same uncached bed settle it once, the others wait for it).
PreparedBed prepare_bed(const Scene& scene, double dt, const JobContext& ctx);

}  // namespace millkin::dem
