// Mergeable running moments (Welford / Chan et al.) and Student-t confidence
// intervals. Moments of disjoint sets merge exactly, so partial results from
// threads or ranks combine without revisiting data. Non-finite samples are
// counted apart and excluded from the moments.
#pragma once

#include <cstdint>

namespace poltrack {

class RunningMoments {
 public:
  void add(double x);
  void merge(const RunningMoments& o);

  std::int64_t count() const { return n_; }
  std::int64_t non_finite() const { return bad_; }
  double mean() const;      // NaN when empty
  double variance() const;  // sample variance (n - 1); NaN when n < 2
  double sd() const;
  // Half-width of the two-sided confidence interval of the mean at `level`,
  // Student t with n - 1 degrees of freedom; NaN when n < 2.
  double ci_half_width(double level = 0.95) const;

 private:
  std::int64_t n_ = 0, bad_ = 0;
  double mean_ = 0.0, m2_ = 0.0;
};

}  // namespace poltrack
