// Effectiveness fits with correlated observation errors (SharedError): every mechanistic F of a class divides
// by one mono bed's k, so its error is shared by the whole column. Checked by Monte Carlo on the paper's
// layout (4 / 2 / 1 mm, binary 4 + 1 mm at 7 fines fractions: 14 points): over many data sets drawn with a
// known column error, the generalised fit's reported SEs match the scatter of its estimates, and the fit that
// takes the points as independent understates that scatter. And the scale of the residuals: sigmas stated in
// proportion to the observed F bias the fit, ln F does not (FitEffectivenessLnF).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/fit_effectiveness.hpp"

namespace millkin::pbm {
namespace {

const std::vector<double> kSizes = {4e-3, 2e-3, 1e-3};

// The split power law fitted to the 24 Dec paper-scale run (docs/study.md): kappa 3.2, omega_a 0.385, omega_d 0.694.
constexpr double kKappa = 3.2, kOmegaA = 0.385, kOmegaD = 0.694;

struct Column {
  double relative_mono, relative_bed;  // relative SEs of k(mono) and k(bed)
};

// The paper's sweep: the binary 4 + 1 mm at 7 fines fractions, both classes, with their true F.
struct SweepPoint {
  std::vector<double> m;
  std::size_t i;
  double F;
};
std::vector<SweepPoint> paper_sweep() {
  const SplitPowerLawEffectiveness truth(kSizes, kKappa, kOmegaA, kOmegaD);
  std::vector<SweepPoint> points;
  for (double fines : {0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9}) {
    Eigen::VectorXd m(3);
    m << 1.0 - fines, 0.0, fines;
    Eigen::VectorXd F;
    truth.evaluate(m, F);
    for (std::size_t i : {std::size_t{0}, std::size_t{2}}) points.push_back({{m.data(), m.data() + 3}, i, F[static_cast<Eigen::Index>(i)]});
  }
  return points;
}

// One data set: F_obs = F (1 + e_bed - e_mono(class)), the mono error drawn once per class; sigma the
// delta-method SE of the ratio, of F_obs as the study computes it (or of the true F); with `shared`, the mono
// part named as shared by the class's points.
enum class SigmaOf { Observed, Truth };
std::vector<EffectivenessObservation> draw(const Column& c, bool shared, std::mt19937_64& rng,
                                           SigmaOf sigma_of = SigmaOf::Observed) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double mono_error[3] = {c.relative_mono * gauss(rng), 0.0, c.relative_mono * gauss(rng)};
  std::vector<EffectivenessObservation> data;
  for (const auto& p : paper_sweep()) {
    const double observed = p.F * (1.0 + c.relative_bed * gauss(rng) - mono_error[p.i]);
    const double scale = sigma_of == SigmaOf::Observed ? observed : p.F;
    EffectivenessObservation o{p.m, p.i, observed, scale * std::hypot(c.relative_mono, c.relative_bed), {}};
    if (shared) o.shared.push_back({p.i, scale * c.relative_mono});
    data.push_back(std::move(o));
  }
  return data;
}

struct Scatter {
  double empirical_sd = 0.0, median_se = 0.0, coverage_2se = 0.0;
};

Scatter scatter_of(const std::vector<double>& values, std::vector<double> ses, double truth) {
  Scatter s;
  double mean = 0.0;
  for (double v : values) mean += v / values.size();
  for (double v : values) s.empirical_sd += (v - mean) * (v - mean) / (values.size() - 1.0);
  s.empirical_sd = std::sqrt(s.empirical_sd);
  for (std::size_t k = 0; k < values.size(); ++k) s.coverage_2se += (std::fabs(values[k] - truth) <= 2.0 * ses[k]) / double(values.size());
  std::nth_element(ses.begin(), ses.begin() + ses.size() / 2, ses.end());
  s.median_se = ses[ses.size() / 2];
  return s;
}

// kappa_omega_a and kappa_omega_d over `sets` data sets of each kind.
std::vector<Scatter> fit_many(const Column& c, bool shared, int sets) {
  std::mt19937_64 rng(20261224);
  std::vector<double> a, a_se, d, d_se;
  for (int k = 0; k < sets; ++k) {
    const FitReport r = fit_split_power_law_effectiveness(kSizes, draw(c, shared, rng), {1.0, 1.0, 2.0});
    a.push_back(r.parameter("kappa_omega_a").value);
    a_se.push_back(r.parameter("kappa_omega_a").standard_error);
    d.push_back(r.parameter("kappa_omega_d").value);
    d_se.push_back(r.parameter("kappa_omega_d").standard_error);
  }
  return {scatter_of(a, a_se, kKappa * kOmegaA), scatter_of(d, d_se, kKappa * kOmegaD)};
}

// 500 data sets: the empirical SD has a relative SE of 1/sqrt(1000) = 3 %, so the tolerances below are several
// of those. (scipy's least_squares on the same draws, /work/gls/mc.py style: WLS SE/SD 0.25 and 1.06,
// GLS 0.91 and 0.97.)
TEST(FitEffectivenessSharedErrors, StandardErrorsMatchTheScatterWhenTheMonoErrorIsShared) {
  const Column mono_dominated{0.10, 0.05};
  const auto gls = fit_many(mono_dominated, true, 500);
  const auto wls = fit_many(mono_dominated, false, 500);
  for (std::size_t p = 0; p < 2; ++p) {
    SCOPED_TRACE(p == 0 ? "kappa_omega_a" : "kappa_omega_d");
    std::printf("%s: SE/SD generalised %.2f (2-SE coverage %.2f, SD %.4f), independent %.2f (%.2f, SD %.4f)\n",
                p == 0 ? "kappa_omega_a" : "kappa_omega_d", gls[p].median_se / gls[p].empirical_sd, gls[p].coverage_2se,
                gls[p].empirical_sd, wls[p].median_se / wls[p].empirical_sd, wls[p].coverage_2se, wls[p].empirical_sd);
    EXPECT_GT(gls[p].median_se / gls[p].empirical_sd, 0.75);
    EXPECT_LT(gls[p].median_se / gls[p].empirical_sd, 1.3);
    EXPECT_GT(gls[p].coverage_2se, 0.85);
  }
  // Taking the points as independent: kappa_omega_a's SE is a fraction of its scatter (a column shift is
  // read as 7 independent confirmations), and the estimate itself scatters more than the generalised fit's.
  EXPECT_LT(wls[0].median_se / wls[0].empirical_sd, 0.5);
  EXPECT_LT(wls[0].coverage_2se, 0.7);
  EXPECT_LT(gls[0].empirical_sd, 0.7 * wls[0].empirical_sd);
}

TEST(FitEffectivenessSharedErrors, NoSharedPartIsTheWeightedFit) {
  std::mt19937_64 rng(7);
  auto data = draw({0.07, 0.12}, true, rng);
  auto independent = data;
  for (auto& o : independent) o.shared.clear();
  // A shared part that no other point names changes nothing: the covariance stays diagonal.
  for (std::size_t k = 0; k < data.size(); ++k) data[k].shared[0].source = 100 + k;
  const FitReport a = fit_split_power_law_effectiveness(kSizes, data), b = fit_split_power_law_effectiveness(kSizes, independent);
  for (const char* name : {"kappa", "kappa_omega_a", "kappa_omega_d"}) {
    EXPECT_DOUBLE_EQ(a.parameter(name).value, b.parameter(name).value) << name;
    EXPECT_DOUBLE_EQ(a.parameter(name).standard_error, b.parameter(name).standard_error) << name;
  }
}

// The most a fit takes (kMaxObservations = 2000): 143 of the paper's sweeps of 14 points (the last one cut), each
// sweep with its own two mono sources; the dense whitening is 2000 × 2000. Recovers the truth within 3 SE (its SE
// is 0.6 % here: sigma is that of the true F, since a sigma in proportion to the observed F, the study's
// delta-method SE in F, weighs the low draws more and biases kappa omega_a: 1.204 against 1.232, 4 SE here; the
// study fits ln F for that, FitEffectivenessLnF); one more point is refused.
TEST(FitEffectivenessSharedErrors, TheLargestFitAllowedFits) {
  std::mt19937_64 rng(3);
  std::vector<EffectivenessObservation> data;
  for (std::size_t sweep = 0; data.size() < kMaxObservations; ++sweep)
    for (auto o : draw({0.07, 0.12}, true, rng, SigmaOf::Truth))
      if (data.size() < kMaxObservations) {
        o.shared[0].source += 3 * sweep;
        data.push_back(std::move(o));
      }
  const auto start = std::chrono::steady_clock::now();
  const FitReport r = fit_split_power_law_effectiveness(kSizes, data, {1.0, 1.0, 2.0});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu points: %d iterations, %.2f s\n", data.size(), r.iterations, seconds);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.parameter("kappa_omega_a").value, kKappa * kOmegaA, 3.0 * r.parameter("kappa_omega_a").standard_error);
  EXPECT_NEAR(r.parameter("kappa_omega_d").value, kKappa * kOmegaD, 3.0 * r.parameter("kappa_omega_d").standard_error);
  data.push_back(data.front());
  EXPECT_THROW(fit_split_power_law_effectiveness(kSizes, data), std::invalid_argument);
}

// The study's F: a ratio of two k means, F_obs = F (1 + e_bed) / (1 + e_mono(class)), with sigmas as the study
// states them from its data: in F, the observed F times the relative errors (the delta method); in ln F, the
// relative errors themselves; or, as a reference no study has, in F from the true F.
enum class Stated { ObservedF, LnF, TrueF };
std::vector<EffectivenessObservation> draw_ratio(const Column& c, Stated stated, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double mono_error[3] = {c.relative_mono * gauss(rng), 0.0, c.relative_mono * gauss(rng)};
  std::vector<EffectivenessObservation> data;
  for (const auto& p : paper_sweep()) {
    const double observed = p.F * (1.0 + c.relative_bed * gauss(rng)) / (1.0 + mono_error[p.i]);
    const double scale = stated == Stated::LnF ? 1.0 : stated == Stated::ObservedF ? observed : p.F;
    data.push_back({p.m, p.i, observed, scale * std::hypot(c.relative_mono, c.relative_bed), {{p.i, scale * c.relative_mono}}});
  }
  return data;
}

struct Bias {
  double a = 0.0, d = 0.0;  // (mean - truth) / SD over the data sets, kappa_omega_a and kappa_omega_d
  Scatter scatter_a;
};

Bias bias_of(const Column& c, Stated stated, int sets) {
  std::mt19937_64 rng(20261225);
  const auto residuals = stated == Stated::LnF ? ResidualScale::LnF : ResidualScale::F;
  std::vector<double> a, a_se, d;
  for (int k = 0; k < sets; ++k) {
    const FitReport r = fit_split_power_law_effectiveness(kSizes, draw_ratio(c, stated, rng), {1.0, 1.0, 2.0},
                                                          kFitIterations, residuals);
    a.push_back(r.parameter("kappa_omega_a").value);
    a_se.push_back(r.parameter("kappa_omega_a").standard_error);
    d.push_back(r.parameter("kappa_omega_d").value);
  }
  const Scatter sa = scatter_of(a, a_se, kKappa * kOmegaA), sd = scatter_of(d, d, kKappa * kOmegaD);
  double mean_a = 0.0, mean_d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    mean_a += a[k] / a.size();
    mean_d += d[k] / d.size();
  }
  return {(mean_a - kKappa * kOmegaA) / sa.empirical_sd, (mean_d - kKappa * kOmegaD) / sd.empirical_sd, sa};
}

