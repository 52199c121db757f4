#include "pbm/spec.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>

#include "common/validation.hpp"
#include "pbm/bounded_effectiveness.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/tabulated_effectiveness.hpp"

namespace millkin::pbm {

namespace {

using nlohmann::json;

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Field reader: every check adds to the shared FieldErrors and returns what it could read.
class Reader {
 public:
  explicit Reader(FieldErrors& errors) : errors_(errors) {}

  void error(const std::string& pointer, const std::string& reason) { errors_.add(pointer, reason); }

  bool object(const json& j, const std::string& pointer) {
    if (j.is_object()) return true;
    error(pointer, "must be an object");
    return false;
  }

  void only_keys(const json& j, const std::string& pointer, std::set<std::string> allowed) {
    for (const auto& [key, value] : j.items())
      if (!allowed.count(key)) error(pointer + "/" + key, "unknown field");
  }

  // A number in [lo, hi] (open ends where asked). Empty when missing (error if required) or invalid.
  std::optional<double> number(const json& obj, const std::string& pointer, const std::string& key, double lo,
                               double hi, bool required, bool lo_open = false, bool hi_open = false) {
    const std::string where = pointer + "/" + key;
    if (!obj.contains(key)) {
      if (required) error(where, "is required");
      return std::nullopt;
    }
    return check_number(obj.at(key), where, lo, hi, lo_open, hi_open);
  }

  std::optional<double> check_number(const json& v, const std::string& where, double lo, double hi, bool lo_open = false,
                                     bool hi_open = false) {
    if (!v.is_number()) {
      error(where, "must be a number");
      return std::nullopt;
    }
    const double x = v.get<double>();
    const bool below = lo_open ? !(x > lo) : !(x >= lo);
    const bool above = hi_open ? !(x < hi) : !(x <= hi);
    if (!std::isfinite(x) || below || above) {
      error(where, std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]") +
                       ", got " + num(x));
      return std::nullopt;
    }
    return x;
  }

  std::optional<long> integer(const json& obj, const std::string& pointer, const std::string& key, long lo, long hi,
                              bool required) {
    const std::string where = pointer + "/" + key;
    if (!obj.contains(key)) {
      if (required) error(where, "is required");
      return std::nullopt;
    }
    const json& v = obj.at(key);
    if (!v.is_number_integer()) {
      error(where, "must be an integer");
      return std::nullopt;
    }
    const long x = v.get<long>();
    if (x < lo || x > hi) {
      error(where, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
      return std::nullopt;
    }
    return x;
  }

  std::optional<std::string> choice(const json& obj, const std::string& pointer, const std::string& key,
                                    const std::vector<std::string>& options, std::optional<std::string> fallback) {
    const std::string where = pointer + "/" + key;
    if (!obj.contains(key)) {
      if (!fallback) error(where, "is required");
      return fallback;
    }
    const json& v = obj.at(key);
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
    if (v.is_string())
      for (const auto& o : options)
        if (v.get<std::string>() == o) return o;
    error(where, "must be one of " + list);
    return std::nullopt;
  }

  // An array of numbers each in [lo, hi]; length in [min_len, max_len]. Empty optional when invalid.
  std::optional<std::vector<double>> numbers(const json& v, const std::string& where, double lo, double hi,
                                             std::size_t min_len, std::size_t max_len) {
    if (!v.is_array()) {
      error(where, "must be an array of numbers");
      return std::nullopt;
    }
    if (v.size() < min_len || v.size() > max_len) {
      error(where, "must have " + std::to_string(min_len) + (min_len == max_len ? "" : " to " + std::to_string(max_len)) +
                       " entries, got " + std::to_string(v.size()));
      return std::nullopt;
    }
    std::vector<double> out;
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto x = check_number(v[i], where + "/" + std::to_string(i), lo, hi);
      ok = ok && x.has_value();
      out.push_back(x.value_or(0.0));
    }
    if (!ok) return std::nullopt;
    return out;
  }

