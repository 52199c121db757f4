#pragma once
// Bed preparation: random non-overlapping insertion above the plate, settling under gravity until at
// rest (deterministic for a seed and thread count), and a cache of settled beds in HDF5 keyed by a hash
// of everything that defines the bed, so impacts at other speeds or points reuse it.
#include <string>

#include "common/job_context.hpp"
#include "dem/scene.hpp"
#include "dem/setup.hpp"

namespace millkin::dem {

// Plain text: '#' comment lines, then "x y z radius class" per particle (SI). Throws runtime_error naming
// the line; classes must be < n_classes.
BedParticles load_bed_text(const std::string& path, std::size_t n_classes);
void save_bed_text(const std::string& path, const BedParticles& bed);

// Particle counts per class from mass fractions and the bed mass or height (or the given counts).
std::vector<std::int64_t> class_counts(const Scene& scene);

// Random sequential insertion without overlaps in a loose box above the plate.
BedParticles insert_random(const Scene& scene);

struct SettleResult {
  BedParticles bed;
  bool at_rest = false;
  double simulated_time = 0.0;
  std::int64_t steps = 0;
  double rms_speed = 0.0;
};
SettleResult settle_bed(const Scene& scene, BedParticles loose, double dt, const JobContext& ctx);

// Canonical description of what defines a settled bed, and its 64-bit FNV-1a hash as 16 hex digits.
std::string bed_definition(const Scene& scene, double dt);
std::string bed_hash(const Scene& scene, double dt);
std::string bed_cache_dir(const Scene& scene);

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
// The bed for a scene: from_file, the cache, or insertion + settling (stored in the cache when enabled).
PreparedBed prepare_bed(const Scene& scene, double dt, const JobContext& ctx);

}  // namespace millkin::dem
