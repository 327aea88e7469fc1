// A hand-fused loop of the reference scenario (docs/design.md §5, experiments/paper.yaml,
// reproduction variant), written as plainly and as fast as we can with no framework
// around it: the baseline the framework's closed loop is benchmarked against
// (bench_closed_loop.cpp). Everything is in one function on scalars in registers; the
// small kernels are forced inline; the SGD's four cost evaluations run in lockstep so
// their chains overlap; sine and cosine come from the same fast_sincos the framework
// uses, the histogram bin from its table lookup, and the stage gains pi/Vpi and
// pi/(2 V0) are multiplied, as in Device.
//
// One LiNbO3 stage (Vpi -10.5 V, V0 9.5 V, biases -0.5/+0.5 V, +-70 V driver), the
// paper_arcs drift (2 pi/200 rad every 5 periods along arcs toward random points),
// switching targets (one of four equatorial states at period 1 and every 20), a
// noise-free polarimeter, and the paper's hybrid with the oracle gradient: a rotation
// step from the state estimate through the calibrated stage while the chord exceeds
// eps = 0.1, otherwise an SGD step x <- x - (10 err + 0.1) grad J with central
// differences of 0.2 V on the true stage and input SOP, then the reset to the
// equivalent setting of least retardation beyond 0.9 of the limit. Calibration error:
// each estimated parameter is the true one - 0.05 + 0.1 N(0,1) V.
//
// Per period, in the framework's order (framework/loop/environment.hpp): saturate the held
// voltages (counting a clip, detecting a jump to an equivalent setting), maybe switch
// the target, maybe drift (the SOP speed's sums), apply the true stage, read, record
// the true chord, then the controller computes the next voltages.
//
// Recording: with `record` the loop keeps what the framework's Recorder and the drift
// plant keep — sums, minima and maxima of chord and angle over all and over tracking
// periods, their fine log histograms (64 bins per octave), the penalty sum, periods
// with chord > 0.1, phase counts, clipped and jump periods, the voltage range, the
// recovery bookkeeping to chord 0.1 and 0.01 with its histograms, the SOP speed's mean,
// rms and maximum — and finish() reduces it as Recorder::finish() and run_trial() do
// (percentiles, coarse histograms). Without `record` ("bare") it keeps only the chord
// sum: the physics and control alone.
//
// Random numbers: Random123 Philox4x32-10 streams laid out as the framework's
// (framework/core/random.hpp: key = seed, counter words = block, trial, purpose << 24 with
// sweep point 0), so a trial can be compared with the framework's trial of the same
// key; the physics does not depend on it. One loop per trial; not thread-safe.
#pragma once

#include <Random123/philox.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace poltrack::fused {

using Vec3 = Eigen::Vector3d;

// A unit quaternion (w, x, y, z): a rotation of the sphere.
struct Quat {
  double w, x, y, z;
};

inline constexpr int kFineBins = 1 + 31 * 64;           // bin 0: [0, 2^-30); 64 per octave to 2
inline constexpr int kCoarseBins = 1 + 31 * 16;         // 16 per octave, as the results store keeps
inline constexpr int kRecoveryBins = 64 + 16 * 34 + 1;  // 0..63 exact, 16 per octave to 2^40, never

// A trial's statistics, as the framework's TrialMetrics and TrialResult histograms.
struct Stats {
  double chord_mean = 0, chord_p50 = 0, chord_p90 = 0, chord_p99 = 0, chord_max = 0, angle_mean = 0;
  double track_chord_mean = 0, track_chord_p50 = 0, track_chord_p90 = 0, track_chord_p99 = 0, track_chord_max = 0,
         track_angle_mean = 0;
  double penalty_db_mean = 0, frac_chord_gt_0p1 = 0;
  std::int64_t target_changes = 0;
  double recover_0p1_mean = 0, recover_0p1_max = 0, recover_0p01_mean = 0, recover_0p01_max = 0;
  std::int64_t recover_0p1_never = 0, recover_0p01_never = 0;
  std::int64_t rotation_periods = 0, sgd_periods = 0, hold_periods = 0, probe_periods = 0;
  std::int64_t clipped_periods = 0, jump_periods = 0;
  double mean_speed = 0, rms_speed = 0, max_speed = 0;  // rad/s, the drift plant's properties
  double v_min = 0, v_max = 0;
  std::array<std::int64_t, kCoarseBins> chord_hist{}, track_hist{};
  std::array<std::int64_t, kRecoveryBins> recover_0p1_hist{}, recover_0p01_hist{};
};