 private:
  FieldErrors& errors_;
};

// [lo, hi] with 0 < lo <= 1 <= hi <= kMaxEffectivenessBound; each end named by its own pointer.
std::optional<EffectivenessBounds> read_bounds(Reader& r, const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 2) {
    r.error(where, "must be [lo, hi], two numbers with 0 < lo <= 1 <= hi <= " + num(kMaxEffectivenessBound));
    return std::nullopt;
  }
  const auto lo = r.check_number(v[0], where + "/0", 0.0, 1.0, true);
  const auto hi = r.check_number(v[1], where + "/1", 1.0, kMaxEffectivenessBound);
  if (!lo || !hi) return std::nullopt;
  return EffectivenessBounds{*lo, *hi};
}

std::optional<SizeGrid> read_grid(Reader& r, const json& spec) {
  const std::string ptr = "/grid";
  if (!spec.contains("grid")) {
    r.error(ptr, "is required");
    return std::nullopt;
  }
  const json& g = spec.at("grid");
  if (!r.object(g, ptr)) return std::nullopt;
  if (g.contains("upper_sizes")) {
    r.only_keys(g, ptr, {"upper_sizes"});
    const auto u = r.numbers(g.at("upper_sizes"), ptr + "/upper_sizes", 0.0, 1.0, 2, kMaxClasses);
    if (!u) return std::nullopt;
    bool ok = true;
    for (std::size_t i = 0; i < u->size(); ++i) {
      if (!((*u)[i] > 0.0)) {
        r.error(ptr + "/upper_sizes/" + std::to_string(i), "must be > 0 (metres)");
        ok = false;
      } else if (i > 0 && !((*u)[i] < (*u)[i - 1])) {
        r.error(ptr + "/upper_sizes/" + std::to_string(i),
                "sizes must be strictly decreasing, got " + num((*u)[i]) + " after " + num((*u)[i - 1]));
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return SizeGrid::from_upper_sizes(*u);
  }
  r.only_keys(g, ptr, {"top_size", "ratio", "classes"});
  const auto top = r.number(g, ptr, "top_size", 0.0, 1.0, true, true);
  const auto ratio = r.number(g, ptr, "ratio", 1.0, 10.0, false, true);
  const auto classes = r.integer(g, ptr, "classes", 2, static_cast<long>(kMaxClasses), true);
  if (!top || !classes || (g.contains("ratio") && !ratio)) return std::nullopt;
  return SizeGrid::geometric(*top, ratio.value_or(std::sqrt(2.0)), static_cast<std::size_t>(*classes));
}

struct RateRead {
  Eigen::VectorXd S;
  std::optional<AustinRateParams> austin;
};

std::optional<RateRead> read_rates(Reader& r, const json& spec, const SizeGrid* grid) {
  const std::string ptr = "/breakage_rate";
  if (!spec.contains("breakage_rate")) {
    r.error(ptr, "is required");
    return std::nullopt;
  }
  const json& j = spec.at("breakage_rate");
  if (!r.object(j, ptr)) return std::nullopt;
  const auto form = r.choice(j, ptr, "form", {"austin", "table"}, std::string("austin"));
  if (!form) return std::nullopt;
  if (*form == "table") {
    r.only_keys(j, ptr, {"form", "S"});
    if (!j.contains("S")) {
      r.error(ptr + "/S", "is required");
      return std::nullopt;
    }
    const auto S = r.numbers(j.at("S"), ptr + "/S", 0.0, 1e300, 1, kMaxClasses);
    if (!S || !grid) return std::nullopt;
    const std::size_t n = grid->size();
    if (S->size() != n && S->size() + 1 != n) {
      r.error(ptr + "/S", "must have N = " + std::to_string(n) + " or N-1 entries, got " + std::to_string(S->size()));
      return std::nullopt;
    }
    if (S->size() == n && S->back() != 0.0) {
      r.error(ptr + "/S/" + std::to_string(n - 1), "the sink's rate must be 0");
      return std::nullopt;
    }
    return RateRead{tabulated_rates(*S, *grid), std::nullopt};
  }
  r.only_keys(j, ptr, {"form", "A", "alpha", "mu", "Lambda"});
  AustinRateParams p;
  const auto A = r.number(j, ptr, "A", 0.0, 1e15, true);
  const auto alpha = r.number(j, ptr, "alpha", 0.0, 5.0, true);
  const auto mu = r.number(j, ptr, "mu", 0.0, 1.0, false, true);
  const auto Lambda = r.number(j, ptr, "Lambda", 0.0, 20.0, j.contains("mu"));
  if (!A || !alpha || (j.contains("mu") && (!mu || !Lambda)) || !grid) return std::nullopt;
  p.A = *A;
  p.alpha = *alpha;
  p.mu = mu.value_or(0.0);
  p.Lambda = Lambda.value_or(0.0);
  return RateRead{austin_rates(p, *grid), p};
}

struct DistributionRead {
  Eigen::MatrixXd b;
  std::optional<AustinDistributionParams> austin;
};

std::optional<DistributionRead> read_distribution(Reader& r, const json& spec, const SizeGrid* grid) {
  const std::string ptr = "/breakage_distribution";
  if (!spec.contains("breakage_distribution")) {
    r.error(ptr, "is required");
    return std::nullopt;
  }
  const json& j = spec.at("breakage_distribution");
  if (!r.object(j, ptr)) return std::nullopt;
  const auto form = r.choice(j, ptr, "form", {"austin", "matrix"}, std::string("austin"));
  if (!form) return std::nullopt;
  if (*form == "matrix") {
    r.only_keys(j, ptr, {"form", "b"});
    if (!j.contains("b") || !j.at("b").is_array()) {
      r.error(ptr + "/b", "is required: an N x N array of arrays, b[i][j] the fraction from class j into class i");
      return std::nullopt;
    }
    if (!grid) return std::nullopt;
    const auto n = static_cast<Eigen::Index>(grid->size());
    const json& rows = j.at("b");
    if (static_cast<Eigen::Index>(rows.size()) != n) {
      r.error(ptr + "/b", "must have N = " + std::to_string(n) + " rows, got " + std::to_string(rows.size()));
      return std::nullopt;
    }
    Eigen::MatrixXd b(n, n);
    bool ok = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto row = r.numbers(rows[static_cast<std::size_t>(i)], ptr + "/b/" + std::to_string(i), 0.0, 1.0,
                                 static_cast<std::size_t>(n), static_cast<std::size_t>(n));
      if (!row) {
        ok = false;
        continue;
      }
      for (Eigen::Index q = 0; q < n; ++q) b(i, q) = (*row)[static_cast<std::size_t>(q)];
    }
    if (!ok) return std::nullopt;
    for (Eigen::Index q = 0; q < n; ++q) {
      double sum = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (i <= q && b(i, q) != 0.0)
          r.error(ptr + "/b/" + std::to_string(i) + "/" + std::to_string(q),
                  "must be 0: material breaks only into finer classes (i > j)");
        if (i > q) sum += b(i, q);
      }
      if (q + 1 < n && std::abs(sum - 1.0) > kColumnSumTolerance) {
        std::ostringstream msg;
        msg.precision(17);
        msg << "column " << q << " (b[i][" << q << "] over i > " << q << ") sums to " << sum << ", must be 1 within "
            << kColumnSumTolerance;
        r.error(ptr + "/b", msg.str());
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return DistributionRead{b, std::nullopt};
  }
  r.only_keys(j, ptr, {"form", "phi", "gamma", "beta", "delta"});
  AustinDistributionParams p;
  const auto phi = r.number(j, ptr, "phi", 0.0, 1.0, true);
  const auto gamma = r.number(j, ptr, "gamma", 0.0, 10.0, true, true);
  const auto beta = r.number(j, ptr, "beta", 0.0, 20.0, true, true);
  const auto delta = r.number(j, ptr, "delta", -5.0, 5.0, false);
  if (!phi || !gamma || !beta || (j.contains("delta") && !delta) || !grid) return std::nullopt;
  p.phi = *phi;
  p.gamma = *gamma;
  p.beta = *beta;
  p.delta = delta.value_or(0.0);
  for (std::size_t q = 0; q + 1 < grid->size(); ++q) {
    const double phi_q = austin_phi(p, *grid, q);
    if (!(phi_q >= 0.0 && phi_q <= 1.0)) {
      r.error(ptr + "/delta", "gives phi_j = phi (u_1/u_j)^delta = " + num(phi_q) + " outside [0, 1] at class " +
                                  std::to_string(q));
      return std::nullopt;
    }
  }
  return DistributionRead{austin_breakage_matrix(p, *grid), p};
}

struct EffectivenessRead {
  std::shared_ptr<const EffectivenessFactor> F;
  std::string form;
  double kappa = 0.0, omega = 0.0, floor = kDefaultFloor;
  std::optional<EffectivenessBounds> bounds{};
};

std::optional<EffectivenessRead> read_form(Reader& r, const json& spec, const SizeGrid* grid);

// The form, wrapped in its bound when /effectiveness/bounds is given (both read, so both report their errors).
std::optional<EffectivenessRead> read_effectiveness(Reader& r, const json& spec, const SizeGrid* grid) {
  auto read = read_form(r, spec, grid);
  const json* j = spec.contains("effectiveness") ? &spec.at("effectiveness") : nullptr;
  if (!j || !j->is_object() || !j->contains("bounds") || (read && !read->F)) return read;  // "none" refused it
  const auto bounds = read_bounds(r, j->at("bounds"), "/effectiveness/bounds");
  if (!read || !bounds) return std::nullopt;
  read->bounds = bounds;
  read->F = std::make_shared<BoundedEffectiveness>(read->F, *bounds);
  return read;
}

std::optional<EffectivenessRead> read_form(Reader& r, const json& spec, const SizeGrid* grid) {
  const std::string ptr = "/effectiveness";
  if (!spec.contains("effectiveness")) return EffectivenessRead{nullptr, "none"};
  const json& j = spec.at("effectiveness");
  if (!r.object(j, ptr)) return std::nullopt;
  const auto form = r.choice(j, ptr, "form", {"none", "power_law", "split_power_law", "saturating", "table"},
                             std::string("power_law"));
  if (!form) return std::nullopt;
  if (*form == "none") {
    r.only_keys(j, ptr, {"form", "bounds"});
    if (j.contains("bounds")) r.error(ptr + "/bounds", "has no effect with form none (F = 1 lies inside every bound)");
    return EffectivenessRead{nullptr, "none"};
  }
  if (*form == "table") {
    r.only_keys(j, ptr, {"form", "interpolation", "power", "fines_class", "points", "bounds"});
    const auto interpolation =
        r.choice(j, ptr, "interpolation", {"inverse_distance", "fines_fraction"}, std::string("inverse_distance"));
    const auto power = r.number(j, ptr, "power", 1.0, 10.0, false, true);
    const long n = grid ? static_cast<long>(grid->size()) : 2;
    const auto fines_class = r.integer(j, ptr, "fines_class", 1, n - 1, *interpolation == "fines_fraction");
    if (!j.contains("points") || !j.at("points").is_array() || j.at("points").empty()) {
      r.error(ptr + "/points", "is required: a non-empty array of {m, F}");
      return std::nullopt;
    }
    if (!grid || !interpolation) return std::nullopt;
    std::vector<TabulatedPoint> points;
    bool ok = true;
    for (std::size_t k = 0; k < j.at("points").size(); ++k) {
      const json& pt = j.at("points")[k];
      const std::string where = ptr + "/points/" + std::to_string(k);
      if (!r.object(pt, where)) {
        ok = false;
        continue;
      }
      r.only_keys(pt, where, {"m", "F"});
      if (!pt.contains("m") || !pt.contains("F")) {
        r.error(where, "needs m (composition) and F (N values)");
        ok = false;
        continue;
      }
      const auto m = r.numbers(pt.at("m"), where + "/m", 0.0, 1.0, grid->size(), grid->size());
      const auto F = r.numbers(pt.at("F"), where + "/F", 0.0, 1e6, grid->size(), grid->size());
      if (!m || !F) {
        ok = false;
        continue;
      }
      points.push_back({*m, *F});
    }
    if (!ok || (j.contains("power") && !power) || (j.contains("fines_class") && !fines_class)) return std::nullopt;
    try {
      auto F = std::make_shared<TabulatedEffectiveness>(
          grid->size(), points,
          *interpolation == "fines_fraction" ? TabulatedEffectiveness::Interpolation::FinesFraction
                                             : TabulatedEffectiveness::Interpolation::InverseDistance,
          power.value_or(2.0), static_cast<std::size_t>(fines_class.value_or(1)));
      return EffectivenessRead{F, "table"};
    } catch (const std::invalid_argument& e) {
      r.error(ptr + "/points", e.what());
      return std::nullopt;
    }
  }
  const bool split = *form == "split_power_law";
  if (split) r.only_keys(j, ptr, {"form", "kappa", "omega_a", "omega_d", "floor", "bounds"});
  else r.only_keys(j, ptr, {"form", "kappa", "omega", "floor", "bounds"});
  const bool power_law = *form == "power_law" || split;
  const auto kappa = power_law ? r.number(j, ptr, "kappa", -4.0, 4.0, true) : r.number(j, ptr, "kappa", 0.0, 1e6, true);
  // The split form has one weight exponent per side (coarser neighbours omega_a, finer omega_d), same limits.
  const auto omega = r.number(j, ptr, split ? "omega_a" : "omega", 0.0, 3.0, true);
  const auto omega_d = split ? r.number(j, ptr, "omega_d", 0.0, 3.0, true) : omega;
  const auto floor = r.number(j, ptr, "floor", 0.0, 1.0, false, true);
  if (!kappa || !omega || !omega_d || (j.contains("floor") && !floor) || !grid) return std::nullopt;
  const auto& x = grid->representative_sizes();
  const double log_span = std::log(x.front() / x.back());
  // Weights (x_q/x_i)^omega must be representable.
  const auto representable = [&](const char* name, double value) {
    if (value * log_span <= 600.0) return true;
    r.error(ptr + "/" + name, std::string(name) + " * ln(x_1/x_N) must be <= 600 (weights (x_q/x_i)^" + name +
                                  " representable), got " + num(value * log_span));
    return false;
  };
  const bool omega_ok = representable(split ? "omega_a" : "omega", *omega);
  if (!omega_ok || (split && !representable("omega_d", *omega_d))) return std::nullopt;
  EffectivenessRead out{nullptr, *form, *kappa, *omega, floor.value_or(kDefaultFloor)};
  if (split) out.F = std::make_shared<SplitPowerLawEffectiveness>(x, out.kappa, *omega, *omega_d, out.floor);
  else if (power_law) out.F = std::make_shared<PowerLawEffectiveness>(x, out.kappa, out.omega, out.floor);
  else out.F = std::make_shared<SaturatingEffectiveness>(x, out.kappa, out.omega, out.floor);
  return out;
}

std::optional<Eigen::VectorXd> read_m0(Reader& r, const json& spec, const SizeGrid* grid) {
  if (!spec.contains("m0")) {
    r.error("/m0", "is required: N initial mass fractions");
    return std::nullopt;
  }
  if (!grid) return std::nullopt;
  const auto m0 = r.numbers(spec.at("m0"), "/m0", 0.0, 1.0, grid->size(), grid->size());
  if (!m0) return std::nullopt;
  double sum = 0.0;
  for (double v : *m0) sum += v;
  if (std::abs(sum - 1.0) > kMassRenormaliseTolerance) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "must sum to 1 within " << kMassRenormaliseTolerance << " (renormalised inside that), got " << sum;
    r.error("/m0", msg.str());
    return std::nullopt;
  }
  return Eigen::Map<const Eigen::VectorXd>(m0->data(), static_cast<Eigen::Index>(m0->size()));
}

std::optional<std::vector<double>> read_times(Reader& r, const json& v, const std::string& ptr, bool positive) {
  const auto times = r.numbers(v, ptr, 0.0, 1e12, 1, kMaxTimes);
  if (!times) return std::nullopt;
  for (std::size_t k = 0; k < times->size(); ++k) {
    if (positive && !((*times)[k] > 0.0)) {
      r.error(ptr + "/" + std::to_string(k), "must be > 0");
      return std::nullopt;
    }
    if (k > 0 && !((*times)[k] > (*times)[k - 1])) {
      r.error(ptr + "/" + std::to_string(k), "times must be strictly increasing, got " + num((*times)[k]) + " after " +
                                                 num((*times)[k - 1]));
      return std::nullopt;
    }
  }
  return times;
}

SolverOptions read_solver(Reader& r, const json& spec) {
  SolverOptions o;
  if (!spec.contains("solver")) return o;
  const std::string ptr = "/solver";
  const json& j = spec.at("solver");
  if (!r.object(j, ptr)) return o;
  r.only_keys(j, ptr, {"method", "rtol", "atol", "max_steps", "jacobian", "positivity", "linear_solver"});
  if (const auto m = r.choice(j, ptr, "method", {"auto", "exact", "cvode"}, std::string("auto")))
    o.method = *m == "exact" ? Method::Exact : *m == "cvode" ? Method::Cvode : Method::Auto;
  o.rtol = r.number(j, ptr, "rtol", 1e-14, 1e-2, false).value_or(o.rtol);
  o.atol = r.number(j, ptr, "atol", 1e-20, 1e-2, false).value_or(o.atol);
  o.max_steps = r.integer(j, ptr, "max_steps", 1, 100000000, false).value_or(o.max_steps);
  if (const auto jac = r.choice(j, ptr, "jacobian", {"analytic", "difference_quotient"}, std::string("analytic")))
    o.jacobian = *jac == "analytic" ? JacobianKind::Analytic : JacobianKind::DifferenceQuotient;
  if (const auto pos = r.choice(j, ptr, "positivity", {"projection", "constraints", "none"}, std::string("projection")))
    o.positivity = *pos == "projection" ? Positivity::Projection
                   : *pos == "constraints" ? Positivity::Constraints
                                           : Positivity::None;
  if (const auto ls = r.choice(j, ptr, "linear_solver", {"auto", "sundials_dense", "eigen_lu", "structured"},
                              std::string("auto")))
    o.linear_solver = *ls == "eigen_lu"         ? LinearSolver::EigenLU
                      : *ls == "sundials_dense" ? LinearSolver::SundialsDense
                      : *ls == "structured"     ? LinearSolver::Structured
                                                : LinearSolver::Auto;
  return o;
}

std::optional<FitSpec> read_fit(Reader& r, const json& spec, const SizeGrid* grid) {
  if (!spec.contains("fit")) return std::nullopt;
  const std::string ptr = "/fit";
  const json& j = spec.at("fit");
  if (!r.object(j, ptr)) return std::nullopt;
  FitSpec fit;
  const auto kind = r.choice(j, ptr, "kind", {"effectiveness", "batch_milling"}, std::nullopt);
  if (!kind) return std::nullopt;
  fit.max_iterations = static_cast<int>(r.integer(j, ptr, "max_iterations", 1, 10000, false).value_or(100));
  if (!grid) return std::nullopt;
  const std::size_t n = grid->size();
  if (*kind == "effectiveness") {
    fit.kind = FitSpec::Kind::Effectiveness;
    r.only_keys(j, ptr, {"kind", "max_iterations", "observations"});
    if (!j.contains("observations") || !j.at("observations").is_array() || j.at("observations").size() < 2) {
      r.error(ptr + "/observations", "is required: at least 2 {m, class, F, sigma?}");
      return std::nullopt;
    }
    for (std::size_t k = 0; k < j.at("observations").size(); ++k) {
      const json& o = j.at("observations")[k];
      const std::string where = ptr + "/observations/" + std::to_string(k);
      if (!r.object(o, where)) continue;
      r.only_keys(o, where, {"m", "class", "F", "sigma"});
      EffectivenessObservation obs;
      std::optional<std::vector<double>> m;
      if (o.contains("m")) m = r.numbers(o.at("m"), where + "/m", 0.0, 1.0, n, n);
      else r.error(where + "/m", "is required");
      const auto cls = r.integer(o, where, "class", 0, static_cast<long>(n) - 1, true);
      const auto F = r.number(o, where, "F", 0.0, 1e6, true);
      const auto sigma = r.number(o, where, "sigma", 0.0, 1e6, false, true);
      if (!m || !cls || !F || (o.contains("sigma") && !sigma)) continue;
      obs.composition = *m;
      obs.class_index = static_cast<std::size_t>(*cls);
      obs.F = *F;
      obs.sigma = sigma.value_or(1.0);
      fit.observations.push_back(std::move(obs));
    }
    return fit;
  }
  fit.kind = FitSpec::Kind::BatchMilling;
  r.only_keys(j, ptr, {"kind", "max_iterations", "free", "data"});
  if (!j.contains("free") || !j.at("free").is_array() || j.at("free").empty()) {
    r.error(ptr + "/free", "is required: the names of the parameters to fit");
  } else {
    const auto& names = batch_milling_parameter_names();
    for (std::size_t k = 0; k < j.at("free").size(); ++k) {
      const json& v = j.at("free")[k];
      const bool known = v.is_string() && std::find(names.begin(), names.end(), v.get<std::string>()) != names.end();
      if (!known) r.error(ptr + "/free/" + std::to_string(k), "must be one of A, alpha, mu, Lambda, phi, gamma, beta, kappa, omega");
      else fit.free.push_back(v.get<std::string>());
    }
  }
  if (!j.contains("data") || !j.at("data").is_object()) {
    r.error(ptr + "/data", "is required: {times, m}");
    return fit;
  }
  const json& d = j.at("data");
  r.only_keys(d, ptr + "/data", {"times", "m"});
  std::optional<std::vector<double>> times;
  if (d.contains("times")) times = read_times(r, d.at("times"), ptr + "/data/times", true);
  else r.error(ptr + "/data/times", "is required");
  if (!d.contains("m") || !d.at("m").is_array()) {
    r.error(ptr + "/data/m", "is required: one array of N mass fractions per time");
    return fit;
  }
  if (!times) return fit;
  if (d.at("m").size() != times->size()) {
    r.error(ptr + "/data/m", "must have one row per time (" + std::to_string(times->size()) + "), got " +
                                 std::to_string(d.at("m").size()));
    return fit;
  }
  fit.data.times = *times;
  fit.data.m.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(times->size()));
  for (std::size_t t = 0; t < times->size(); ++t) {
    const auto row = r.numbers(d.at("m")[t], ptr + "/data/m/" + std::to_string(t), 0.0, 1.0, n, n);
    if (!row) continue;
    for (std::size_t i = 0; i < n; ++i) fit.data.m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(t)) = (*row)[i];
  }
  return fit;
}

}  // namespace

