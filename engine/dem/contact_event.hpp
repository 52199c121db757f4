#pragma once
// One contact from first touch to separation (method.md §3.4), and the record of one impact event.
// This is the interface between the DEM engine (which fills it) and breakage/study (which read it).
// Field names are a contract: extend, don't rename.
#include <cstdint>
#include <vector>

namespace millkin::dem {

enum class ContactKind : std::uint8_t {
  BallParticle,
  ParticleParticle,
  ParticlePlate,
  ParticleWall,
  BallPlate,
};

inline constexpr std::int32_t kNotAParticle = -1;

// The name of a kind in JSON, tables and HDF5 attributes.
inline const char* contact_kind_name(ContactKind kind) {
  switch (kind) {
    case ContactKind::BallParticle: return "ball_particle";
    case ContactKind::ParticleParticle: return "particle_particle";
    case ContactKind::ParticlePlate: return "particle_plate";
    case ContactKind::ParticleWall: return "particle_wall";
    case ContactKind::BallPlate: return "ball_plate";
  }
  return "unknown";
}

struct ContactEvent {
  ContactKind kind;
  std::int32_t a;            // particle index; for BallPlate kNotAParticle
  std::int32_t b;            // second particle index (ParticleParticle), else kNotAParticle
  std::int32_t class_a;      // class of a, or kNotAParticle
  std::int32_t class_b;      // class of b, or kNotAParticle
  double t_first;            // s, time of first touch
  double duration;           // s, first touch to separation (or to the end of the run if still touching)
  double v_n;                // m/s, normal approach speed at first touch (>= 0)
  double m_eff;              // kg, reduced mass m* of the pair (a wall or plate counts as infinite)
  double f_n_max;            // N, maximum normal force (elastic + damping, as applied)
  double overlap_max;        // m, maximum normal overlap
  double elastic_work_max;   // J, elastic energy stored at maximum overlap
  double energy_dissipated;  // J, work of damping and friction over the contact
  bool operator==(const ContactEvent&) const = default;  // exact: a record read back must be the one written
};

// Everything breakage needs from one impact: the events and the particles they refer to.
struct ImpactRecord {
  std::vector<ContactEvent> events;
  std::vector<double> particle_diameter;  // m, by particle index
  std::vector<double> particle_mass;      // kg, by particle index
  std::vector<std::int32_t> particle_class;
  std::vector<double> class_diameter;     // m, nominal diameter of each class
  // Compliance (1 − ν²)/E of each body, 1/Pa, from the materials' moduli: how a collision's energy is
  // shared between its two bodies (method.md §4.1). Uniform softening of E leaves the shares unchanged.
  std::vector<double> class_compliance;   // per class
  double ball_compliance = 0.0, plate_compliance = 0.0, wall_compliance = 0.0;
  double ball_mass = 0.0;                 // kg
  double ball_impact_speed = 0.0;         // m/s at first touch of the bed
  double simulated_time = 0.0;            // s
  bool operator==(const ImpactRecord&) const = default;
};

}  // namespace millkin::dem
