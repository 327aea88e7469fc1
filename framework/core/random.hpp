// Counter-based random streams (Random123 Philox4x32-10), one per
// (master seed, sweep point, trial, purpose) (docs/design.md §6).
//
// A stream's numbers are a pure function of its key and position, so a trial's
// results do not depend on thread count, MPI rank count, trial order or resume.
// A RandomStream is a small value with no shared state: copy it, don't share it.
#pragma once

#include <Random123/philox.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace poltrack {

// Named purposes: a new purpose never disturbs the numbers of existing ones.
enum class Purpose : std::uint32_t {
  drift = 1,
  polarimeter = 2,
  targets = 3,
  device = 4,
  strategy = 5,
  calibration = 6,
  probes = 7,     // a calibration's probe design (random voltages, restarts)
  bootstrap = 8,  // the resampled trials of an expected running time's interval (stats/ert.hpp)
  datasheet = 9,  // the data sheet's error: the nominal parameters a strategy starts from
};

struct StreamKey {
  std::uint64_t seed = 0;
  std::uint32_t sweep_point = 0;  // < 2^24
  std::uint32_t trial = 0;
  Purpose purpose = Purpose::drift;
};

class RandomStream {
 public:
  RandomStream() = default;
  explicit RandomStream(const StreamKey& k) {
    key_ = {{static_cast<std::uint32_t>(k.seed), static_cast<std::uint32_t>(k.seed >> 32)}};
    word2_ = k.trial;
    word3_ = (static_cast<std::uint32_t>(k.purpose) << 24) | (k.sweep_point & 0xFFFFFFu);
  }

  std::uint32_t next_u32() {
    if (used_ == 4) refill();
    return block_[used_++];
  }

  // Skips the next k draws of next_u32() at the cost of one block: Philox is a
  // counter-based generator, so draw p is word p % 4 of block p / 4. Lets parallel
  // work take disjoint stretches of one stream with the bits of a sequential pass.
  void discard(std::uint64_t k) {
    const std::uint64_t p = 4 * counter_ - 4 + static_cast<std::uint64_t>(used_) + k;  // the next draw's index
    counter_ = p / 4;
    used_ = 4;
    if (p % 4 != 0) {
      refill();
      used_ = static_cast<int>(p % 4);
    }
  }

  // A uniform random bit generator (std::uniform_random_bit_generator), so library
  // distributions can draw from the stream: boost::random's ziggurat normal in plants
  // whose inner loop is a normal draw (framework/core/ziggurat_normal.hpp).
  using result_type = std::uint32_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return 0xFFFFFFFFu; }
  result_type operator()() { return next_u32(); }

  // Uniform on the open interval (0, 1) with 53 random bits.
  double uniform() {
    const std::uint64_t a = next_u32(), b = next_u32();
    const std::uint64_t u = (a << 21) ^ (b >> 11);
    return (static_cast<double>(u) + 0.5) * 0x1.0p-53;
  }

  // Standard normal by Box-Muller; both values of a pair are used.
  double normal() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double phi = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(phi);
    have_spare_ = true;
    return r * std::cos(phi);
  }

  // Uniform integer in [0, n) by rejection, so every value is equally likely.
  std::uint32_t below(std::uint32_t n) {
    const std::uint32_t limit = static_cast<std::uint32_t>(-n) % n;  // 2^32 mod n
    for (;;) {
      const std::uint32_t x = next_u32();
      const std::uint64_t m = static_cast<std::uint64_t>(x) * n;
      if (static_cast<std::uint32_t>(m) >= limit) return static_cast<std::uint32_t>(m >> 32);
    }
  }

 private:
  void refill() {
    using Philox = r123::Philox4x32;
    const Philox::ctr_type ctr = {
        {static_cast<std::uint32_t>(counter_), static_cast<std::uint32_t>(counter_ >> 32), word2_, word3_}};
    block_ = Philox()(ctr, key_);
    ++counter_;
    used_ = 0;
  }

  r123::Philox4x32::key_type key_{{0, 0}};
  r123::Philox4x32::ctr_type block_{{0, 0, 0, 0}};
  std::uint64_t counter_ = 0;
  std::uint32_t word2_ = 0, word3_ = 0;
  int used_ = 4;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace poltrack
