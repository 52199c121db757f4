#pragma once
// The validated study spec (api/schemas/study.schema.json): breakage parameters, DEM settings shared by
// every bed, the size classes, the beds, the replicate rule, the fit, the PBM comparison and where the
// impacts run. parse_study_spec() reports every bad field by JSON pointer; unknown fields are refused.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "breakage/impact_breakage_rate.hpp"
#include "breakage/stopping_rule.hpp"
#include "pbm/spec.hpp"
#include "pbm/effectiveness_forms.hpp"
#include "study/executor_kinds.hpp"
#include "study/fidelity.hpp"
#include "study/slurm_job_settings.hpp"

namespace millkin::study {

struct MaterialProperties {
  double youngs_modulus;  // Pa, before the fidelity's softening
  double poisson_ratio;
  double density;  // kg/m³
};

enum class BedTarget { SameMass, SameHeight };  // what the reference (mono) beds share with the bed

struct DemSettings {
  MaterialProperties particle{6.3e10, 0.2, 2500.0};  // soda-lime glass
  MaterialProperties ball{2.1e11, 0.3, 7800.0};      // steel
  MaterialProperties plate{2.1e11, 0.3, 7800.0};
  double restitution = 0.5;
  double friction = 0.5;
  double rolling_friction = 0.0;
  double ball_diameter = 0.02;  // m
  double impact_speed = 2.0;    // m/s, at first touch of the bed
  double lateral_size = 0.02;   // m, square periodic cell (before the fidelity's lateral_scale)
  BedTarget target = BedTarget::SameMass;
  double bed_mass = 0.0;    // kg, SameMass (before the lateral scaling)
  double bed_height = 0.0;  // m, SameHeight
  bool random_impact_point = true;
  std::uint64_t seed = 1;  // replicate r of bed b uses a seed derived from (seed, b, r)
  double max_time = 0.0;   // s of impact simulated; 0: the DEM's own end criterion
  std::string bed_cache_dir;  // where settled beds are kept ("": the DEM's default)
  bool reuse_impacts = true;  // impacts already simulated by this build read from the cache (study/impact_cache.hpp)
  Fidelity fidelity;       // preset with the spec's overrides applied
};

enum class BedFamily { Mono, Binary, Ternary, Polydisperse };
std::string_view to_string(BedFamily f);

struct BedSpec {
  std::string name;
  BedFamily family;
  std::vector<double> mass_fractions;  // per class; for from_pbm filled at run time
  int binary_coarse = -1, binary_fine = -1;
  double fines_fraction = 0.0;                // binary beds
  std::optional<double> from_pbm_time;        // polydisperse bed taken from the LTINV PBM PSD at this time
  std::string pointer;                        // where it came from in the spec
};

// /fit/form: one of the PBM engine's forms a study can fit (pbm::fittable_forms), or "auto", each of them,
// the lowest AICc chosen.
inline constexpr std::string_view kFitEveryForm = "auto";

struct FitSettings {
  // The forms to fit, as the results report them. Default: method.md §2.2's power law, the only form with
  // acceleration.
  std::vector<pbm::EffectivenessForm> forms = {pbm::EffectivenessForm::PowerLaw};
  double kappa0 = 0.5, omega0 = 1.0;             // starting point, clamped into each form's bounds
  bool weighted = true;  // weight the F points by their covariance (SE, the mono part shared by a class)
};

// The bound on the fitted F in the PBM comparison (/pbm/effectiveness/bounds): the range of F the DEM measured
// (default), none, or the spec's [lo, hi].
struct PbmBounds {
  enum class Source { DemRange, None, Given };
  Source source = Source::DemRange;
  pbm::EffectivenessBounds given;
};

// Which of the host's executors runs the impacts, by name, and the spec's knobs for it; what the
// executor runs and where is the host's (common/host_config.hpp).
struct ExecutorSettings {
  ExecutorKind kind = ExecutorKind::Local;
  std::size_t workers = 1;  // local
  SlurmJobSettings slurm_job;
};

struct StudySpec {
  std::vector<double> class_diameters;  // m, strictly decreasing
  breakage::BreakageModel breakage;
  DemSettings dem;
  breakage::StoppingRule replicates;
  std::vector<BedSpec> beds;  // mono beds first (one per class in use), then binary, ternary, polydisperse
  FitSettings fit;
  // A pbm-process spec (api/schemas/pbm.schema.json) without "effectiveness" and "fit": the study runs
  // it with the fitted F (each fitted form) and with F = 1 (LTINV).
  std::optional<pbm::PbmSpec> pbm;
  PbmBounds pbm_bounds;
  ExecutorSettings executor;
};

// Throws ValidationError with every problem found.
StudySpec parse_study_spec(const nlohmann::json& spec);

}  // namespace millkin::study
