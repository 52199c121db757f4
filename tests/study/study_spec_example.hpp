#pragma once
// A small valid study spec for the tests.
#include <nlohmann/json.hpp>

namespace millkin::study::testing {

inline nlohmann::json small_study() {
  return nlohmann::json::parse(R"({
    "class_diameters": [0.004, 0.002, 0.001],
    "breakage": {"f_mat": 1.0, "x_w_min": 0.01},
    "dem": {"ball": {"diameter": 0.02, "impact_speed": 2.0}, "lateral_size": 0.02, "bed_mass": 0.004,
            "fidelity": "draft"},
    "replicates": {"target_se_relative": 0.05, "min": 3, "max": 40},
    "beds": {"binary": [{"coarse": 0, "fine": 2, "fines_fractions": [0.25, 0.5, 0.75]}],
             "ternary": [{"name": "t", "mass_fractions": [0.5, 0.3, 0.2]}]}
  })");
}

}  // namespace millkin::study::testing
