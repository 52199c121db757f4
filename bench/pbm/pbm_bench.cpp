// PBM benchmarks (not part of CI); bench/pbm/run.sh runs them all and prints markdown tables.
//   pbm-bench scaling OUT_DIR N1,N2,...   writes OUT_DIR/problem_N.json (the exact problem, for the scipy
//                                         peer) and OUT_DIR/millkin_N.json (answer, median times)
//   pbm-bench tight OUT_DIR N1,N2,...     issue 12's case: rtol 1e-8, atol 1e-12, 61 output times (t = 0..60);
//                                         writes OUT_DIR/tight_problem_N.json and OUT_DIR/tight_millkin_N.json
//                                         (median CPU and wall times of the general-b path and of the O(N)
//                                         geometric-b path, m at every output, a rtol 1e-12 reference)
//   pbm-bench profile N general|geometric REPEATS
//                                         only the tight case's solves, for perf / callgrind
//   pbm-bench accuracy                    prints the accuracy-versus-cost table
//   pbm-bench precision                   work against error over rtol 1e-5..1e-10 on issue 12's case (61
//                                         outputs): the non-linear problem at N = 30 and 240 against a rtol 1e-12
//                                         solve, the linear one (kappa 0, forced through CVODE) against the exact
//                                         solution (Reid's, or the matrix exponential where rates coincide);
//                                         median CPU time, steps, max |dm|
//   pbm-bench split N1,N2,...             cost of the split power law's dense Newton solve: the same F
//                                         (omega_a = omega_d = 1, so the same steps) as the power law with its
//                                         rank-one structured solve, median times
// The problem: Austin S (A 0.8, alpha 1, mu 3 mm, Lambda 3), Austin B (phi 0.6, gamma 1, beta 3.5), power-law
// F (kappa 1, omega 1), feed in class 1, sizes 4 mm down to 4 mm / 2^12 (~1 um): N sets the grid ratio.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/example_problem.hpp"
#include "pbm/solver.hpp"

