// The batch-milling fit's cost by its two Jacobians (issue 12 §1): CVODES forward sensitivities against Ceres'
// central differences over full solves, on the same build and the same residuals (not part of CI;
// bench/pbm/run.sh runs it).
//   pbm-fit-bench fit SPEC.json REPEATS     both Jacobians REPEATS times each, alternately, on the spec's fit
//                                           (examples/pbm-fit.json: 16 classes, 7 free parameters) and on the
//                                           30-class, 4-parameter case below; markdown tables of median wall
//                                           and CPU seconds, iterations, evaluations, solves, cost, parameters
//   pbm-fit-bench profile REPEATS           only sensitivity solves of the 30-class case, for perf / callgrind
//   pbm-fit-bench sensitivities SPEC.json REPEATS
//                                           one sensitivity solve by corrector and error control (the spec's
//                                           fit at its initial guess; the 30-class case with its 4 and with all
//                                           9 parameters): median CPU time, steps, error against central
//                                           differences of rtol 1e-12 solves, against 2p + 1 plain solves
// The 30-class case: the shared example (pbm/example_problem.hpp: Austin S and B, feed in class 1) from 4 mm by
// 2^(12/29) (to ~1 um), power-law F with kappa 0.7, omega 1.0; synthetic sieve data at t = 1, 2, 5, 10, 20, 40
// (noise sigma 0.003 on the passing, seed 2024); A, alpha, kappa, omega fitted from 0.5, 0.8, 0.3, 0.5, the
// other parameters fixed at their true values.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pbm/austin_sensitivities.hpp"
#include "pbm/example_problem.hpp"
#include "pbm/fit_batch_milling.hpp"
#include "pbm/spec.hpp"

