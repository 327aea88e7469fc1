// The Kaplan-Meier estimate for right-censored per-trial values — a breakdown speed
// whose ramp ended before the tracker broke, a recovery still running when the
// trial ended: such a value is only a lower bound, so a mean would be biased low.
// What summary.csv reports for them (docs/design.md §11): the median of the
// product-limit survival curve S(x) = P(X > x) and its 95% interval from the
// linear Greenwood band (the median's interval as survival packages give it with a
// "plain" band), plus the counts of exact and censored values.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace poltrack {

struct KaplanMeierMedian {
  double median = 0.0;                    // smallest exact value where S <= 1/2; NaN if S stays above
  double ci95_lo = 0.0;                   // ... where S - 1.96 se(S) <= 1/2 (se: Greenwood's)
  double ci95_hi = 0.0;                   // ... where S + 1.96 se(S) <= 1/2; NaN: unbounded above
  std::int64_t events = 0, censored = 0;  // exact and censored values (non-finite ones left out)
};

// One step of the product-limit curve, at an exact value.
struct KaplanMeierStep {
  double x = 0.0;         // the value
  double at_risk = 0.0;   // values >= x (censored ones at x included)
  double deaths = 0.0;    // exact values equal to x
  double survival = 1.0;  // S(x) = prod over steps <= x of (1 - deaths / at_risk)
  double se = 0.0;        // Greenwood: S(x) sqrt(sum over steps <= x of deaths / (at_risk (at_risk - deaths)))
};

// `values`: (value, censored) pairs; censored means the true value exceeds it.
// Non-finite values are left out.
std::vector<KaplanMeierStep> kaplan_meier_curve(std::vector<std::pair<double, bool>> values);
KaplanMeierMedian kaplan_meier_median(std::vector<std::pair<double, bool>> values);

}  // namespace poltrack