namespace {

using namespace millkin::pbm;
using nlohmann::json;

constexpr double kTop = 4e-3;
constexpr double kOctaves = 12.0;  // size range 2^12
const std::vector<double> kTimes = {1, 2, 5, 10, 20, 50};

Problem bench_problem(std::size_t n_classes, double kappa = 1.0, double omega = 1.0) {
  const double ratio = std::pow(2.0, kOctaves / static_cast<double>(n_classes - 1));
  std::shared_ptr<const EffectivenessFactor> F;
  if (kappa != 0.0) {
    const SizeGrid grid = SizeGrid::geometric(kTop, ratio, n_classes);
    F = std::make_shared<PowerLawEffectiveness>(grid.representative_sizes(), kappa, omega);
  }
  return austin_example_problem(n_classes, F, ratio, kTop);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Median wall time of `repeats` solves, and the last solution.
std::pair<double, Solution> timed_solve(const Problem& p, const SolverOptions& o, int repeats) {
  std::vector<double> seconds;
  Solution sol;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    sol = solve(p, kTimes, o);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return {median(seconds), sol};
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The problem as JSON for the scipy peer (b dense, row-major).
json problem_json(const Problem& p, const SolverOptions& o, const std::vector<double>& times) {
  json problem = {{"N", p.size()}, {"kappa", 1.0}, {"omega", 1.0}, {"rtol", o.rtol}, {"atol", o.atol}, {"times", times},
                  {"x", p.grid.representative_sizes()}, {"S", to_vector(p.S)}, {"m0", to_vector(p.m0)}};
  json b = json::array();
  for (Eigen::Index i = 0; i < p.b.rows(); ++i) b.push_back(to_vector(p.b.row(i).transpose()));
  problem["b"] = b;
  return problem;
}

json m_json(const Solution& s) {
  json m = json::array();
  for (Eigen::Index t = 0; t < s.m.cols(); ++t) m.push_back(to_vector(s.m.col(t)));
  return m;
}

// Median CPU and wall seconds of `repeats` solves, with the last solution's statistics and m.
json timed_json(const Problem& p, const std::vector<double>& times, const SolverOptions& o, int repeats) {
  std::vector<double> cpu, wall;
  Solution sol;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    sol = solve(p, times, o);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
    cpu.push_back(cpu_seconds() - c0);
  }
  return {{"cpu_s", median(cpu)},         {"wall_s", median(wall)},
          {"steps", sol.stats.steps},     {"rhs_evals", sol.stats.rhs_evals},
          {"jacobian_evals", sol.stats.jacobian_evals}, {"linear_setups", sol.stats.linear_setups},
          {"linear_solver", sol.stats.linear_solver},   {"m", m_json(sol)}};
}

// Issue 12's case: the bench problem at rtol 1e-8 with 61 outputs, by the general-b path (the recurrence
// structure removed from the problem) and by the O(N) geometric-b path, and a tight reference.
std::vector<double> tight_times() {
  std::vector<double> times;
  for (int t = 0; t <= 60; ++t) times.push_back(t);
  return times;
}

SolverOptions tight_options() {
  SolverOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-12;
  return o;
}

int profile(std::size_t n, const std::string& path, int repeats) {
  Problem p = bench_problem(n);
  if (path == "general") p.b_recurrence.reset();
  long steps = 0;
  for (int r = 0; r < repeats; ++r) steps = solve(p, tight_times(), tight_options()).stats.steps;
  std::printf("N = %zu, %s b, %d solves of %ld steps\n", n, path.c_str(), repeats, steps);
  return 0;
}

// Work against error: what a tolerance buys. Two integrator settings compare fairly only along these curves
// (fewer steps at one rtol may be a looser answer); build both and run this mode with each.
int precision() {
  const std::vector<double> times = tight_times();
  std::printf("| problem | rtol | CPU ms (median) | steps | linear setups | max |dm| vs reference "
              "| max |dm| / max(m, 1e-6) |\n|---|---|---|---|---|---|---|\n");
  struct Case {
    std::string name;
    Problem problem;
    Solution reference;
  };
  std::vector<Case> cases;
  for (const std::size_t n : {std::size_t{30}, std::size_t{240}}) {
    Problem general = bench_problem(n);
    general.b_recurrence.reset();
    SolverOptions tight_o;
    tight_o.rtol = 1e-12;
    tight_o.atol = 1e-16;
    Solution reference = solve(general, times, tight_o);
    cases.push_back({"non-linear N = " + std::to_string(n) + ", general b", general, reference});
  }
  const Problem linear = bench_problem(30, 0.0);
  cases.push_back({"linear N = 30 (exact)", linear, solve(linear, times)});
  if (cases.back().reference.stats.method.rfind("exact-", 0) != 0)
    throw std::runtime_error("the linear case was not exact: " + cases.back().reference.stats.method);
  for (const Case& c : cases) {
    for (const double rtol : {1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10}) {
      SolverOptions o;
      o.method = Method::Cvode;
      o.rtol = rtol;
      o.atol = rtol * 1e-6;  // below every class the relative column reads (1e-6)
      const int repeats = c.problem.size() <= 60 ? 21 : 7;
      std::vector<double> cpu;
      Solution sol;
      for (int r = 0; r < repeats; ++r) {
        const double c0 = cpu_seconds();
        sol = solve(c.problem, times, o);
        cpu.push_back(cpu_seconds() - c0);
      }
      const Eigen::ArrayXXd dm = (sol.m - c.reference.m).array().abs();
      const double relative = (dm / c.reference.m.array().abs().max(1e-6)).maxCoeff();
      std::printf("| %s | %.0e | %.3f | %ld | %ld | %.2e | %.2e |\n", c.name.c_str(), rtol, median(cpu) * 1e3,
                  sol.stats.steps, sol.stats.linear_setups, dm.maxCoeff(), relative);
    }
  }
  return 0;
}

int tight(const std::string& out_dir, const std::string& list) {
  const std::vector<double> times = tight_times();
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto n = static_cast<std::size_t>(std::stoul(item));
    const Problem geometric = bench_problem(n);
    if (!geometric.b_recurrence) throw std::runtime_error("the bench problem's b was not detected as geometric");
    Problem general = geometric;
    general.b_recurrence.reset();
    const SolverOptions o = tight_options();
    std::ofstream(out_dir + "/tight_problem_" + item + ".json") << problem_json(geometric, o, times).dump();
    const int repeats = n <= 60 ? 21 : n <= 240 ? 9 : 5;
    json result = {{"N", n}};
    result["general"] = timed_json(general, times, o, repeats);
    result["geometric"] = timed_json(geometric, times, o, repeats);
    SolverOptions tight_o;
    tight_o.rtol = 1e-12;
    tight_o.atol = 1e-16;
    result["reference"] = m_json(solve(general, times, tight_o));
    std::ofstream(out_dir + "/tight_millkin_" + item + ".json") << result.dump();
    std::fprintf(stderr, "millkin tight N=%zu done\n", n);
  }
  return 0;
}

int scaling(const std::string& out_dir, const std::string& list) {
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto n = static_cast<std::size_t>(std::stoul(item));
    const Problem p = bench_problem(n);
    json problem = {{"N", n}, {"kappa", 1.0}, {"omega", 1.0}, {"rtol", 1e-6}, {"atol", 1e-10}, {"times", kTimes},
                    {"x", p.grid.representative_sizes()}, {"S", to_vector(p.S)}, {"m0", to_vector(p.m0)}};
    json b = json::array();
    for (Eigen::Index i = 0; i < p.b.rows(); ++i) b.push_back(to_vector(p.b.row(i).transpose()));
    problem["b"] = b;
    std::ofstream(out_dir + "/problem_" + item + ".json") << problem.dump();

    SolverOptions o;
    o.rtol = 1e-6;
    o.atol = 1e-10;
    const int repeats = n <= 60 ? 21 : n <= 240 ? 7 : 3;
    json result = {{"N", n}};
    for (const auto ls : {LinearSolver::SundialsDense, LinearSolver::EigenLU, LinearSolver::Structured}) {
      o.linear_solver = ls;
      const auto [seconds, sol] = timed_solve(p, o, repeats);
      const std::string key = ls == LinearSolver::EigenLU      ? "eigen_lu"
                              : ls == LinearSolver::Structured ? "structured"
                                                               : "sundials_dense";
      result[key] = {{"median_s", seconds},           {"steps", sol.stats.steps},
                     {"rhs_evals", sol.stats.rhs_evals}, {"jacobian_evals", sol.stats.jacobian_evals},
                     {"linear_setups", sol.stats.linear_setups}};
      result["m_final"] = to_vector(sol.m.col(sol.m.cols() - 1));
    }
    std::ofstream(out_dir + "/millkin_" + item + ".json") << result.dump();
    std::fprintf(stderr, "millkin N=%zu done\n", n);
  }
  return 0;
}

