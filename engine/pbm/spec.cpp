#include "pbm/spec.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "common/spec_reader.hpp"
#include "common/validation.hpp"
#include "pbm/bounded_effectiveness.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/tabulated_effectiveness.hpp"

namespace millkin::pbm {

namespace {

using nlohmann::json;

constexpr EffectivenessForm kDefaultForm = EffectivenessForm::PowerLaw;  // /effectiveness given without a form
constexpr double kMaxWeightExponent = 3.0;  // omega (omega_a, omega_d) of the power-law family

// [lo, hi] with 0 < lo <= 1 <= hi <= kMaxEffectivenessBound; each end named by its own pointer.
std::optional<EffectivenessBounds> read_bounds(const json& v, const std::string& where, FieldErrors& errors) {
  if (!v.is_array() || v.size() != 2) {
    errors.add(where, "must be [lo, hi], two numbers with 0 < lo <= 1 <= hi <= " + format_number(kMaxEffectivenessBound));
    return std::nullopt;
  }
  const auto lo = number_at(v[0], child_pointer(where, 0), errors).range(0.0, 1.0).open_below().get();
  const auto hi = number_at(v[1], child_pointer(where, 1), errors).range(1.0, kMaxEffectivenessBound).get();
  if (!lo || !hi) return std::nullopt;
  return EffectivenessBounds{*lo, *hi};
}

// Explicit class boundaries, coarse to fine.
std::optional<SizeGrid> read_upper_sizes(SpecObject& g) {
  const auto u = g.numbers("upper_sizes").range(0.0, 1.0).size(2, kMaxClasses).get();
  g.finish();
  if (!u) return std::nullopt;
  bool ok = true;
  for (std::size_t i = 0; i < u->size(); ++i) {
    if (!((*u)[i] > 0.0)) {
      g.error("upper_sizes", i, "must be > 0 (metres)");
      ok = false;
    } else if (i > 0 && !((*u)[i] < (*u)[i - 1])) {
      g.error("upper_sizes", i, "sizes must be strictly decreasing, got " + format_number((*u)[i]) + " after " +
                                    format_number((*u)[i - 1]));
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return SizeGrid::from_upper_sizes(*u);
}

std::optional<SizeGrid> read_grid(SpecObject& root) {
  SpecObject g = root.required_object("grid");
  if (!g.valid()) return std::nullopt;
  if (g.has("upper_sizes")) return read_upper_sizes(g);
  const auto top = g.number("top_size").range(0.0, 1.0).open_below().required().get();
  const auto ratio = g.number("ratio").range(1.0, 10.0).open_below().get_or(std::sqrt(2.0));
  const auto classes = g.integer("classes").range(2, static_cast<std::int64_t>(kMaxClasses)).required().get();
  g.finish();
  if (!top || !ratio || !classes) return std::nullopt;
  try {
    return SizeGrid::geometric(*top, *ratio, static_cast<std::size_t>(*classes));
  } catch (const std::invalid_argument& e) {  // sizes that underflow to equal (a top_size near 1e-308)
    g.error("top_size", "gives no grid of distinct sizes with this ratio and number of classes (" + std::string(e.what()) + ")");
    return std::nullopt;
  }
}

struct RateRead {
  Eigen::VectorXd S;
  std::optional<AustinRateParams> austin;
};

std::optional<RateRead> read_rate_table(SpecObject& j, const SizeGrid* grid) {
  const auto S = j.numbers("S").range(0.0, 1e300).size(1, kMaxClasses).required().get();
  j.finish();
  if (!S || !grid) return std::nullopt;
  const std::size_t n = grid->size();
  if (S->size() != n && S->size() + 1 != n) {
    j.error("S", "must have N = " + std::to_string(n) + " or N-1 entries, got " + std::to_string(S->size()));
    return std::nullopt;
  }
  if (S->size() == n && S->back() != 0.0) {
    j.error("S", n - 1, "the sink's rate must be 0");
    return std::nullopt;
  }
  return RateRead{tabulated_rates(*S, *grid), std::nullopt};
}

// The section `name` and its "form", one of `forms` (the first is the default); nullopt, with the error
// recorded, when the section is missing or the form is not one of them.
std::optional<std::pair<SpecObject, std::string>> read_form_section(SpecObject& root, const std::string& name,
                                                                     std::vector<std::string> forms) {
  SpecObject j = root.required_object(name);
  if (!j.valid()) return std::nullopt;
  const std::string fallback = forms.front();
  const auto form = j.text("form").one_of(std::move(forms)).get_or(fallback);
  if (!form) return std::nullopt;
  return std::pair{std::move(j), *form};
}

std::optional<RateRead> read_rates(SpecObject& root, const SizeGrid* grid) {
  auto section = read_form_section(root, "breakage_rate", {"austin", "table"});
  if (!section) return std::nullopt;
  auto& [j, form] = *section;
  if (form == "table") return read_rate_table(j, grid);
  const auto A = j.number("A").range(0.0, 1e15).required().get();
  const auto alpha = j.number("alpha").range(0.0, 5.0).required().get();
  const auto mu = j.number("mu").range(0.0, 1.0).open_below().get_or(0.0);
  auto lambda = j.number("Lambda").range(0.0, 20.0);
  if (j.has("mu")) lambda.required();  // the Austin knee needs both
  const auto Lambda = lambda.get_or(0.0);
  j.finish();
  if (!A || !alpha || !mu || !Lambda || !grid) return std::nullopt;
  const AustinRateParams p{*A, *alpha, *mu, *Lambda};
  return RateRead{austin_rates(p, *grid), p};
}

struct DistributionRead {
  Eigen::MatrixXd b;
  std::optional<AustinDistributionParams> austin;
};

// b[i][j]: the fraction of class j's broken mass that goes to class i; below the diagonal, columns summing to 1.
std::optional<DistributionRead> read_distribution_matrix(SpecObject& j, const SizeGrid* grid) {
  const json* rows = j.get("b");
  j.finish();
  if (!rows || !rows->is_array()) {
    j.error("b", "is required: an N x N array of arrays, b[i][j] the fraction from class j into class i");
    return std::nullopt;
  }
  if (!grid) return std::nullopt;
  const auto n = static_cast<Eigen::Index>(grid->size());
  if (static_cast<Eigen::Index>(rows->size()) != n) {
    j.error("b", "must have N = " + std::to_string(n) + " rows, got " + std::to_string(rows->size()));
    return std::nullopt;
  }
  Eigen::MatrixXd b(n, n);
  bool ok = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto row = numbers_at((*rows)[static_cast<std::size_t>(i)], child_pointer(j.pointer_of("b"), static_cast<std::size_t>(i)),
                                j.errors()).range(0.0, 1.0).size(static_cast<std::size_t>(n)).get();
    if (!row) ok = false;
    else for (Eigen::Index q = 0; q < n; ++q) b(i, q) = (*row)[static_cast<std::size_t>(q)];
  }
  if (!ok) return std::nullopt;
  for (Eigen::Index q = 0; q < n; ++q) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i <= q && b(i, q) != 0.0)
        j.errors().add(j.pointer_of("b") + "/" + std::to_string(i) + "/" + std::to_string(q),
                       "must be 0: material breaks only into finer classes (i > j)");
      if (i > q) sum += b(i, q);
    }
    if (q + 1 < n && std::abs(sum - 1.0) > kColumnSumTolerance) {
      j.error("b", "column " + std::to_string(q) + " (b[i][" + std::to_string(q) + "] over i > " + std::to_string(q) +
                       ") sums to " + format_number(sum, 17) + ", must be 1 within " + format_number(kColumnSumTolerance, 17));
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return DistributionRead{b, std::nullopt};
}

std::optional<DistributionRead> read_distribution(SpecObject& root, const SizeGrid* grid) {
  auto section = read_form_section(root, "breakage_distribution", {"austin", "matrix"});
  if (!section) return std::nullopt;
  auto& [j, form] = *section;
  if (form == "matrix") return read_distribution_matrix(j, grid);
  const auto phi = j.number("phi").range(0.0, 1.0).required().get();
  const auto gamma = j.number("gamma").range(0.0, 10.0).open_below().required().get();
  const auto beta = j.number("beta").range(0.0, 20.0).open_below().required().get();
  const auto delta = j.number("delta").range(-5.0, 5.0).get_or(0.0);
  j.finish();
  if (!phi || !gamma || !beta || !delta || !grid) return std::nullopt;
  const AustinDistributionParams p{*phi, *gamma, *beta, *delta};
  for (std::size_t q = 0; q + 1 < grid->size(); ++q) {
    const double phi_q = austin_phi(p, *grid, q);
    if (!(phi_q >= 0.0 && phi_q <= 1.0)) {
      j.error("delta", "gives phi_j = phi (u_1/u_j)^delta = " + format_number(phi_q) + " outside [0, 1] at class " +
                           std::to_string(q));
      return std::nullopt;
    }
  }
  return DistributionRead{austin_breakage_matrix(p, *grid), p};
}

struct EffectivenessRead {
  std::shared_ptr<const EffectivenessFactor> F;
  EffectivenessForm form = EffectivenessForm::None;
  double kappa = 0.0, omega = 0.0, floor = kDefaultFloor;
  std::optional<EffectivenessBounds> bounds{};
};

// One tabulated point {m, F} of the table form.
std::optional<TabulatedPoint> read_point(const json& value, const std::string& where, std::size_t n, FieldErrors& errors) {
  SpecObject pt(value, where, errors);
  if (!pt.valid()) return std::nullopt;
  const bool has_m = pt.has("m"), has_F = pt.has("F");
  if (!has_m || !has_F) {
    pt.finish();
    errors.add(where, "needs m (composition) and F (N values)");
    return std::nullopt;
  }
  const auto m = pt.numbers("m").range(0.0, 1.0).size(n).get();
  const auto F = pt.numbers("F").range(0.0, 1e6).size(n).get();
  pt.finish();
  if (!m || !F) return std::nullopt;
  return TabulatedPoint{*m, *F};
}

std::optional<EffectivenessRead> read_table_form(SpecObject& j, const SizeGrid* grid) {
  const auto interpolation =
      j.text("interpolation").one_of({"inverse_distance", "fines_fraction"}).get_or("inverse_distance");
  const bool by_fines = interpolation && *interpolation == "fines_fraction";
  const auto power = j.number("power").range(1.0, 10.0).open_below().get_or(2.0);
  auto fines = j.integer("fines_class").range(1, grid ? static_cast<std::int64_t>(grid->size()) - 1 : 1);
  if (by_fines) fines.required();
  const auto fines_class = fines.get_or(1);
  const json* points = j.get("points");
  j.finish();
  if (!points || !points->is_array() || points->empty()) {
    j.error("points", "is required: a non-empty array of {m, F}");
    return std::nullopt;
  }
  if (!grid || !interpolation) return std::nullopt;
  std::vector<TabulatedPoint> table;
  bool ok = true;
  for (std::size_t k = 0; k < points->size(); ++k) {
    const auto p = read_point((*points)[k], child_pointer(j.pointer_of("points"), k), grid->size(), j.errors());
    if (p) table.push_back(*p);
    else ok = false;
  }
  if (!ok || !power || !fines_class) return std::nullopt;
  try {
    const auto how = by_fines ? TabulatedEffectiveness::Interpolation::FinesFraction
                              : TabulatedEffectiveness::Interpolation::InverseDistance;
    auto F = std::make_shared<TabulatedEffectiveness>(grid->size(), table, how, *power, static_cast<std::size_t>(*fines_class));
    return EffectivenessRead{F, EffectivenessForm::Table};
  } catch (const std::invalid_argument& e) {
    j.error("points", e.what());
    return std::nullopt;
  }
}

// A parametric form (effectiveness_forms.hpp): kappa within the form's limits, its weight exponent(s) (the
// split power law: one per side, coarser neighbours omega_a, finer omega_d, same limits) and the floor.
std::optional<EffectivenessRead> read_parametric_form(SpecObject& j, const EffectivenessFormEntry& form,
                                                      const SizeGrid* grid) {
  const bool split = !form.omega_d.empty();
  const auto kappa = j.number("kappa").within(form.kappa).required().get();
  const std::string omega_key(form.omega), omega_d_key(form.omega_d);
  const auto omega = j.number(omega_key).range(0.0, kMaxWeightExponent).required().get();
  const auto omega_d = split ? j.number(omega_d_key).range(0.0, kMaxWeightExponent).required().get() : omega;
  const auto floor = j.number("floor").range(0.0, 1.0).open_below().get_or(kDefaultFloor);
  j.finish();
  if (!kappa || !omega || !omega_d || !floor || !grid) return std::nullopt;
  const auto& x = grid->representative_sizes();
  const double log_span = std::log(x.front() / x.back());
  // Weights (x_q/x_i)^omega must be representable.
  const auto representable = [&](const std::string& name, double value) {
    if (value * log_span <= 600.0) return true;
    j.error(name, name + " * ln(x_1/x_N) must be <= 600 (weights (x_q/x_i)^" + name +
                      " representable), got " + format_number(value * log_span));
    return false;
  };
  const bool omega_ok = representable(omega_key, *omega);
  if (!omega_ok || (split && !representable(omega_d_key, *omega_d))) return std::nullopt;
  EffectivenessRead out{nullptr, form.key, *kappa, *omega, *floor};
  out.F = form.make(x, {out.kappa, *omega, *omega_d, out.floor});
  return out;
}

std::optional<EffectivenessRead> read_form(SpecObject& j, const SizeGrid* grid) {
  const auto name = j.text("form").one_of(kEffectivenessForms.names()).get_or(kEffectivenessForms.name_of(kDefaultForm));
  if (!name) return std::nullopt;
  const EffectivenessFormEntry& form = *kEffectivenessForms.find(*name);
  if (form.key == EffectivenessForm::Table) return read_table_form(j, grid);
  if (form.make) return read_parametric_form(j, form, grid);
  j.finish();
  if (j.has("bounds")) j.error("bounds", "has no effect with form none (F = 1 lies inside every bound)");
  return EffectivenessRead{nullptr, EffectivenessForm::None};
}

// The form, wrapped in its bound when /effectiveness/bounds is given (both read, so both report their errors).
std::optional<EffectivenessRead> read_effectiveness(SpecObject& root, const SizeGrid* grid) {
  if (!root.has("effectiveness")) return EffectivenessRead{nullptr, EffectivenessForm::None};
  SpecObject j = root.object("effectiveness");
  if (!j.valid()) return std::nullopt;
  const json* given = j.get("bounds");  // every form but none takes one
  auto read = read_form(j, grid);
  if (!given || (read && !read->F)) return read;  // "none" refused it
  const auto bounds = read_bounds(*given, j.pointer_of("bounds"), j.errors());
  if (!read || !bounds) return std::nullopt;
  read->bounds = bounds;
  read->F = std::make_shared<BoundedEffectiveness>(read->F, *bounds);
  return read;
}

std::optional<Eigen::VectorXd> read_m0(SpecObject& root, const SizeGrid* grid) {
  if (!root.has("m0")) {
    root.error("m0", "is required: N initial mass fractions");
    return std::nullopt;
  }
  if (!grid) return std::nullopt;
  const auto m0 = root.numbers("m0").range(0.0, 1.0).size(grid->size()).get();
  if (!m0) return std::nullopt;
  double sum = 0.0;
  for (double v : *m0) sum += v;
  if (std::abs(sum - 1.0) > kMassRenormaliseTolerance) {
    root.error("m0", "must sum to 1 within " + format_number(kMassRenormaliseTolerance) +
                         " (renormalised inside that), got " + format_number(sum, 15));
    return std::nullopt;
  }
  return Eigen::Map<const Eigen::VectorXd>(m0->data(), static_cast<Eigen::Index>(m0->size()));
}

// Output (or data) times: strictly increasing, >= 0 (> 0 where `positive`).
std::optional<std::vector<double>> read_times(NumbersField field, bool positive, FieldErrors& errors) {
  const auto times = field.range(0.0, 1e12).size(1, kMaxTimes).get();
  if (!times) return std::nullopt;
  for (std::size_t k = 0; k < times->size(); ++k) {
    const std::string at = child_pointer(field.pointer(), k);
    if (positive && !((*times)[k] > 0.0)) {
      errors.add(at, "must be > 0");
      return std::nullopt;
    }
    if (k > 0 && !((*times)[k] > (*times)[k - 1])) {
      errors.add(at, "times must be strictly increasing, got " + format_number((*times)[k]) + " after " +
                         format_number((*times)[k - 1]));
      return std::nullopt;
    }
  }
  return times;
}

SolverOptions read_solver(SpecObject& root) {
  SolverOptions o;
  SpecObject j = root.object("solver");
  if (!j.valid()) return o;
  if (const auto m = j.text("method").one_of({"auto", "exact", "cvode"}).get())
    o.method = *m == "exact" ? Method::Exact : *m == "cvode" ? Method::Cvode : Method::Auto;
  o.rtol = j.number("rtol").range(1e-14, 1e-2).or_default(o.rtol);
  o.atol = j.number("atol").range(1e-20, 1e-2).or_default(o.atol);
  o.max_steps = static_cast<long>(j.integer("max_steps").range(1, 100000000).or_default(o.max_steps));
  if (const auto jac = j.text("jacobian").one_of({"analytic", "difference_quotient"}).get())
    o.jacobian = *jac == "analytic" ? JacobianKind::Analytic : JacobianKind::DifferenceQuotient;
  if (const auto pos = j.text("positivity").one_of({"projection", "constraints", "none"}).get())
    o.positivity = *pos == "projection" ? Positivity::Projection
                   : *pos == "constraints" ? Positivity::Constraints
                                           : Positivity::None;
  if (const auto ls = j.text("linear_solver").one_of({"auto", "sundials_dense", "eigen_lu", "structured"}).get())
    o.linear_solver = *ls == "eigen_lu"         ? LinearSolver::EigenLU
                      : *ls == "sundials_dense" ? LinearSolver::SundialsDense
                      : *ls == "structured"     ? LinearSolver::Structured
                                                : LinearSolver::Auto;
  j.finish();
  return o;
}

// The parts of an observation's error that it shares with every observation naming the same source
// (pbm/fit_effectiveness.hpp), e.g. {"source": "mono 4 mm", "sigma": 0.05}: sources are names, numbered in
// the order they first appear. Their squares must sum to less than sigma², so each point keeps an error of
// its own and the covariance is positive definite.
constexpr std::size_t kMaxSharedParts = 16, kMaxSourceName = 64;
void read_shared(SpecObject& o, double sigma, std::map<std::string, std::size_t>& sources, EffectivenessObservation& obs) {
  const json* list = o.get("shared");
  if (!list) return;
  if (!list->is_array() || list->size() > kMaxSharedParts)
    return o.error("shared", "must be an array of at most " + std::to_string(kMaxSharedParts) + " {source, sigma}");
  double variance = 0.0;
  for (std::size_t k = 0; k < list->size(); ++k) {
    SpecObject part((*list)[k], child_pointer(o.pointer_of("shared"), k), o.errors());
    if (!part.valid()) continue;
    const auto source = part.text("source").required().get();
    const auto part_sigma = part.number("sigma").range(0.0, 1e6).required().get();
    if (source && (source->empty() || source->size() > kMaxSourceName))
      part.error("source", "must be a name of 1 to " + std::to_string(kMaxSourceName) + " characters");
    part.finish();
    if (!source || !part_sigma || source->empty() || source->size() > kMaxSourceName) continue;
    const std::size_t id = sources.emplace(*source, sources.size()).first->second;
    for (const auto& s : obs.shared)
      if (s.source == id) part.error("source", "is named twice in this observation's shared parts");
    obs.shared.push_back({id, *part_sigma});
    variance += *part_sigma * *part_sigma;
  }
  if (!(variance < sigma * sigma))
    o.error("shared", "the shared sigmas' squares must sum to less than sigma² (sigma = " + std::to_string(sigma) + ")");
}

// One observation {m, class, F, sigma?, shared?} of an effectiveness fit.
std::optional<EffectivenessObservation> read_observation(SpecObject& o, std::size_t n, ResidualScale residuals,
                                                         std::map<std::string, std::size_t>& sources) {
  if (!o.has("m")) o.error("m", "is required");
  const auto m = o.numbers("m").range(0.0, 1.0).size(n).get();
  const auto cls = o.integer("class").range(0, static_cast<std::int64_t>(n) - 1).required().get();
  auto F_field = o.number("F").range(0.0, 1e6).required();
  if (residuals == ResidualScale::LnF) F_field.open_below();  // ln F needs F > 0
  const auto F = F_field.get();
  const auto sigma = o.number("sigma").range(0.0, 1e6).open_below().get_or(1.0);
  EffectivenessObservation obs;
  // Read even when sigma is bad (its own error is reported), so the shared parts get theirs, not "unknown".
  read_shared(o, sigma.value_or(std::numeric_limits<double>::infinity()), sources, obs);
  o.finish();
  if (!m || !cls || !F || !sigma) return std::nullopt;
  obs.composition = *m;
  obs.class_index = static_cast<std::size_t>(*cls);
  obs.F = *F;
  obs.sigma = *sigma;
  return obs;
}

void read_observations(SpecObject& j, std::size_t n, FitSpec& fit) {
  const json* list = j.get("observations");
  j.finish();
  if (!list || !list->is_array() || list->size() < 2) {
    j.error("observations", "is required: at least 2 {m, class, F, sigma?, shared?}");
    return;
  }
  if (list->size() > kMaxObservations)
    return j.error("observations", "must hold at most " + std::to_string(kMaxObservations) + " observations, got " +
                                       std::to_string(list->size()));
  std::map<std::string, std::size_t> sources;
  for (std::size_t k = 0; k < list->size(); ++k) {
    SpecObject o((*list)[k], child_pointer(j.pointer_of("observations"), k), j.errors());
    if (!o.valid()) continue;
    if (auto obs = read_observation(o, n, fit.residual_scale, sources)) fit.observations.push_back(std::move(*obs));
  }
}

// The names of the batch-milling parameters to fit.
void read_free(SpecObject& j, FitSpec& fit) {
  const json* list = j.get("free");
  if (!list || !list->is_array() || list->empty()) return j.error("free", "is required: the names of the parameters to fit");
  const auto& names = batch_milling_parameter_names();
  for (std::size_t k = 0; k < list->size(); ++k) {
    const json& v = (*list)[k];
    const bool known = v.is_string() && std::find(names.begin(), names.end(), v.get<std::string>()) != names.end();
    if (!known) j.error("free", k, "must be one of A, alpha, mu, Lambda, phi, gamma, beta, kappa, omega");
    else fit.free.push_back(v.get<std::string>());
  }
}

// Measured {times, m}: one row of N mass fractions per time.
void read_batch_data(SpecObject& j, std::size_t n, FitSpec& fit) {
  SpecObject d = j.object("data");
  if (!d.valid()) {
    if (!j.has("data")) j.error("data", "is required: {times, m}");
    return;
  }
  if (!d.has("times")) d.error("times", "is required");
  const auto times = read_times(d.numbers("times"), true, d.errors());
  const json* rows = d.get("m");
  d.finish();
  if (!rows || !rows->is_array()) return d.error("m", "is required: one array of N mass fractions per time");
  if (!times) return;
  if (rows->size() != times->size())
    return d.error("m", "must have one row per time (" + std::to_string(times->size()) + "), got " + std::to_string(rows->size()));
  fit.data.times = *times;
  fit.data.m.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(times->size()));
  for (std::size_t t = 0; t < times->size(); ++t) {
    const auto row = numbers_at((*rows)[t], child_pointer(d.pointer_of("m"), t), d.errors()).range(0.0, 1.0).size(n).get();
    if (!row) continue;
    for (std::size_t i = 0; i < n; ++i) fit.data.m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(t)) = (*row)[i];
  }
}

