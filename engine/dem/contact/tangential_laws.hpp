#pragma once
// The tangential laws a contact model composes with its normal law (method.md §3.1), by the name a dem-impact
// spec gives in /contact_model/tangential and the schema lists there:
//   mindlin        S_t = 8 G* a, a = sqrt(R* delta) the Hertz contact radius (mindlin_tangential.hpp); its
//                  damping is the normal one at the scaled stiffness (viscous_damping.hpp). Hertz only.
//   linear_spring  k_t = tangential_stiffness_ratio k_n, damped with the normal damping ratio (linear_normal.hpp)
// Both are capped at mu F_n (Coulomb, mindlin_tangential_force). The entry says what the spec section gives
// the law (its parameter key) and resolves the law's per-pair coefficients before the time loop; the pair
// loop (contact_kernel.hpp) evaluates the law its contact model names, chosen at compile time.
// A new law: one entry here, its key in TangentialLaw, its branch in contact_kernel.hpp.
#include <array>
#include <cmath>
#include <string_view>

#include "common/registry.hpp"
#include "dem/contact/contact_table.hpp"
#include "dem/contact/effective_properties.hpp"

namespace millkin::dem {

struct TangentialLawEntry {
  std::string_view name;
  TangentialLaw key;
  std::string_view parameter;  // the /contact_model key the law reads; empty: it takes none
  bool needs_hertz_radius;     // its stiffness is a function of the Hertz contact radius (pairs with Hertz only)
  // Fills the law's coefficients of the pair of materials a, b into c; the normal law's (E_star) are set.
  void (*resolve)(const MaterialProps& a, const MaterialProps& b, const LinearModelParams& linear, PairCoefficients& c);
};

inline constexpr std::array<TangentialLawEntry, 2> kTangentialLawEntries{{
    {"mindlin", TangentialLaw::Mindlin, "", true,
     [](const MaterialProps& a, const MaterialProps& b, const LinearModelParams&, PairCoefficients& c) {
       c.G_star = effective_shear_modulus(a.E, a.nu, b.E, b.nu);
       c.sqrt_St_over_Sn = std::sqrt(4.0 * c.G_star / c.E_star);
     }},
    {"linear_spring", TangentialLaw::LinearSpring, "tangential_stiffness_ratio", false,
     [](const MaterialProps&, const MaterialProps&, const LinearModelParams& linear, PairCoefficients& c) {
       c.k_t = linear.k_n * linear.tangential_ratio;
     }},
}};

inline constexpr Registry<TangentialLawEntry> kTangentialLaws{kTangentialLawEntries};

inline constexpr std::array<SchemaEnum, 1> kTangentialLawSchemaEnums{{
    {"dem-impact.schema.json", "/properties/contact_model/properties/tangential/enum", ""},
}};

}  // namespace millkin::dem
