#include "pbm/grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace millkin::pbm {

SizeGrid SizeGrid::geometric(double top_size, double ratio, std::size_t n_classes) {
  if (!(top_size > 0.0) || !std::isfinite(top_size)) throw std::invalid_argument("SizeGrid: top size must be > 0");
  if (!(ratio > 1.0) || !std::isfinite(ratio)) throw std::invalid_argument("SizeGrid: ratio must be > 1");
  if (n_classes < 2) throw std::invalid_argument("SizeGrid: at least 2 classes (one plus the sink)");
  std::vector<double> upper(n_classes);
  // Powers rather than repeated division, so a long series does not accumulate rounding.
  for (std::size_t i = 0; i < n_classes; ++i) upper[i] = top_size * std::pow(ratio, -static_cast<double>(i));
  return SizeGrid(std::move(upper));
}

SizeGrid SizeGrid::from_upper_sizes(std::vector<double> upper_sizes) { return SizeGrid(std::move(upper_sizes)); }

SizeGrid::SizeGrid(std::vector<double> upper_sizes) : upper_(std::move(upper_sizes)) {
  const std::size_t n = upper_.size();
  if (n < 2) throw std::invalid_argument("SizeGrid: at least 2 upper sizes");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(upper_[i] > 0.0) || !std::isfinite(upper_[i]))
      throw std::invalid_argument("SizeGrid: upper size " + std::to_string(i) + " must be finite and > 0");
    if (i > 0 && !(upper_[i] < upper_[i - 1]))
      throw std::invalid_argument("SizeGrid: upper sizes must be strictly decreasing (index " + std::to_string(i) + ")");
  }
  representative_.resize(n);
  for (std::size_t i = 0; i + 1 < n; ++i) representative_[i] = std::sqrt(upper_[i] * upper_[i + 1]);
  const double sink_ratio = upper_[n - 2] / upper_[n - 1];
  representative_[n - 1] = upper_[n - 1] / std::sqrt(sink_ratio);
}

double SizeGrid::lower(std::size_t i) const {
  const std::size_t n = size();
  if (i + 1 < n) return upper_[i + 1];
  return upper_[n - 1] * upper_[n - 1] / upper_[n - 2];
}

}  // namespace millkin::pbm