// 600 data sets of the paper's layout: a mean's SE is 1/sqrt(600) = 0.04 SD. scipy on the same kind of draws
// (`/usr/bin/python3 bench/study/fit_scale_mc.py`, 600 sets): kappa_omega_a -0.29 SD in F with observed-F sigmas,
// -0.01 in ln F, +0.02 with the true F's sigmas; kappa_omega_d +0.03, +0.14, +0.17 (the ln F fit is as near the
// truth as the reference; what both keep of kappa_omega_d's is the form's own curvature over a sweep's 14
// points, which no weighting removes).
TEST(FitEffectivenessLnF, LnFResidualsRemoveTheBiasOfSigmasInProportionToTheObservedF) {
  const Column paper_like{0.07, 0.12};
  const Bias observed = bias_of(paper_like, Stated::ObservedF, 600), ln = bias_of(paper_like, Stated::LnF, 600),
             reference = bias_of(paper_like, Stated::TrueF, 600);
  std::printf("kappa_omega_a bias / SD: F with observed-F sigmas %+.3f, ln F %+.3f, F with true-F sigmas %+.3f\n"
              "kappa_omega_d bias / SD: %+.3f, %+.3f, %+.3f; ln F SE/SD of kappa_omega_a %.2f (2-SE coverage %.2f)\n",
              observed.a, ln.a, reference.a, observed.d, ln.d, reference.d,
              ln.scatter_a.median_se / ln.scatter_a.empirical_sd, ln.scatter_a.coverage_2se);
  EXPECT_LT(observed.a, -0.2);  // the low draws' weight
  EXPECT_LT(std::fabs(ln.a), 0.1);
  EXPECT_NEAR(ln.a, reference.a, 0.1);
  EXPECT_NEAR(ln.d, reference.d, 0.1);
  EXPECT_GT(ln.scatter_a.median_se / ln.scatter_a.empirical_sd, 0.75);
  EXPECT_LT(ln.scatter_a.median_se / ln.scatter_a.empirical_sd, 1.3);
}

