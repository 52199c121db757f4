#pragma once
// Mean and standard error over independent replicates (random packings and impact points).
#include <cmath>
#include <cstddef>
#include <limits>

namespace millkin::breakage {

// A value with its standard error.
struct Estimate {
  double mean = 0.0;
  double se = std::numeric_limits<double>::infinity();  // unknown until two replicates
};

// Welford's running mean and variance: numerically stable, one pass.
class RunningStats {
 public:
  void add(double x) {
    ++n_;
    const double d = x - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (x - mean_);
  }
  std::size_t count() const { return n_; }
  double mean() const { return mean_; }
  // Sample variance (n − 1); 0 for fewer than two values.
  double variance() const { return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : 0.0; }
  // Standard error of the mean, s / √n; infinite for fewer than two values (no spread known yet).
  double standard_error() const {
    return n_ > 1 ? std::sqrt(variance() / static_cast<double>(n_)) : std::numeric_limits<double>::infinity();
  }
  Estimate estimate() const { return {mean_, standard_error()}; }

 private:
  std::size_t n_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

// Ratio of two independent estimates, F = a / b, with first-order (delta-method) error propagation:
// (se_F / F)² = (se_a / a)² + (se_b / b)². For a = 0 the absolute form se_F = se_a / |b| is used.
inline Estimate ratio(const Estimate& a, const Estimate& b) {
  Estimate r;
  r.mean = a.mean / b.mean;
  if (a.mean == 0.0) {
    r.se = a.se / std::fabs(b.mean);
  } else {
    const double ra = a.se / a.mean, rb = b.se / b.mean;
    r.se = std::fabs(r.mean) * std::sqrt(ra * ra + rb * rb);
  }
  return r;
}

}  // namespace millkin::breakage
