#pragma once
// The contact models a dem-impact spec names in /contact_model/type (method.md §3.1). Each is a normal law
// and the tangential law it composes with (tangential_laws.hpp, named in /contact_model/tangential, which
// defaults to it); the pair loop (contact_kernel.hpp) takes both from the entry of its NormalModel key:
//   hertz_mindlin          Hertz F_n = (4/3) E* sqrt(R*) delta^{3/2} (hertz_normal.hpp), Tsuji damping;
//                          tangential mindlin
//   linear_spring_dashpot  F_n = k_n delta, c = 2 zeta sqrt(k_n m*) (linear_normal.hpp, Cundall & Strack
//                          1979); tangential linear_spring
// A new model: one entry here, its law's header, and its branch in the pair loop. A model composes with one
// tangential law: the pair loop is compiled per normal law only (simulation.cpp), so another pairing is
// another entry.
#include <array>

#include "common/registry.hpp"
#include "dem/contact/contact_table.hpp"
#include "dem/contact/effective_properties.hpp"
#include "dem/contact/hertz_normal.hpp"
#include "dem/contact/linear_normal.hpp"
#include "dem/contact/tangential_laws.hpp"

namespace millkin::dem {

struct ContactModelEntry {
  std::string_view name;
  NormalModel key;
  TangentialLaw tangential;  // the tangential law it composes with
  bool needs_stiffness;      // /contact_model/stiffness required: k_n is given, not derived from E
  bool rayleigh_limited;     // dt bounded by the Rayleigh time too: the stiffness comes from E (elastic waves)
  // Duration of the contact of bodies a and b (reduced radius R*, mass m*) at normal speed v (time_step.cpp).
  double (*contact_time)(const MaterialProps& a, const MaterialProps& b, double R_star, double m_star, double v,
                         const LinearModelParams& linear);
};

inline constexpr std::array<ContactModelEntry, 2> kContactModelEntries{{
    {"hertz_mindlin", NormalModel::Hertz, TangentialLaw::Mindlin, false, true,
     [](const MaterialProps& a, const MaterialProps& b, double R_star, double m_star, double v, const LinearModelParams&) {
       return hertz_contact_time(effective_modulus(a.E, a.nu, b.E, b.nu), R_star, m_star, v);
     }},
    // Undamped period: the damped one is longer, so this is the shorter, safer bound.
    {"linear_spring_dashpot", NormalModel::Linear, TangentialLaw::LinearSpring, true, false,
     [](const MaterialProps&, const MaterialProps&, double, double m_star, double, const LinearModelParams& linear) {
       return linear_contact_time(linear.k_n, 0.0, m_star);
     }},
}};

inline constexpr Registry<ContactModelEntry> kContactModels{kContactModelEntries};

// The tangential law of a contact model, at compile time for the pair loop.
constexpr TangentialLaw tangential_law_of(NormalModel model) { return kContactModels.of(model).tangential; }

// Mindlin's stiffness is a function of the Hertz contact radius, which only the Hertz law computes.
static_assert([] {
  for (const ContactModelEntry& m : kContactModelEntries)
    if (kTangentialLaws.of(m.tangential).needs_hertz_radius && m.key != NormalModel::Hertz) return false;
  return true;
}(), "a tangential law that needs the Hertz contact radius composed with another normal law");

inline constexpr std::array<SchemaEnum, 1> kContactModelSchemaEnums{{
    {"dem-impact.schema.json", "/properties/contact_model/properties/type/enum", ""},
}};

}  // namespace millkin::dem