std::optional<FitSpec> read_fit(SpecObject& root, const SizeGrid* grid) {
  if (!root.has("fit")) return std::nullopt;
  SpecObject j = root.object("fit");
  if (!j.valid()) return std::nullopt;
  FitSpec fit;
  const auto kind = j.text("kind").one_of({"effectiveness", "batch_milling"}).required().get();
  if (!kind) return std::nullopt;
  fit.max_iterations = static_cast<int>(j.integer("max_iterations").range(1, 10000).or_default(fit.max_iterations));
  if (!grid) return std::nullopt;
  if (*kind == "effectiveness") {
    fit.kind = FitSpec::Kind::Effectiveness;
    // /fit/residual_scale "ln_F": residuals ln F_model - ln F, sigmas (and shared parts) the SEs of ln F, i.e. relative errors of F
    // (pbm/fit_effectiveness.hpp says why that is the scale for a mechanistic F).
    const std::string f_name = residual_scale_name(ResidualScale::F), ln_f_name = residual_scale_name(ResidualScale::LnF);
    if (j.text("residual_scale").one_of({f_name, ln_f_name}).get_or(f_name) == ln_f_name) fit.residual_scale = ResidualScale::LnF;
    read_observations(j, grid->size(), fit);
    return fit;
  }
  fit.kind = FitSpec::Kind::BatchMilling;
  read_free(j, fit);
  read_batch_data(j, grid->size(), fit);
  j.finish();
  return fit;
}

}  // namespace

