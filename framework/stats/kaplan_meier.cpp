#include "framework/stats/kaplan_meier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poltrack {

namespace {

void sort_for_the_curve(std::vector<std::pair<double, bool>>& values) {
  std::erase_if(values, [](const auto& v) { return !std::isfinite(v.first); });
  // Ties: exact values before censored ones, which were still at risk there.
  std::sort(values.begin(), values.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && !a.second && b.second);
  });
}

}  // namespace

std::vector<KaplanMeierStep> kaplan_meier_curve(std::vector<std::pair<double, bool>> values) {
  sort_for_the_curve(values);
  std::vector<KaplanMeierStep> curve;
  double survival = 1.0, greenwood = 0.0;
  std::size_t i = 0;
  while (i < values.size()) {
    const double x = values[i].first;
    const auto at_risk = static_cast<double>(values.size() - i);
    double deaths = 0.0;
    std::size_t j = i;
    for (; j < values.size() && values[j].first == x; ++j) deaths += values[j].second ? 0.0 : 1.0;
    i = j;
    if (deaths == 0.0) continue;
    survival *= 1.0 - deaths / at_risk;
    if (at_risk > deaths) greenwood += deaths / (at_risk * (at_risk - deaths));
    curve.push_back({x, at_risk, deaths, survival, survival * std::sqrt(greenwood)});
  }
  return curve;
}

KaplanMeierMedian kaplan_meier_median(std::vector<std::pair<double, bool>> values) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double z = 1.959963984540054;  // the standard normal's 0.975 quantile
  KaplanMeierMedian out{nan, nan, nan, 0, 0};
  for (const auto& v : values)
    if (std::isfinite(v.first)) ++(v.second ? out.censored : out.events);
  // The median and its interval: where S and its lower and upper bands first reach
  // 1/2 — within rounding, as the product (1 - 1/n)(1 - 1/(n-1))... reaches exactly
  // 1/2 at an even n's middle value only in exact arithmetic.
  constexpr double half = 0.5 * (1.0 + 1e-12);
  for (const KaplanMeierStep& st : kaplan_meier_curve(std::move(values))) {
    if (std::isnan(out.median) && st.survival <= half) out.median = st.x;
    if (std::isnan(out.ci95_lo) && st.survival - z * st.se <= half) out.ci95_lo = st.x;
    if (std::isnan(out.ci95_hi) && st.survival + z * st.se <= half) out.ci95_hi = st.x;
  }
  return out;
}

}  // namespace poltrack