// Philox4x32-10 stream with the framework's layout and draws (uniform, normal, below).
class Stream {
 public:
  Stream(std::uint64_t seed, std::uint32_t trial, std::uint32_t purpose, std::uint32_t point = 0);
  std::uint32_t u32();
  double uniform();  // (0, 1), 53 bits
  double normal();   // Box-Muller, both values used
  std::uint32_t below(std::uint32_t n);

 private:
  r123::Philox4x32::key_type key_;
  r123::Philox4x32::ctr_type block_{{0, 0, 0, 0}};
  std::uint64_t counter_ = 0;
  std::uint32_t trial_, word3_;
  int used_ = 4;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

// The two variants of experiments/paper.yaml: the reproduction (oracle gradient,
// noise-free polarimeter; sweep point 0) and the honest one (sweep point 1): the
// gradient measured by four probe periods whose errors count, through a polarimeter
// with 0.25 deg of noise per axis (the framework's exponential map of a tangent
// Gaussian), an update ended by a probe that reads a new target.
enum class Variant { reproduction, honest };

class ReferenceLoop {
 public:
  // Trial `trial` of master seed `seed`; `record`: keep the Recorder's statistics.
  ReferenceLoop(std::uint64_t seed, std::uint32_t trial, bool record = true, Variant variant = Variant::reproduction);

  // Runs n more periods.
  void run(std::int64_t n);
  // Reduces the recorded periods (as Recorder::finish()); with record = false only
  // chord_mean is set.
  Stats finish();

  std::int64_t period() const { return period_; }
  double chord_sum() const { return all_.sum; }

 private:
  struct Stage {
    double v_pi, v0, va_bias, vc_bias;
    double g1 = 0, g2 = 0;  // rad/V: Gamma1 = g1 (D - C), Gamma2 = g2 (C + D)
  };
  struct Errors {
    std::array<std::int64_t, kFineBins> hist{};
    double sum = 0, angle_sum = 0, min = 1e300, max = -1e300;
    std::int64_t n = 0;
  };
  struct Recovery {
    double threshold;
    std::int64_t since = -1;
    bool done = false;
    double sum = 0, max = 0;
    std::int64_t count = 0, never = 0;
    std::array<std::int64_t, kRecoveryBins> hist{};
  };

  template <bool kRecord, bool kHonest>
  void run_periods(std::int64_t n);
  // The honest controller, from this period's reading (applied va, vc).
  void honest_step(double va, double vc, bool moved, const Vec3& reading);
  void rotation_step(double va, double vc, const Vec3& meas);
  void sgd_step(double va, double vc, double err, const double cost[4]);
  void new_arc();
  static void observe(Recovery& r, std::int64_t period, double chord);
  static void close(Recovery& r);

  bool record_;
  Variant variant_;
  Stream polarimeter_rng_;
  // The honest SGD update in progress: probe_ -1 none, else the probe period 0..3
  // that the next reading belongs to; its base voltages, error and target.
  int probe_ = -1;
  double base_va_ = 0, base_vc_ = 0, base_err_ = 0, costs_[4] = {};
  Vec3 base_target_{0, 0, 0};
  Stage true_{-10.5, 9.5, -0.5, 0.5}, est_{};
  Stream drift_rng_, target_rng_;
  Vec3 s_in_{0, 0, 1}, target_{1, 0, 0};
  int target_index_ = -1;
  Quat turn_{1, 0, 0, 0};
  double drift_step_;
  std::int64_t arc_left_ = 0;
  std::int64_t period_ = 0;
  double va_next_ = 0, vc_next_ = 0;  // what the controller asked for (initial: 0 V)
  int phase_ = 0;                     // of the next period: 0 hold, 1 rotation, 2 sgd, 3 probe

  Errors all_, track_;
  Recovery rec_0p1_{0.1}, rec_0p01_{0.01};
  double penalty_sum_ = 0, v_min_ = 1e300, v_max_ = -1e300;
  std::int64_t above_0p1_ = 0, changes_ = 0, clipped_ = 0, jumps_ = 0;
  double va_held_ = 0, vc_held_ = 0;                          // the electrodes before this period (initial: 0 V)
  double speed_sum_ = 0, speed_squares_ = 0, speed_max_ = 0;  // rad per period
  std::int64_t phase_count_[4] = {};
};

// One whole trial of `periods` periods, recorded and reduced.
Stats run_trial(std::uint64_t seed, std::uint32_t trial, std::int64_t periods = 1000,
                Variant variant = Variant::reproduction);

}  // namespace poltrack::fused
