// The Wilcoxon signed-rank test of paired differences (two-sided).
//
// Zero differences are dropped (Wilcoxon's convention, as R's wilcox.test);
// tied |d| get average ranks. For up to 50 non-zero differences the p-value is
// exact (the permutation distribution of W+ given the ranks, ties included);
// beyond, the normal approximation with tie and continuity corrections.
#pragma once

#include <vector>

namespace poltrack {

struct SignedRankResult {
  std::size_t n = 0;  // non-zero differences used
  double w_plus = 0;  // sum of ranks of positive differences
  double p = 1.0;     // two-sided p-value; 1 when n = 0
  bool exact = false;
};

SignedRankResult wilcoxon_signed_rank(const std::vector<double>& differences);

}  // namespace poltrack
