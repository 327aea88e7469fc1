// Log-spaced histograms of chord errors, mergeable exactly (integer counts), so
// pooled percentiles over many trials come from histograms merged across
// threads, ranks and resumed runs in any order with identical results.
//
// Bins: bin 0 holds [0, 2^-30); then `PerOctave` bins per octave, geometric,
// from 2^-30 (about 9.3e-10) up to 2^1 = 2, the largest chord; values at or above
// 2 go to the last bin. A fine histogram (64 bins per octave, relative width
// 1.1%) serves per-trial percentiles; the coarse one (16 per octave, 4.4%) is
// what is stored and merged. Coarsening sums aligned groups of fine bins.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace poltrack {

template <int PerOctave>
class LogHistogram {
 public:
  static constexpr int kMinExp = -30;
  static constexpr int kMaxExp = 1;
  static constexpr int kBins = 1 + (kMaxExp - kMinExp) * PerOctave;

  void add(double x) { ++counts_[static_cast<std::size_t>(bin(x))]; }

  static int bin(double x) {
    if (!(x >= 0x1p-30)) return 0;  // also NaN: counted, at the bottom
    const int b = 1 + static_cast<int>(std::floor((std::log2(x) - kMinExp) * PerOctave));
    return b < 1 ? 1 : (b >= kBins ? kBins - 1 : b);
  }
  static double lower(int b) { return b == 0 ? 0.0 : std::exp2(kMinExp + static_cast<double>(b - 1) / PerOctave); }
  static double upper(int b) { return std::exp2(kMinExp + static_cast<double>(b) / PerOctave); }

  void merge(const LogHistogram& o) {
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
  }
  std::int64_t total() const {
    std::int64_t n = 0;
    for (auto c : counts_) n += c;
    return n;
  }
  // The p-quantile, p in [0, 1]: the rank p (n - 1) located in its bin and
  // interpolated geometrically across the bin (linearly in the bottom bin).
  // NaN when empty.
  double quantile(double p) const {
    double q;
    quantiles(&p, 1, &q);
    return q;
  }
  // quantile(ps[i]) for i < k, ps ascending, in one pass over the bins.
  void quantiles(const double* ps, int k, double* out) const { quantiles(ps, k, out, 0, kBins - 1, total()); }
  // The same when every count lies in bins first..last and they sum to n (a per-trial
  // histogram that knows its range scans only it; the result is the same).
  void quantiles(const double* ps, int k, double* out, int first, int last, std::int64_t n) const {
    int i = 0;
    if (n == 0) {
      for (; i < k; ++i) out[i] = std::nan("");
      return;
    }
    std::int64_t before = 0;
    for (int b = first; b <= last && i < k; ++b) {
      const std::int64_t c = counts_[static_cast<std::size_t>(b)];
      if (c == 0) continue;
      for (; i < k; ++i) {
        const double rank = ps[i] * static_cast<double>(n - 1);
        if (!(rank < static_cast<double>(before + c))) break;
        const double f = (rank - static_cast<double>(before) + 0.5) / static_cast<double>(c);
        const double lo = lower(b), hi = upper(b);
        out[i] = b == 0 ? lo + f * (hi - lo) : lo * std::pow(hi / lo, f);
      }
      before += c;
    }
    for (; i < k; ++i) out[i] = upper(kBins - 1);
  }

  const std::array<std::int64_t, kBins>& counts() const { return counts_; }
  std::array<std::int64_t, kBins>& counts() { return counts_; }
  void clear() { counts_.fill(0); }
  // Zeroes bins first..last (those a per-trial histogram used).
  void clear(int first, int last) {
    for (int b = first; b <= last; ++b) counts_[static_cast<std::size_t>(b)] = 0;
  }
  bool operator==(const LogHistogram&) const = default;

 private:
  std::array<std::int64_t, kBins> counts_{};
};

using FineHistogram = LogHistogram<64>;
using ErrorHistogram = LogHistogram<16>;

// The coarse histogram of a fine one whose counts lie in bins first..last.
inline ErrorHistogram coarsen(const FineHistogram& f, int first = 0, int last = FineHistogram::kBins - 1) {
  ErrorHistogram out;
  if (first == 0) out.counts()[0] = f.counts()[0];
  for (int b = first > 1 ? first : 1; b <= last; ++b)
    out.counts()[static_cast<std::size_t>(1 + (b - 1) / 4)] += f.counts()[static_cast<std::size_t>(b)];
  return out;
}

}  // namespace poltrack