// Cumulative passing at the sieves of the ratio-2 grid (shared by every grid here) at every output time.
Eigen::MatrixXd passing_on_coarse_sieves(const Solution& s, std::size_t n_classes) {
  const std::size_t stride = (n_classes - 1) / static_cast<std::size_t>(kOctaves);
  Eigen::MatrixXd P(static_cast<Eigen::Index>(kOctaves) + 1, s.m.cols());
  for (Eigen::Index t = 0; t < s.m.cols(); ++t) {
    const Eigen::VectorXd full = cumulative_passing(s.m.col(t));
    for (Eigen::Index k = 0; k < P.rows(); ++k) P(k, t) = full[k * static_cast<Eigen::Index>(stride)];
  }
  return P;
}

int accuracy() {
  const std::size_t reference_n = 8 * static_cast<std::size_t>(kOctaves) + 1;  // ratio 2^(1/8)
  SolverOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-16;
  const Eigen::MatrixXd reference = passing_on_coarse_sieves(solve(bench_problem(reference_n), kTimes, tight), reference_n);
  std::printf("| grid ratio | N | rtol | atol | median time (ms) | steps | max error of m vs same grid at rtol 1e-12 "
              "| max error in passing vs fine-grid reference |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& [label, per_octave] : std::vector<std::pair<const char*, std::size_t>>{{"2", 1}, {"2^(1/2)", 2}, {"2^(1/4)", 4}}) {
    const std::size_t n = per_octave * static_cast<std::size_t>(kOctaves) + 1;
    const Problem p = bench_problem(n);
    const Solution same_grid_reference = solve(p, kTimes, tight);
    for (double rtol : {1e-3, 1e-4, 1e-6, 1e-8, 1e-10}) {
      SolverOptions o;
      o.rtol = rtol;
      o.atol = rtol * 1e-4;
      const auto [seconds, sol] = timed_solve(p, o, 9);
      const double error = (passing_on_coarse_sieves(sol, n) - reference).cwiseAbs().maxCoeff();
      const double solver_error = (sol.m - same_grid_reference.m).cwiseAbs().maxCoeff();
      std::printf("| %s | %zu | %.0e | %.0e | %.3f | %ld | %.2e | %.2e |\n", label, n, rtol, o.atol, 1e3 * seconds,
                  sol.stats.steps, solver_error, error);
    }
  }
  std::printf("\nReference: ratio 2^(1/8) (N = %zu), rtol 1e-12, atol 1e-16; error = max over the 13 ratio-2 sieves "
              "and the %zu output times of |P - P_ref|.\n",
              reference_n, kTimes.size());
  return 0;
}

