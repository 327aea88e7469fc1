// Counts of recovery times after target changes — periods from the change
// (period 0) to the first chord below a threshold — and of the changes that never
// recovered, mergeable exactly (integer counts) across trials, threads and resumed
// runs. It is what the ECDF of periods-to-recover (recovery.csv) is made of.
//
// Bins: one per period for 0..63 (exact), then 16 per octave from 64 to 2^40
// periods (each about 4.4% wide), then a bin for "never". Bin edges are integers,
// so "recovered within <= last_of(b) periods" is an exact count at every bin.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace poltrack {

// What a recovery is timed from: a target change, or a transient of the drift.
enum class RecoveryEvent { target_change, transient };

class RecoveryHistogram {
 public:
  static constexpr int kExact = 64;
  static constexpr int kPerOctave = 16;
  static constexpr int kOctaves = 34;                            // 2^6 .. 2^40 periods
  static constexpr int kTimed = kExact + kPerOctave * kOctaves;  // bins with a recovery time
  static constexpr int kNever = kTimed;                          // the last bin
  static constexpr int kBins = kTimed + 1;

  void add(std::int64_t periods) { ++counts_[static_cast<std::size_t>(bin(periods))]; }
  void add_never() { ++counts_[kNever]; }

  // The bin of a recovery time; negative times count as 0, times beyond 2^40 in the last timed bin.
  static int bin(std::int64_t n) {
    if (n < kExact) return n < 0 ? 0 : static_cast<int>(n);
    const auto& e = edges();
    // First edge above n, found from a log estimate and corrected by exact integer comparisons.
    int b = kExact + static_cast<int>((std::log2(static_cast<double>(n)) - 6.0) * kPerOctave);
    b = std::clamp(b, kExact, kTimed - 1);
    while (b > kExact && e[static_cast<std::size_t>(b)] > n) --b;
    while (b + 1 < kTimed && e[static_cast<std::size_t>(b + 1)] <= n) ++b;
    return b;
  }
  // Smallest and largest recovery time counted in timed bin b.
  static std::int64_t first_of(int b) { return edges()[static_cast<std::size_t>(b)]; }
  static std::int64_t last_of(int b) { return edges()[static_cast<std::size_t>(b) + 1] - 1; }

  void merge(const RecoveryHistogram& o) {
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
  }
  // Every target change counted, recovered or not.
  std::int64_t events() const {
    std::int64_t n = 0;
    for (auto c : counts_) n += c;
    return n;
  }
  std::int64_t never() const { return counts_[kNever]; }

  const std::array<std::int64_t, kBins>& counts() const { return counts_; }
  std::array<std::int64_t, kBins>& counts() { return counts_; }
  bool operator==(const RecoveryHistogram&) const = default;

 private:
  // edges()[b] = first recovery time of timed bin b; edges()[kTimed] = 2^40 + 1 ends the last one.
  static const std::array<std::int64_t, kTimed + 1>& edges() {
    static const std::array<std::int64_t, kTimed + 1> e = [] {
      std::array<std::int64_t, kTimed + 1> x{};
      for (int b = 0; b < kExact; ++b) x[static_cast<std::size_t>(b)] = b;
      for (int b = kExact; b < kTimed; ++b)
        x[static_cast<std::size_t>(b)] =
            static_cast<std::int64_t>(std::ceil(std::exp2(6.0 + static_cast<double>(b - kExact) / kPerOctave)));
      x[kTimed] = (std::int64_t{1} << 40) + 1;
      return x;
    }();
    return e;
  }

  std::array<std::int64_t, kBins> counts_{};
};

}  // namespace poltrack
