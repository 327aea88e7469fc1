#include "framework/stats/stats.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace poltrack {

void RunningMoments::add(double x) {
  if (!std::isfinite(x)) {
    ++bad_;
    return;
  }
  ++n_;
  const double d = x - mean_;
  mean_ += d / static_cast<double>(n_);
  m2_ += d * (x - mean_);
}

void RunningMoments::merge(const RunningMoments& o) {
  bad_ += o.bad_;
  if (o.n_ == 0) return;
  if (n_ == 0) {
    n_ = o.n_;
    mean_ = o.mean_;
    m2_ = o.m2_;
    return;
  }
  const double na = static_cast<double>(n_), nb = static_cast<double>(o.n_);
  const double n = na + nb;
  const double d = o.mean_ - mean_;
  mean_ += d * nb / n;
  m2_ += o.m2_ + d * d * na * nb / n;
  n_ += o.n_;
}

double RunningMoments::mean() const { return n_ > 0 ? mean_ : std::numeric_limits<double>::quiet_NaN(); }

double RunningMoments::variance() const {
  return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : std::numeric_limits<double>::quiet_NaN();
}

double RunningMoments::sd() const { return std::sqrt(variance()); }

double RunningMoments::ci_half_width(double level) const {
  if (n_ < 2) return std::numeric_limits<double>::quiet_NaN();
  const boost::math::students_t t(static_cast<double>(n_ - 1));
  const double q = boost::math::quantile(t, 0.5 + level / 2.0);
  return q * sd() / std::sqrt(static_cast<double>(n_));
}

}  // namespace poltrack
