#pragma once
// The effectiveness forms F (method.md §2.2) by the name a pbm spec gives in /effectiveness/form and a study in
// /fit/form, and every report writes. Each entry holds what its spec section takes (kappa's limits, the keys
// of its weight exponents), its law (effectiveness_factor.hpp, tabulated_effectiveness.hpp) and the study's fit
// of it (fit_effectiveness.hpp):
//   none             F = 1 (LTINV)
//   power_law        F_i = (sum_q (x_q/x_i)^omega m_q)^kappa
//   saturating       F_i = 1/(1 + kappa sum_{q>i} (x_q/x_i)^omega m_q)
//   split_power_law  the power law with omega_a for the coarser neighbours, omega_d for the finer
//   table            F vectors at compositions, interpolated
// The order is the study's "auto" order (fit and reported in it; the first of equal AICc is chosen).
// A new parametric form: one entry here plus its law (and its fit, for the study).
#include <array>
#include <memory>
#include <vector>

#include "common/registry.hpp"
#include "common/spec_reader.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/fit_effectiveness.hpp"

namespace millkin::pbm {

enum class EffectivenessForm { None, PowerLaw, Saturating, SplitPowerLaw, Table };

struct FormParameters {
  double kappa = 0.0, omega = 0.0;
  double omega_d = 0.0;  // split power law only: the finer neighbours' exponent (omega is omega_a)
  double floor = kDefaultFloor;
};

struct EffectivenessFormEntry {
  std::string_view name;
  EffectivenessForm key;
  // Parametric forms only (make != nullptr); none and table have readers of their own in spec.cpp.
  Interval kappa;              // /effectiveness/kappa of a pbm spec
  std::string_view omega;      // key of the weight exponent ("omega_a" where the sides differ)
  std::string_view omega_d;    // key of the finer side's exponent; empty when omega serves both sides
  std::shared_ptr<EffectivenessFactor> (*make)(const std::vector<double>& x, const FormParameters& p);
  // The fit on {composition, class, F, sigma} observations (nullptr: a study cannot fit it), and its number
  // of free parameters (the AIC's p; kappa_omega* are products of them, not further parameters).
  FitReport (*fit)(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                   EffectivenessGuess guess, ResidualScale residuals);
  int free_parameters;
};

inline constexpr std::array<EffectivenessFormEntry, 5> kEffectivenessFormEntries{{
    {"none", EffectivenessForm::None, {}, "", "", nullptr, nullptr, 0},
    {"power_law", EffectivenessForm::PowerLaw, {-4.0, 4.0}, "omega", "",
     [](const std::vector<double>& x, const FormParameters& p) -> std::shared_ptr<EffectivenessFactor> {
       return std::make_shared<PowerLawEffectiveness>(x, p.kappa, p.omega, p.floor);
     },
     [](const std::vector<double>& x, const std::vector<EffectivenessObservation>& data, EffectivenessGuess guess,
        ResidualScale residuals) {
       return fit_power_law_effectiveness(x, data, guess, kFitIterations, residuals);
     },
     2},
    {"saturating", EffectivenessForm::Saturating, {0.0, 1e6}, "omega", "",
     [](const std::vector<double>& x, const FormParameters& p) -> std::shared_ptr<EffectivenessFactor> {
       return std::make_shared<SaturatingEffectiveness>(x, p.kappa, p.omega, p.floor);
     },
     [](const std::vector<double>& x, const std::vector<EffectivenessObservation>& data, EffectivenessGuess guess,
        ResidualScale residuals) {
       return fit_saturating_effectiveness(x, data, guess, kFitIterations, residuals);
     },
     2},
    {"split_power_law", EffectivenessForm::SplitPowerLaw, {-4.0, 4.0}, "omega_a", "omega_d",
     [](const std::vector<double>& x, const FormParameters& p) -> std::shared_ptr<EffectivenessFactor> {
       return std::make_shared<SplitPowerLawEffectiveness>(x, p.kappa, p.omega, p.omega_d, p.floor);
     },
     [](const std::vector<double>& x, const std::vector<EffectivenessObservation>& data, EffectivenessGuess guess,
        ResidualScale residuals) {
       return fit_split_power_law_effectiveness(x, data, {guess.kappa, guess.omega, guess.omega}, kFitIterations, residuals);
     },
     3},
    {"table", EffectivenessForm::Table, {}, "", "", nullptr, nullptr, 0},
}};

inline constexpr Registry<EffectivenessFormEntry> kEffectivenessForms{kEffectivenessFormEntries};

// The pbm schema fixes the form in each branch of /effectiveness's oneOf; the study's /fit/form enum holds
// the forms it can fit and "auto" (tests/contract/registry_schema_test.cpp).
inline constexpr std::array<SchemaEnum, 1> kEffectivenessFormSchemaEnums{{
    {"pbm.schema.json", "/properties/effectiveness/oneOf", "form"},
}};

inline std::string_view to_string(EffectivenessForm form) { return kEffectivenessForms.of(form).name; }

// The forms a study can fit, in registry order.
inline std::vector<EffectivenessForm> fittable_forms() {
  std::vector<EffectivenessForm> out;
  for (const auto& e : kEffectivenessForms)
    if (e.fit) out.push_back(e.key);
  return out;
}

}  // namespace millkin::pbm