int split(const std::string& list) {
  std::printf("| N | power law, structured (ms) | power law, SUNDIALS dense (ms) | split power law (auto = dense) (ms) | "
              "split / structured | steps (both) | max |m_split - m_power| |\n|---|---|---|---|---|---|---|\n");
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto n = static_cast<std::size_t>(std::stoul(item));
    const Problem power = bench_problem(n);
    Problem split_problem = power;
    split_problem.F = std::make_shared<SplitPowerLawEffectiveness>(power.grid.representative_sizes(), 1.0, 1.0, 1.0);
    SolverOptions o;
    o.rtol = 1e-6;
    o.atol = 1e-10;
    const int repeats = n <= 60 ? 21 : 7;
    o.linear_solver = LinearSolver::Structured;
    const auto [t_structured, s_power] = timed_solve(power, o, repeats);
    o.linear_solver = LinearSolver::SundialsDense;
    const auto [t_dense, s_dense] = timed_solve(power, o, repeats);
    o.linear_solver = LinearSolver::Auto;  // no rank-one dF: falls back to the dense direct solver
    const auto [t_split, s_split] = timed_solve(split_problem, o, repeats);
    std::printf("| %zu | %.3f | %.3f | %.3f | %.2f | %ld / %ld | %.1e |\n", n, 1e3 * t_structured, 1e3 * t_dense,
                1e3 * t_split, t_split / t_structured, s_power.stats.steps, s_split.stats.steps,
                (s_split.m - s_power.m).cwiseAbs().maxCoeff());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "scaling" && argc == 4) return scaling(argv[2], argv[3]);
  if (mode == "tight" && argc == 4) return tight(argv[2], argv[3]);
  if (mode == "profile" && argc == 5) return profile(std::stoul(argv[2]), argv[3], std::stoi(argv[4]));
  if (mode == "accuracy") return accuracy();
  if (mode == "precision" && argc == 2) return precision();
  if (mode == "split" && argc == 3) return split(argv[2]);
  std::fprintf(stderr, "usage: pbm-bench scaling OUT_DIR N1,N2,... | pbm-bench tight OUT_DIR N1,N2,... | pbm-bench accuracy | pbm-bench precision | pbm-bench split N1,N2,...\n");
  return 2;
}