// On exact data every scale has the same optimum, the truth.
TEST(FitEffectivenessLnF, ExactDataGiveTheTruthOnEitherScale) {
  std::mt19937_64 rng(5);
  auto data = draw_ratio({0.0, 0.0}, Stated::LnF, rng);
  for (auto& o : data) {
    o.sigma = 0.1;
    o.shared.clear();
  }
  for (const auto residuals : {ResidualScale::F, ResidualScale::LnF}) {
    const FitReport r = fit_split_power_law_effectiveness(kSizes, data, {1.0, 1.0, 2.0}, kFitIterations, residuals);
    EXPECT_NEAR(r.parameter("kappa_omega_a").value, kKappa * kOmegaA, 1e-6);
    EXPECT_NEAR(r.parameter("kappa_omega_d").value, kKappa * kOmegaD, 1e-6);
    EXPECT_NEAR(r.parameter("kappa").value, kKappa, 1e-4);
  }
}

TEST(FitEffectivenessLnF, AnFThatIsNotPositiveIsRefusedInLnF) {
  std::mt19937_64 rng(9);
  auto data = draw_ratio({0.05, 0.05}, Stated::LnF, rng);
  data[3].F = 0.0;
  EXPECT_NO_THROW(fit_power_law_effectiveness(kSizes, data));  // F is a value like any other in F
  try {
    fit_power_law_effectiveness(kSizes, data, {}, kFitIterations, ResidualScale::LnF);
    ADD_FAILURE() << "F = 0 accepted in ln F";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observed F must be > 0"), std::string::npos) << e.what();
  }
}

TEST(FitEffectivenessSharedErrors, SharedPartsMustLeaveEachPointAnErrorOfItsOwn) {
  std::mt19937_64 rng(11);
  const auto good = draw({0.07, 0.12}, true, rng);
  auto expect_rejected = [&](auto mutate, const std::string& says) {
    auto data = good;
    mutate(data);
    try {
      fit_power_law_effectiveness(kSizes, data);
      ADD_FAILURE() << "accepted: " << says;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expect_rejected([](auto& d) { d[2].shared[0].sigma = d[2].sigma; }, "must be below its sigma");
  expect_rejected([](auto& d) { d[2].shared[0].sigma = -1.0; }, "must be >= 0");
  expect_rejected([](auto& d) { d[2].shared.push_back(d[2].shared[0]); }, "names the shared source 0 twice");
}

}  // namespace
}  // namespace millkin::pbm
