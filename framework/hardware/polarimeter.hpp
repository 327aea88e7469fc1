// The polarimeter: reads the controller's output SOP, with the flaws a real one has
// (docs/design.md §2). Applied in this order to the output it describes:
//   window        an integrating polarimeter reads the mean Stokes vector of the output
//                 over the last `window` of the period (its integration time, in
//                 periods; 0 = an instantaneous sample at the period's end). The
//                 environment forms that mean from the output's path through the period
//                 (loop/window_mean.hpp) and passes it as the output; a moving SOP so
//                 reads with |s| < 1, and the noise below moves its direction only
//   latency       the reading of period k describes the output of period k - L (the
//                 output before period 1 for k <= L)
//   misalignment  a fixed rotation by `misalignment` rad about `misalignment_axis`
//                 between the device's frame and the polarimeter's
//   noise         the SOP moved along the sphere by a tangent vector whose two
//                 components are independent N(0, noise^2): the angular error is
//                 Rayleigh-distributed with mode `noise` (rms sqrt(2) noise)
//   dop           the Stokes vector scaled by the degree of polarization (|s| = dop)
//   adc_bits      each component rounded to the nearest of 2^bits codes over [-1, 1]
//   loss          a reading lost to loss of light — at random with probability
//                 `loss`, or every period of the window loss_start .. loss_start +
//                 loss_periods - 1 — is the zero vector and not valid
// With every flaw off the reading is exact and consumes no random numbers. Noise
// draws two normals per reading; a random loss one uniform after them.
// One per trial (it holds the delay line); not thread-safe. The random stream
// belongs to the caller's trial.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "framework/core/random.hpp"
#include "framework/core/range.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

struct PolarimeterOptions {
  double noise = 0.0;                       // rad, standard deviation per tangent axis
  std::int64_t adc_bits = 0;                // resolution per Stokes component; 0 = exact
  double misalignment = 0.0;                // rad, frame rotation angle
  Stokes misalignment_axis{0.0, 0.0, 1.0};  // unit axis of that rotation
  std::int64_t latency = 0;                 // periods between the output and its reading
  double dop = 1.0;                         // degree of polarization of the light read, (0, 1]
  double loss = 0.0;                        // probability that a reading is lost
  std::int64_t loss_start = 0;              // first period of a window of lost readings; 0 = none
  std::int64_t loss_periods = 0;            // its length, periods
  double window = 0.0;                      // integration time, periods, [0, 1]; 0 = a sample
  std::string validate() const;
  template <class S>
  static void describe(S& s);
};

inline constexpr std::int64_t kMaxLatency = 100000;  // periods: the delay line is allocated per trial

// As options (`scenario.polarimeter`); angles also in degrees.
template <class S>
void PolarimeterOptions::describe(S& s) {
  constexpr double pi = 3.14159265358979323846;
  s.number("noise", &PolarimeterOptions::noise, "rad", "angular noise per tangent axis", between(0, pi))
      .number_alias("noise_deg", &PolarimeterOptions::noise, "deg", pi / 180.0, "the same in degrees", between(0, 180))
      .plausible("noise", 0, 10 * pi / 180.0, "deg")
      .plausible("noise_deg", 0, 10)
      .integer("adc_bits", &PolarimeterOptions::adc_bits, "bits",
               "ADC resolution of each normalized Stokes component over [-1, 1] (0 = exact)", between(0, 32))
      .number("misalignment", &PolarimeterOptions::misalignment, "rad",
              "fixed rotation between the device's frame and the polarimeter's", between(-pi, pi))
      .number_alias("misalignment_deg", &PolarimeterOptions::misalignment, "deg", pi / 180.0, "the same in degrees",
                    between(-180, 180))
      .sop("misalignment_axis", &PolarimeterOptions::misalignment_axis, "unit axis of that rotation [s1, s2, s3]")
      .integer("latency", &PolarimeterOptions::latency, "periods",
               "the reading of period k describes the output of period k - latency", between(0, kMaxLatency))
      .number("dop", &PolarimeterOptions::dop, "1", "degree of polarization of the light read (|s| of the reading)",
              Range{0.0, 1.0, true, false})
      .number("loss", &PolarimeterOptions::loss, "1", "probability that a reading is lost (loss of light)",
              between(0, 1))
      .integer("loss_start", &PolarimeterOptions::loss_start, "period",
               "first period of a window of lost readings (0 = no window)", between(0, 1e12))
      .integer("loss_periods", &PolarimeterOptions::loss_periods, "periods", "length of that window", between(0, 1e12))
      .number("window", &PolarimeterOptions::window, "periods",
              "integration time: the reading is the mean Stokes vector over the period's last `window` (0 = "
              "an instantaneous sample; needs hold_intervals > 0)",
              between(0, 1));
}

class Polarimeter {
 public:
  explicit Polarimeter(PolarimeterOptions o = {});
  const PolarimeterOptions& options() const { return opt_; }

  // Before period 1: `s_out` is the output the first L readings describe.
  void start(const Stokes& s_out);
  // The reading of period k (1, 2, ...) with `s_out` the output now. Returns whether it
  // is valid; a lost reading is the zero vector.
  bool measure(std::int64_t k, const Stokes& s_out, RandomStream& rng, Stokes& out) {
    if (ideal_) [[likely]] {  // no flaw: the reading is the output (what the general path gives)
      out = s_out;
      return true;
    }
    return measure_flawed(k, s_out, rng, out);
  }
  // The instantaneous part (misalignment, noise, dop, ADC) for one SOP.
  Stokes read(const Stokes& s_true, RandomStream& rng) const;

 private:
  bool measure_flawed(std::int64_t k, const Stokes& s_out, RandomStream& rng, Stokes& out);

  PolarimeterOptions opt_;
  bool ideal_ = false;  // no latency, misalignment, noise, DOP, ADC or loss
  Eigen::Quaterniond frame_ = Eigen::Quaterniond::Identity();
  double adc_step_ = 0.0;      // 0 = exact
  std::vector<Stokes> delay_;  // ring of the last L outputs
  std::size_t head_ = 0;
};

}  // namespace poltrack
