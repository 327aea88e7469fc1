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
#include <bit>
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

  // The bin of x: 1 + floor((log2 x + 30) PerOctave), clamped — found without the
  // logarithm, from x's exponent and a table of each octave's bin edges (BinTable),
  // the same bin for every x.
  static int bin(double x) {
    if (!(x >= 0x1p-30)) return 0;  // also NaN: counted, at the bottom
    if (!(x < 0x1p1)) return kBins - 1;
    return table().bin(x);
  }
  // The definition, by the logarithm: what bin() returns.
  static int bin_by_log2(double x) {
    if (!(x >= 0x1p-30)) return 0;
    if (!(x < 0x1p1)) return kBins - 1;  // also +inf, whose floor() would not fit an int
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
  // Per octave of [2^-30, 2): the bin within the octave at the start of each of its 256
  // cells (the mantissa's top 8 bits), and the smallest x of each bin, found once by
  // bisection on bin_by_log2. A cell (relative width <= 2^-8) is narrower than a bin
  // (2^(1/PerOctave) - 1), so it holds at most one edge, and one comparison decides.
  static_assert(PerOctave <= 64, "a table cell must be narrower than a bin");
  struct BinTable {
    static constexpr int kOctaves = kMaxExp - kMinExp;
    std::array<std::array<std::uint8_t, 256>, kOctaves> first{};
    std::array<std::array<double, PerOctave + 2>, kOctaves> edge{};

    BinTable() {
      for (int o = 0; o < kOctaves; ++o) {
        const int base = 1 + o * PerOctave;
        const std::uint64_t lo = std::bit_cast<std::uint64_t>(std::ldexp(1.0, kMinExp + o));
        const std::uint64_t hi = lo + (std::uint64_t{1} << 52);  // the next octave's start
        auto at = [](std::uint64_t b) { return bin_by_log2(std::bit_cast<double>(b)); };
        for (int j = 0; j <= PerOctave + 1; ++j) {
          double& e = edge[static_cast<std::size_t>(o)][static_cast<std::size_t>(j)];
          if (at(hi - 1) < base + j) {
            e = HUGE_VAL;
            continue;
          }
          std::uint64_t a = lo, b = hi - 1;  // smallest pattern in [a, b] with at() >= base + j
          while (a < b) {
            const std::uint64_t mid = a + (b - a) / 2;
            if (at(mid) >= base + j)
              b = mid;
            else
              a = mid + 1;
          }
          e = std::bit_cast<double>(a);
        }
        for (std::uint64_t c = 0; c < 256; ++c)
          first[static_cast<std::size_t>(o)][c] = static_cast<std::uint8_t>(at(lo + (c << 44)) - base);
      }
    }
    int bin(double x) const {
      const auto bits = std::bit_cast<std::uint64_t>(x);
      const auto o = static_cast<std::size_t>(static_cast<int>(bits >> 52) - 1023 - kMinExp);
      const std::uint8_t j = first[o][(bits >> 44) & 255u];
      return 1 + static_cast<int>(o) * PerOctave + j + (x >= edge[o][j + 1u] ? 1 : 0);
    }
  };
  static const BinTable& table() {
    static const BinTable t;
    return t;
  }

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
