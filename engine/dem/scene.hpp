#pragma once
// The DEM scene: what a dem-impact job simulates. Parsed from JSON (errors name each field by JSON pointer,
// unknown fields refused) or built in C++ (the study builds one per bed composition).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "breakage/collision_energy.hpp"
#include "dem/contact/contact_table.hpp"

namespace millkin::dem {

inline constexpr double kDefaultPoissonRatio = 0.3;  // a material's nu when the spec gives none

struct MaterialSpec {
  std::string name;
  MaterialProps props;  // E (Pa), nu, rho (kg/m^3)
  bool operator==(const MaterialSpec&) const = default;
};

struct ClassSpec {
  double diameter = 0.0;       // m, nominal
  double spread = 0.0;         // relative half-width of a uniform diameter spread, [0, 0.2]
  int material = 0;
  double mass_fraction = -1.0; // of the bed mass (one of mass_fraction or count)
  std::int64_t count = -1;
  bool operator==(const ClassSpec&) const = default;
};

struct SettleSpec {
  double max_time = 2.0;          // s of simulated settling at most
  double rest_speed = 2e-3;       // m/s: settled when the rms particle speed is below this
  double insertion_solid_fraction = 0.25;  // solid fraction of the random insertion box (denser: less fall)
  // Settle at E x this (dt ~3x longer at 0.1), then relax at the scene's E until at rest again; 1 = no
  // softening. 0.1: 1.6-1.8x fewer steps at the standard preset, same packing (docs/dem.md).
  double stiffness_scale = 0.1;
  // Both phases' steps take the time step's contact fraction x this (the Rayleigh fraction unchanged). A
  // settling records no collision: its step need only keep the packing, not resolve each landing as an
  // impact's must (issue 12 §3: the standard preset's 2.5 measured on F, docs/study.md).
  double contact_fraction_scale = 1.0;
  bool operator==(const SettleSpec&) const = default;
};

struct BedSpec {
  double Lx = 0.0, Ly = 0.0;      // m
  bool periodic = true;           // periodic lateral boundaries (default) or side walls
  double mass = 0.0;              // kg, target bed mass (or height)
  double height = 0.0;            // m, target height (bulk packing 0.6 assumed to size the mass)
  std::uint64_t seed = 1;         // packing seed
  int plate_material = 0;
  int wall_material = 0;
  std::string from_file;          // settled bed "x y z radius class" per line, instead of preparing one
  // The same, inline in the spec ([x, y, z, radius, class] rows): how a spec sent to the server gives a bed.
  std::vector<std::array<double, 5>> particles;
  SettleSpec settle;
  std::string cache_dir;          // where settled beds are stored ("" = $MILLKIN_DATA_DIR/beds or ./data/beds)
  bool cache = true;
  bool operator==(const BedSpec&) const = default;
};

struct BallSpec {
  double diameter = 0.0;
  int material = 0;
  double speed = 0.0;                         // m/s at first touch of the bed
  std::optional<std::array<double, 2>> point; // impact point (x, y); none = random from impact_seed
  std::uint64_t impact_seed = 1;
  std::optional<std::array<double, 3>> position;  // exact initial state (peers' contract)
  std::optional<std::array<double, 3>> velocity;
  double gap = -1.0;                          // m between ball and bed top at start (-1: half a particle diameter)
  bool operator==(const BallSpec&) const = default;
};

// The automatic step, dt = min(rayleigh_fraction t_R, contact_fraction t_c) (method.md §3.2; time_step.hpp).
inline constexpr double kDefaultRayleighFraction = 0.2;
inline constexpr double kDefaultContactFraction = 1.0 / 50.0;

struct TimeStepSpec {
  double dt = 0.0;                // s; 0 = automatic
  bool check = true;              // refuse a given dt above the stability limit
  double rayleigh_fraction = kDefaultRayleighFraction;
  double contact_fraction = kDefaultContactFraction;
  bool operator==(const TimeStepSpec&) const = default;
};

struct EndSpec {
  double max_time = 0.05;         // s
  std::int64_t max_steps = 0;     // > 0: run exactly this many steps
  bool at_rest = true;            // stop when the ball has rebounded and the bed is at rest
  double ke_fraction = 0.01;      // bed at rest: particle KE below this fraction of the ball's impact KE
  bool operator==(const EndSpec&) const = default;
};

struct RecordSpec {
  bool events = true;             // contact events (needed by aggregates and the ImpactRecord)
  bool event_table = true;        // the events as a result array
  bool aggregates = true;
  int history_every = 100;        // steps between history samples
  int bins_per_decade = 5;
  bool impact_record = false;     // the whole ImpactRecord in the summary (for out-of-process runs)
  bool operator==(const RecordSpec&) const = default;
};

struct ContactModelSpec {
  NormalModel model = NormalModel::Hertz;
  LinearModelParams linear;
  bool clip_normal_force = false;
  bool operator==(const ContactModelSpec&) const = default;
};

struct Scene {
  std::vector<MaterialSpec> materials;
  std::vector<PairProps> pairs;   // n x n, symmetric
  std::vector<ClassSpec> classes;
  BedSpec bed;
  BallSpec ball;
  std::array<double, 3> gravity = {0.0, 0.0, -9.81};
  ContactModelSpec contact;
  TimeStepSpec time_step;
  EndSpec end;
  RecordSpec record;
  double skin_fraction = 0.1;     // Verlet skin as a fraction of the smallest particle diameter
  // How the result's energy_balance shares each collision's energy (method.md §4.1); simulates nothing.
  breakage::EnergyAccounting energy;

  // Field by field (the schema-parity test compares a spec with a default written out to one without it).
  bool operator==(const Scene&) const = default;
  const PairProps& pair(int a, int b) const {
    return pairs[static_cast<std::size_t>(a) * materials.size() + static_cast<std::size_t>(b)];
  }
  double min_diameter() const;
  double max_diameter() const;
  double gravity_magnitude() const;  // m/s², at least 1e-9 (so that fall times stay finite)
};

// Throws ValidationError listing every bad field (JSON pointer + reason with the allowed range).
Scene parse_scene(const nlohmann::json& spec);

// The material-pair table the simulation uses.
ContactTable make_contact_table(const Scene& scene);

// A scene for the study: the base scene's materials, ball, box and settings, with the bed made of the
// given classes (diameter m, mass fraction) of material `material`. Fractions are normalised.
Scene scene_for_bed(const Scene& base, const std::vector<double>& diameters, const std::vector<double>& mass_fractions,
                    int material);

}  // namespace millkin::dem
