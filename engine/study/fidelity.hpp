#pragma once
// Fidelity presets: one word for the speed-versus-accuracy knobs of the DEM sweep. Each preset can be
// overridden field by field in the spec. Their cost and error are measured in docs/study.md.
#include <optional>
#include <string>
#include <string_view>

#include "breakage/stopping_rule.hpp"

namespace millkin::study {

struct Fidelity {
  std::string name;
  double youngs_modulus_scale;  // E used = E given × this (softening lengthens dt and contact times)
  double dt_fraction;           // dt = this × the DEM's automatic (stability) dt, ≤ 1
  double lateral_scale;         // lateral bed size = given × this, bed mass scaled with the area (same height)
  int impacts_per_packing;      // replicates sharing one settled packing (at other impact points)
  breakage::StoppingRule replicates;
  double settle_stiffness_scale = 1.0;  // beds settle at E used × this, then relax at E used (dem bed.settle)
  double settle_rest_speed = 2e-3;      // m/s: a bed is settled when its rms particle speed is below this (dem bed.settle)
  double settle_contact_fraction_scale = 1.0;  // settling steps at the contact fraction × this (dem bed.settle)
};

// "draft" | "standard" | "reference"; nullopt otherwise.
std::optional<Fidelity> fidelity_preset(std::string_view name);

}  // namespace millkin::study
