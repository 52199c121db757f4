#pragma once
// The size grid of a batch-milling PBM (method.md §1): classes 1..N from coarse to fine, the last one the
// sink that holds everything below its upper size. Sizes are in metres; indices are 0-based in code.
#include <cstddef>
#include <vector>

namespace millkin::pbm {

class SizeGrid {
 public:
  // Geometric sieve series u_{i+1} = u_i / ratio from the top size, n_classes classes including the sink.
  static SizeGrid geometric(double top_size, double ratio, std::size_t n_classes);
  // Explicit upper sizes, strictly decreasing, at least two (the last is the sink's upper size). The sink's
  // representative size uses the ratio of the last two upper sizes.
  static SizeGrid from_upper_sizes(std::vector<double> upper_sizes);

  std::size_t size() const { return upper_.size(); }
  // Upper size u_i of class i (class i holds [u_{i+1}, u_i)).
  double upper(std::size_t i) const { return upper_[i]; }
  // Representative size x_i: geometric mean of the class bounds; the sink uses u_N / sqrt(r).
  double representative(std::size_t i) const { return representative_[i]; }
  const std::vector<double>& upper_sizes() const { return upper_; }
  const std::vector<double>& representative_sizes() const { return representative_; }
  // Lower bound of class i; for the sink this is the notional u_N / r used for its representative size.
  double lower(std::size_t i) const;

 private:
  explicit SizeGrid(std::vector<double> upper_sizes);
  std::vector<double> upper_;
  std::vector<double> representative_;
};

}  // namespace millkin::pbm