std::optional<EffectivenessBounds> parse_effectiveness_bounds(const json& value, const std::string& pointer,
                                                              FieldErrors& errors) {
  return read_bounds(value, pointer, errors);
}

PbmSpec parse_pbm_spec(const json& spec) {
  FieldErrors errors;
  SpecObject root(spec, "", errors);
  errors.throw_if_any();
  const auto grid = read_grid(root);
  const SizeGrid* g = grid ? &*grid : nullptr;
  const auto rates = read_rates(root, g);
  const auto distribution = read_distribution(root, g);
  const auto effectiveness = read_effectiveness(root, g);
  const auto m0 = read_m0(root, g);
  if (!root.has("times")) root.error("times", "is required: output times, strictly increasing, >= 0");
  const auto times = read_times(root.numbers("times"), false, errors);
  const SolverOptions solver = read_solver(root);
  auto fit = read_fit(root, g);
  root.finish();
  if (effectiveness && effectiveness->F && !effectiveness->F->is_identity() && solver.method == Method::Exact)
    errors.add("/solver/method", "\"exact\" needs a linear problem (no effectiveness, or kappa = 0)");
  const bool austin = rates && rates->austin && distribution && distribution->austin && effectiveness &&
                      (effectiveness->form == EffectivenessForm::None || effectiveness->form == EffectivenessForm::PowerLaw);
  if (fit && fit->kind == FitSpec::Kind::BatchMilling && rates && distribution && effectiveness && !austin)
    errors.add("/fit/kind", "batch_milling needs Austin breakage_rate and breakage_distribution and a power_law (or no) "
                         "effectiveness: they are the initial guess");
  errors.throw_if_any();

  PbmSpec out{make_problem(*grid, rates->S, distribution->b, effectiveness->F, *m0), *times, solver,
              effectiveness->form, effectiveness->bounds, std::nullopt, std::move(fit)};
  if (austin) {
    AustinModel model{*grid, *rates->austin, *distribution->austin, effectiveness->kappa, effectiveness->omega,
                      effectiveness->floor, out.problem.m0, effectiveness->bounds};
    out.austin_model = std::move(model);
  }
  return out;
}

}  // namespace millkin::pbm
