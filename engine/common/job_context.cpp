#include "common/job_context.hpp"

#include <algorithm>

namespace millkin {

void JobContext::report(double fraction, std::string_view message) const {
  if (!progress_) return;
  const double f = std::clamp(fraction, 0.0, 1.0);
  progress_(lo_ + f * (hi_ - lo_), message);
}

JobContext JobContext::sub(double lo, double hi) const {
  JobContext c = *this;
  c.lo_ = lo_ + std::clamp(lo, 0.0, 1.0) * (hi_ - lo_);
  c.hi_ = lo_ + std::clamp(hi, 0.0, 1.0) * (hi_ - lo_);
  return c;
}

}  // namespace millkin
