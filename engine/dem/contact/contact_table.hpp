#pragma once
// Contact coefficients resolved per material pair before the time loop (the LAMMPS granular "slots" idea):
// the pair loop reads one small record and calls only the modes the scene needs.
#include <cstdint>
#include <vector>

namespace millkin::dem {

enum class NormalModel : std::uint8_t { Hertz, Linear };
// The tangential spring's law (tangential_laws.hpp); each contact model composes one (contact_models.hpp).
enum class TangentialLaw : std::uint8_t { Mindlin, LinearSpring };

struct MaterialProps {
  double E = 0.0;    // Pa
  double nu = 0.0;   // 1
  double rho = 0.0;  // kg/m^3
  bool operator==(const MaterialProps&) const = default;
};

struct PairProps {
  double restitution = 0.5;
  double friction = 0.0;          // sliding, mu_s
  double rolling_friction = 0.0;  // mu_r (dimensionless, times R*)
  bool operator==(const PairProps&) const = default;
};

struct PairCoefficients {
  double E_star = 0.0;        // Pa (Hertz)
  // The normal law's coefficients, then the tangential law's (each law fills its own, tangential_laws.hpp).
  double G_star = 0.0;        // Pa (Mindlin)
  double beta = 0.0;          // damping (Hertz), method.md §3.1
  double sqrt_St_over_Sn = 0.0;  // sqrt(S_t / S_n) = sqrt(4 G* / E*) (Hertz-Mindlin)
  double k_n = 0.0;           // N/m (linear)
  double k_t = 0.0;           // N/m (linear)
  double zeta = 0.0;          // damping ratio (linear)
  double mu_s = 0.0;
  double mu_r = 0.0;
  double restitution = 1.0;
};

struct LinearModelParams {
  double k_n = 0.0;                    // N/m
  double tangential_ratio = 2.0 / 7.0;  // k_t / k_n
  bool operator==(const LinearModelParams&) const = default;
};

class ContactTable {
 public:
  ContactTable() = default;
  // props[a * n + b] for every material pair (symmetric); linear only read when model == Linear.
  ContactTable(NormalModel model, const std::vector<MaterialProps>& materials, const std::vector<PairProps>& props,
               LinearModelParams linear, bool clip_normal_force);

  const PairCoefficients& pair(int a, int b) const { return pairs_[static_cast<std::size_t>(a * n_ + b)]; }
  NormalModel model() const { return model_; }
  bool any_friction() const { return any_friction_; }
  bool any_rolling() const { return any_rolling_; }
  bool clip_normal_force() const { return clip_; }
  int materials() const { return n_; }

 private:
  NormalModel model_ = NormalModel::Hertz;
  int n_ = 0;
  std::vector<PairCoefficients> pairs_;
  bool any_friction_ = false, any_rolling_ = false, clip_ = false;
};

}  // namespace millkin::dem
