#include "study/fidelity.hpp"

namespace millkin::study {

std::optional<Fidelity> fidelity_preset(std::string_view name) {
  // Stopping rules: {relative SE target, absolute SE target, min, max replicates}; then the settling
  // softening: standard and reference settle at a tenth of their E (never softer than draft's E), draft
  // not at all (at E x 1e-5 the packing came out 1.5 % denser; docs/study.md).
  // The SE is taken over packings and needs at least 4 of them (StoppingRule::kMinPackings): two impacts
  // per packing, so the minimum is 8 impacts on 4 packings.
  // Softening (docs/study.md, "Softening convergence of F"): F of the 50 % binary bed is still moving at
  // E x 1e-1 (ln F_fine −0.26, −0.14, −0.23 per decade from 1e-4; ln F_coarse +0.17, +0.22 from 1e-3) at
  // x2.2-2.4 the CPU per decade. Standard is E x 1e-2, which halves draft's and the old standard's bias against
  // the stiffest level measured; reference is E x 1e-1, a cluster job. Draft overstates both effects.
  if (name == "draft") return Fidelity{"draft", 1e-4, 1.0, 1.0, 2, {0.10, 0.0, 8, 16}, 1.0};
  // At rest (issue 12 §3, docs/study.md "What settling costs"): standard calls a bed settled below an rms
  // speed of 5 mm/s instead of 2: 0.73x the CPU of a 24-packing check study, Δ ln F −0.009 ± 0.052 and
  // +0.073 ± 0.063 packing by packing. Draft and reference keep 2 mm/s (not measured there). At paper scale
  // (8 mm beds, docs/study.md "Which cut moves it") the same cut moved a 10 % binary's ln F_fine by +0.21 ± 0.13
  // at 8 packings (paired; +0.44 ± 0.19 at 4), every other cell within 1 SE: a hint, not a shift.
  // Settling steps (issue 12 §3, docs/study.md "3. Settling at 2.5 x the contact fraction"): standard settles at
  // t_c/20 of the fall speed instead of t_c/50 (0.44x the settling CPU of a paper-scale mixture, 0.60x a
  // 24-packing check study; Δ ln F −0.027 ± 0.105 and −0.049 ± 0.103 paired). The Rayleigh limit alone (x10)
  // saved little more (0.56x) and moved the binary's fine k by −0.14 ± 0.05: not taken.
  if (name == "standard") return Fidelity{"standard", 1e-2, 1.0, 1.0, 2, {0.05, 0.0, 8, 20}, 0.1, 5e-3, 2.5};
  if (name == "reference") return Fidelity{"reference", 1e-1, 0.5, 1.5, 1, {0.02, 0.0, 6, 60}, 0.1};
  return std::nullopt;
}

}  // namespace millkin::study