std::optional<EffectivenessBounds> parse_effectiveness_bounds(const json& value, const std::string& pointer,
                                                              FieldErrors& errors) {
  Reader r(errors);
  return read_bounds(r, value, pointer);
}

PbmSpec parse_pbm_spec(const json& spec) {
  FieldErrors errors;
  Reader r(errors);
  if (!spec.is_object()) {
    errors.add("", "the spec must be a JSON object");
    errors.throw_if_any();
  }
  r.only_keys(spec, "", {"grid", "breakage_rate", "breakage_distribution", "effectiveness", "m0", "times", "solver", "fit"});
  const auto grid = read_grid(r, spec);
  const SizeGrid* g = grid ? &*grid : nullptr;
  const auto rates = read_rates(r, spec, g);
  const auto distribution = read_distribution(r, spec, g);
  const auto effectiveness = read_effectiveness(r, spec, g);
  const auto m0 = read_m0(r, spec, g);
  std::optional<std::vector<double>> times;
  if (spec.contains("times")) times = read_times(r, spec.at("times"), "/times", false);
  else r.error("/times", "is required: output times, strictly increasing, >= 0");
  const SolverOptions solver = read_solver(r, spec);
  auto fit = read_fit(r, spec, g);
  if (effectiveness && effectiveness->F && !effectiveness->F->is_identity() && solver.method == Method::Exact)
    r.error("/solver/method", "\"exact\" needs a linear problem (no effectiveness, or kappa = 0)");
  const bool austin = rates && rates->austin && distribution && distribution->austin && effectiveness &&
                      (effectiveness->form == "none" || effectiveness->form == "power_law");
  if (fit && fit->kind == FitSpec::Kind::BatchMilling && rates && distribution && effectiveness && !austin)
    r.error("/fit/kind", "batch_milling needs Austin breakage_rate and breakage_distribution and a power_law (or no) "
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