namespace {

using namespace millkin::pbm;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct FitCase {
  std::string name;
  AustinModel initial;
  BatchMillingData data;
  std::vector<std::string> free;
  SolverOptions solver;
};

FitCase spec_case(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const PbmSpec spec = parse_pbm_spec(nlohmann::json::parse(in));
  if (!spec.fit || spec.fit->kind != FitSpec::Kind::BatchMilling || !spec.austin_model)
    throw std::runtime_error(path + " has no batch_milling fit");
  const std::string file = path.substr(path.find_last_of('/') + 1);
  return {file + " (N = " + std::to_string(spec.problem.size()) + ", " + std::to_string(spec.fit->free.size()) +
              " free)",
          *spec.austin_model, spec.fit->data, spec.fit->free, spec.solver};
}

const std::vector<AustinParameter> kAllParameters = {
    AustinParameter::A,   AustinParameter::alpha, AustinParameter::mu,    AustinParameter::Lambda, AustinParameter::phi,
    AustinParameter::gamma, AustinParameter::beta, AustinParameter::kappa, AustinParameter::omega};

AustinModel thirty_class_truth() { return austin_example_model(30, 0.7, 1.0, std::pow(2.0, 12.0 / 29.0), 4e-3); }

FitCase thirty_class_case() {
  const AustinModel truth = thirty_class_truth();
  const std::vector<double> times = {1, 2, 5, 10, 20, 40};
  AustinModel guess = truth;
  guess.rate.A = 0.5;
  guess.rate.alpha = 0.8;
  guess.kappa = 0.3;
  guess.omega = 0.5;
  return {"synthetic (N = 30, 4 free: A, alpha, kappa, omega)", guess, {times, noisy_sieve_data(truth, times, 0.003, 2024)},
          {"A", "alpha", "kappa", "omega"}, {}};
}

struct Timed {
  std::optional<BatchMillingFit> last;
  std::vector<double> wall, cpu;
};

void run_once(const FitCase& c, FitJacobian jacobian, Timed& t) {
  const double w0 = wall_seconds(), c0 = cpu_seconds();
  t.last = fit_batch_milling(c.initial, c.data, c.free, c.solver, 100, jacobian);
  t.cpu.push_back(cpu_seconds() - c0);
  t.wall.push_back(wall_seconds() - w0);
}

void report_fit(const FitCase& c, int repeats) {
  Timed cd, sens;
  for (int r = 0; r < repeats; ++r) {  // alternately, so that a change of load hits both
    run_once(c, FitJacobian::CentralDifferences, cd);
    run_once(c, FitJacobian::Sensitivities, sens);
  }
  std::printf("### %s\n\n", c.name.c_str());
  std::printf("| Jacobian | median wall (s) | median CPU (s) | CPU min–max (s) | iterations | Ceres residual / Jacobian evaluations | "
              "PBM solves + sensitivity solves | steps per solve: plain / sensitivity | final cost | converged |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto* t : {&cd, &sens}) {
    const auto& f = *t->last;
    const auto per = [](long steps, long solves) { return solves ? static_cast<double>(steps) / static_cast<double>(solves) : 0.0; };
    std::printf("| %s | %.3f | %.3f | %.3f–%.3f | %d | %d / %d | %ld + %ld | %.0f / %.0f | %.10e | %s |\n",
                t == &cd ? "central differences" : "CVODES sensitivities", median(t->wall), median(t->cpu),
                *std::min_element(t->cpu.begin(), t->cpu.end()), *std::max_element(t->cpu.begin(), t->cpu.end()),
                f.report.iterations, f.effort.residual_evaluations, f.effort.jacobian_evaluations, f.effort.solves,
                f.effort.sensitivity_solves, per(f.effort.solve_steps, f.effort.solves),
                per(f.effort.sensitivity_solve_steps, f.effort.sensitivity_solves), f.report.final_cost,
                f.report.converged ? "yes" : "no");
  }
  std::printf("\nCPU-time ratio central differences / sensitivities: **%.1fx** (wall %.1fx), %d runs each.\n\n",
              median(cd.cpu) / median(sens.cpu), median(cd.wall) / median(sens.wall), repeats);
  std::printf("| parameter | central differences | sensitivities | \\|difference\\| / SE |\n|---|---|---|---|\n");
  for (const auto& name : c.free) {
    const auto& a = cd.last->report.parameter(name);
    const auto& b = sens.last->report.parameter(name);
    std::printf("| %s | %.8g ± %.4g | %.8g ± %.4g | %.1e |\n", name.c_str(), a.value, a.standard_error, b.value,
                b.standard_error, std::abs(a.value - b.value) / a.standard_error);
  }
  std::printf("\n");
}

int fit(const std::string& spec_path, int repeats) {
  report_fit(spec_case(spec_path), repeats);
  report_fit(thirty_class_case(), repeats);
  return 0;
}

// The sensitivity solve alone, by its options, against central differences.
void sensitivities(const std::string& title, const AustinModel& model, const std::vector<double>& times,
                   const std::vector<AustinParameter>& all, int repeats) {
  SolverOptions fit_tolerances;  // the fit's (fit_batch_milling.hpp)
  fit_tolerances.rtol = 1e-10;
  fit_tolerances.atol = 1e-14;
  SolverOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-16;
  std::vector<Eigen::MatrixXd> central;
  for (const AustinParameter p : all) {
    AustinParameterValues up = parameter_values(model), down = up;
    const double h = 1e-4 * std::max(std::abs(up[static_cast<std::size_t>(p)]), 1e-2);
    up[static_cast<std::size_t>(p)] += h;
    down[static_cast<std::size_t>(p)] -= h;
    central.push_back((solve(with_parameter_values(model, up).problem(), times, tight).m -
                       solve(with_parameter_values(model, down).problem(), times, tight).m) / (2.0 * h));
  }
  const Problem problem = model.problem();
  std::vector<double> plain_cpu;
  Solution plain;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_seconds();
    plain = solve(problem, times, fit_tolerances);
    plain_cpu.push_back(cpu_seconds() - c0);
  }
  const double plain_ms = 1e3 * median(plain_cpu);
  const double cd_solves = 2.0 * static_cast<double>(all.size()) + 1.0;
  std::printf("### %s: %zu parameters, rtol 1e-10, atol 1e-14 (the fit's), %d repeats\n\nPlain solve: %.3f ms CPU, "
              "%ld steps; %.0f plain solves (a central-difference Jacobian): %.2f ms.\n\n",
              title.c_str(), all.size(), repeats, plain_ms, plain.stats.steps, cd_solves, cd_solves * plain_ms);
  std::printf("| corrector | error control | median CPU (ms) | / plain solve | steps | sensitivity RHS calls | sensitivity "
              "Newton iterations (failures) | max error vs central differences (relative to max\\|dm/dp\\|) | max "
              "\\|m − m_plain\\| |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto corrector : {SensitivityCorrector::Staggered, SensitivityCorrector::Simultaneous})
    for (const bool error_control : {true, false}) {
      std::vector<double> cpu;
      SensitivitySolution sol;
      for (int r = 0; r < repeats; ++r) {
        const double c0 = cpu_seconds();
        sol = solve_austin_sensitivities(model, times, all, fit_tolerances, {corrector, error_control});
        cpu.push_back(cpu_seconds() - c0);
      }
      double error = 0.0;
      for (std::size_t j = 0; j < all.size(); ++j)
        error = std::max(error, (sol.dm[j] - central[j]).cwiseAbs().maxCoeff() / central[j].cwiseAbs().maxCoeff());
      std::printf("| %s | %s | %.3f | %.1f | %ld | %ld | %ld (%ld) | %.1e | %.1e |\n",
                  corrector == SensitivityCorrector::Staggered ? "staggered" : "simultaneous", error_control ? "on" : "off",
                  1e3 * median(cpu), 1e3 * median(cpu) / plain_ms, sol.solution.stats.steps, sol.sensitivity_rhs_evals,
                  sol.sensitivity_nonlinear_iterations, sol.sensitivity_convergence_failures, error,
                  (sol.solution.m - plain.m).cwiseAbs().maxCoeff());
    }
  std::printf("\n");
}

int sensitivities(const std::string& spec_path, int repeats) {
  const FitCase example = spec_case(spec_path);
  std::vector<AustinParameter> free;
  for (const auto& name : example.free) {
    const auto& names = batch_milling_parameter_names();
    free.push_back(static_cast<AustinParameter>(std::find(names.begin(), names.end(), name) - names.begin()));
  }
  sensitivities(example.name + " at its initial guess", example.initial, example.data.times, free, repeats);
  const FitCase thirty = thirty_class_case();
  sensitivities("N = 30 at the truth, the fit's 4", thirty_class_truth(), thirty.data.times,
                {AustinParameter::A, AustinParameter::alpha, AustinParameter::kappa, AustinParameter::omega}, repeats);
  sensitivities("N = 30 at the truth, all 9", thirty_class_truth(), thirty.data.times, kAllParameters, repeats);
  return 0;
}

// Only sensitivity solves of the 30-class case (nine parameters, the default options), for perf / callgrind.
int profile(int repeats) {
  const AustinModel model = thirty_class_truth();
  SolverOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-14;
  long steps = 0;
  for (int r = 0; r < repeats; ++r)
    steps += solve_austin_sensitivities(model, {1, 2, 5, 10, 20, 40}, kAllParameters, options).solution.stats.steps;
  std::printf("%d sensitivity solves, %ld steps\n", repeats, steps);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  try {
    if (mode == "fit" && argc == 4) return fit(argv[2], std::stoi(argv[3]));
    if (mode == "sensitivities" && argc == 4) return sensitivities(argv[2], std::stoi(argv[3]));
    if (mode == "profile" && argc == 3) return profile(std::stoi(argv[2]));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pbm-fit-bench: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: pbm-fit-bench fit SPEC.json REPEATS | pbm-fit-bench sensitivities SPEC.json REPEATS | pbm-fit-bench profile REPEATS\n");
  return 2;
}
