#include "pbm/solver.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/cvode_solver.hpp"
#include "pbm/exact_solver.hpp"
#include "pbm/kinetics.hpp"

namespace millkin::pbm {

Method chosen_method(const Problem& problem, const SolverOptions& options) {
  if (options.method != Method::Auto) return options.method;
  return problem.is_linear() ? Method::Exact : Method::Cvode;
}

namespace {

void record_bound_activity(const Problem& problem, Solution& sol) {
  const BoundedEffectiveness* bounded = as_bounded(problem.F.get());
  if (!bounded) return;
  const Eigen::Index n = sol.m.rows(), nt = sol.m.cols();
  sol.bounds = bounded->bounds();
  sol.bound_active.resize(n, nt);
  long counted = 0, active_points = 0;
  for (Eigen::Index t = 0; t < nt; ++t) {
    sol.bound_active.col(t) = bounded->active(sol.m.col(t));
    long counted_t = 0, active_t = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (problem.S[i] > 0.0 && sol.m(i, t) > kHeldMass) {
        ++counted_t;
        active_t += sol.bound_active(i, t) ? 1 : 0;
      }
    sol.bound_active_share_by_time.push_back(counted_t ? double(active_t) / double(counted_t) : 0.0);
    counted += counted_t;
    active_points += active_t;
  }
  sol.bound_active_share = counted ? double(active_points) / double(counted) : 0.0;
}

}  // namespace

Solution solve(const Problem& problem, const std::vector<double>& times, const SolverOptions& options,
               const JobContext& ctx) {
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k]) || times[k] < 0.0) throw std::invalid_argument("solve: times must be finite and >= 0");
    if (k > 0 && !(times[k] > times[k - 1])) throw std::invalid_argument("solve: times must be strictly increasing");
  }
  const Method method = chosen_method(problem, options);
  if (method == Method::Exact && !problem.is_linear())
    throw std::invalid_argument("solve: the exact method needs a linear problem (F == 1 or kappa = 0)");
  Solution sol = method == Method::Exact ? solve_exact(problem, times, ctx) : solve_cvode(problem, times, options, ctx);

  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n = static_cast<Eigen::Index>(problem.size()), nt = static_cast<Eigen::Index>(times.size());
  sol.F.resize(n, nt);
  sol.k.resize(n, nt);
  sol.mass_balance_error = 0.0;
  sol.min_mass = nt > 0 ? sol.m.minCoeff() : 0.0;
  Eigen::VectorXd m, k, F;  // reused by every output
  for (Eigen::Index t = 0; t < nt; ++t) {
    m = sol.m.col(t);
    if (!m.allFinite()) throw std::runtime_error("solve: the solution is not finite at output " + std::to_string(t));
    sol.floor_hit |= breakage_rates(problem, m, k, F);
    sol.F.col(t) = F;
    sol.k.col(t) = k;
    sol.mass_balance_error = std::max(sol.mass_balance_error, std::abs(m.sum() - 1.0));
  }
  record_bound_activity(problem, sol);
  sol.stats.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sol;
}

}  // namespace millkin::pbm
