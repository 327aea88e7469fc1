// `predictive`: sets the voltages for where the input SOP will be when they act, not
// where it was (docs/design.md §10).
//
// Each period:
//   1. State estimate: z = R(e)^-1 normalize(reading), through the calibrated device at
//      the electrodes e the reading was taken with (its own model of them: the DAC's
//      output through the lag `tau`, `latency` periods back).
//   2. Filter (sop_tracker.hpp): predict one period, then update with z. A lost reading
//      or an outlier (innovation beyond `gate`) is not used: the filter coasts on its
//      prediction; `reacquire` net outliers (each used reading takes one back) start it over.
//   3. Prediction for the instant of the coming hold to aim at (docs/design.md §4): the
//      hold runs from `latency` to latency + 1 periods after the reading's instant, and
//      `aim` is the fraction of it — its middle (0.5) by default, which minimizes the
//      time-averaged chord of a steady motion (where the zoh bound aims); 1 aims at the
//      next reading's instant, what minimizes the sampled chord.
//   4. The rotation step from that prediction to the target (through the held later
//      stages), among its equivalent settings the one nearest the present electrodes
//      (rotation_step.hpp), so a steadily moving SOP is followed without resets until a
//      setting would leave the driver's range.
//   5. With a lag, the command overdrives it so that the electrodes' mean over the
//      hold is the setting: (v - m e) / (1 - m), m = (1 - lag) tau / T the mean of
//      lag^f over the hold, lag = exp(-T / tau) (with aim 1: they reach the setting at
//      the hold's end, (v - lag e) / (1 - lag)).
// A target change is taken at once (the step aims at the reading's target). The
// strategy never reads the true state. It reports the rms angle between its
// prediction and the estimate from the reading it predicted (prediction_error_rms).
#include <algorithm>
#include <cmath>
#include <vector>

#include "framework/config/registry.hpp"
#include "motion_noise.hpp"
#include "rotation_step.hpp"
#include "sop_tracker.hpp"

namespace poltrack {
namespace {

struct PredictiveOptions {
  double noise_deg = 0.25;     // deg: angular noise of the estimated input SOP, per axis
  double sop_noise = 0.0;      // rad/sqrt(s): diffusion of the SOP (unpredictable motion)
  double rate_noise = 3e5;     // rad/s/sqrt(s): random walk of the angular velocity (with adapt, a floor)
  double rate_prior = 1e6;     // rad/s: spread of the angular velocity at acquisition
  double gate = 40.0;          // chi-square (2 dof) beyond which a reading is an outlier
  std::int64_t reacquire = 3;  // net outliers (a used reading takes one back) that start it over
  std::int64_t latency = 0;    // periods: the polarimeter latency it compensates
  double tau = 0.0;            // s: the device response time it compensates
  bool adapt = true;           // estimate sop_noise and rate_noise online (motion_noise.hpp)
  double memory = 4096;        // estimates: the online estimate's averaging length
  double aim = 0.5;            // the fraction of the coming hold whose predicted SOP it aims at
};

constexpr double kDeg = 3.14159265358979323846 / 180.0;

class PredictiveStrategy final : public Strategy {
 public:
  PredictiveStrategy(const PredictiveOptions& o, const TrialContext& ctx)
      : opt_(o),
        tracker_(
            SopTrackerOptions{ctx.clock.period_s, o.noise_deg * kDeg, o.sop_noise, o.rate_noise, o.rate_prior, o.gate}),
        motion_(o.memory),
        period_s_(ctx.clock.period_s),
        lag_(o.tau > 0.0 ? std::exp(-ctx.clock.period_s / o.tau) : 0.0),
        overdrive_(lag_ == 0.0    ? 0.0
                   : o.aim >= 1.0 ? lag_
                                  : (1.0 - lag_) * o.tau / ctx.clock.period_s),
        history_(static_cast<std::size_t>(o.latency + 1)) {}

  void run(Port& port) override {
    const Device& est = port.calibrated_device();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    Voltages e = r->applied;  // the electrodes as this strategy models them, period by period
    for (Voltages& h : history_) h = e;
    // history_[newest] holds the electrodes of the reading's period, the slot after it
    // those of `latency` periods before (a ring of latency + 1).
    std::size_t newest = 0;
    while (!port.done()) {
      const std::size_t oldest = newest + 1 == history_.size() ? 0 : newest + 1;
      const Voltages& seen = history_[oldest];  // the electrodes of the reading (newest when latency is 0)
      Stokes meas;
      const bool valid = r->valid && normalize_sop(r->sop, r->target, meas);
      if (valid) {
        observe(est.invert(seen, meas).normalized());
      } else {
        motion_.gap();
        if (tracker_.acquired()) tracker_.predict();
      }
      if (!tracker_.acquired()) {
        r = &port.measure(r->applied, Phase::hold);
      } else {
        const Stokes next = tracker_.ahead(static_cast<double>(opt_.latency) + opt_.aim);
        Voltages v = nearest_rotation_step(est, e, next, r->target);
        if (lag_ > 0.0)
          for (int i = 0; i < 2; ++i) v[i] = (v[i] - overdrive_ * e[i]) / (1.0 - overdrive_);
        if (!v.finite()) v = r->applied;
        r = &port.measure(v, Phase::rotation);
      }
      for (int i = 0; i < e.count; ++i) e[i] = r->applied[i] + (e[i] - r->applied[i]) * lag_;
      newest = oldest;
      history_[newest] = e;
    }
  }

  void report(TrialProperties& out) const override {
    out.set("prediction_error_rms", updates_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(updates_)) : NAN);
    out.set("outliers", static_cast<double>(outliers_));
    out.set("reacquisitions", static_cast<double>(reacquisitions_));
    const bool adapted = opt_.adapt && motion_.samples() >= kMinSamples;
    out.set("sop_noise_estimate", adapted ? motion_.sop_noise(period_s_) : NAN);
    out.set("rate_noise_estimate", adapted ? motion_.rate_noise(period_s_) : NAN);
  }

 private:
  // One valid estimate z: acquisition, or predict + update (outliers counted). A filter
  // whose state is no longer finite (extreme noise settings) starts over at z.
  void observe(const Stokes& z) {
    if (opt_.adapt) adapt(z);
    if (!tracker_.acquired()) {
      tracker_.acquire(z);
      return;
    }
    tracker_.predict();
    if (!all_finite(tracker_.sop()) || !tracker_.rate().allFinite() || !tracker_.covariance().allFinite()) {
      tracker_.acquire(z);
      ++reacquisitions_;
      return;
    }
    if (tracker_.update(z)) {
      // A used reading takes one refusal back, not all: a filter that refuses two
      // readings in three has lost the input as surely as one that refuses three in a row.
      in_a_row_ = std::max<std::int64_t>(0, in_a_row_ - 1);
      ++updates_;
      sum_sq_ += tracker_.innovation_angle() * tracker_.innovation_angle();
      return;
    }
    ++outliers_;
    if (++in_a_row_ >= opt_.reacquire) {
      tracker_.acquire(z);
      ++reacquisitions_;
      in_a_row_ = 0;
    }
  }

  // The process noise follows the motion's estimate once it has kMinSamples samples:
  // every 4 estimates at first, when it moves fast, every 64 after 1024.
  void adapt(const Stokes& z) {
    motion_.add(z);
    const std::int64_t n = motion_.samples();
    if (n >= kMinSamples && (n & (n < 1024 ? 3 : 63)) == 0)
      tracker_.set_motion_noise(std::max(opt_.sop_noise, motion_.sop_noise(period_s_)),
                                std::max(opt_.rate_noise, motion_.rate_noise(period_s_)));
  }
  static constexpr std::int64_t kMinSamples = 16;

  PredictiveOptions opt_;
  SopTracker tracker_;
  MotionNoise motion_;
  double period_s_;
  double lag_;
  double overdrive_;               // the weight of the present electrodes in the command's overdrive
  std::vector<Voltages> history_;  // electrode models of the last latency + 1 periods
  std::int64_t updates_ = 0, outliers_ = 0, reacquisitions_ = 0;
  std::int64_t in_a_row_ = 0;  // refusals, less one for each used reading since
  double sum_sq_ = 0.0;
};

}  // namespace

void register_predictive(Registry& r) {
  Schema<PredictiveOptions> s;
  s.number("noise_deg", &PredictiveOptions::noise_deg, "deg",
           "angular noise of the estimated input SOP the filter assumes, per axis", positive())
      .number("sop_noise", &PredictiveOptions::sop_noise, "rad/sqrt(s)",
              "diffusion of the SOP the filter assumes (unpredictable motion; with adapt: its floor)", at_least(0))
      .number("rate_noise", &PredictiveOptions::rate_noise, "rad/s/sqrt(s)",
              "random walk of the angular velocity the filter assumes (with adapt: its floor)", at_least(0))
      .number("rate_prior", &PredictiveOptions::rate_prior, "rad/s", "spread of the angular velocity at acquisition",
              positive())
      .number("gate", &PredictiveOptions::gate, "1",
              "normalized innovation (chi-square, 2 dof) beyond which a reading is an outlier", positive())
      .integer("reacquire", &PredictiveOptions::reacquire, "readings",
               "net outliers (each used reading takes one back) that start the filter over", between(1, 1000000))
      .integer("latency", &PredictiveOptions::latency, "periods", "the polarimeter latency it compensates",
               between(0, 10000))
      .number("tau", &PredictiveOptions::tau, "s", "the device response time it compensates (0 = instant)",
              between(0, 1))
      .flag("adapt", &PredictiveOptions::adapt,
            "estimate sop_noise and rate_noise online from the estimates' second differences (the configured "
            "values hold for the first 16)")
      .number("memory", &PredictiveOptions::memory, "readings", "averaging length of the online noise estimate",
              between(16, 1e9))
      .number("aim", &PredictiveOptions::aim, "1",
              "the fraction of the coming hold whose predicted SOP the voltages are set for: 0.5 its middle (least "
              "time-averaged chord), 1 the next reading's instant (least sampled chord)",
              between(0, 1));
  Plugin<Strategy> p = make_plugin<Strategy>(
      "predictive", "Kalman filter of the input SOP on the sphere; voltages for where it will be when they act", s,
      [](const PredictiveOptions& o, const TrialContext& ctx) { return std::make_unique<PredictiveStrategy>(o, ctx); });
  p.max_stages = 1;  // the rotation step sets one stage
  p.properties = {{"prediction_error_rms", "rad",
                   "rms angle between the filter's prediction of the input SOP and the estimate from the reading it "
                   "predicted, over the readings it used"},
                  {"outliers", "readings", "readings the filter refused as outliers"},
                  {"reacquisitions", "count", "times the filter started over after `reacquire` net outliers"},
                  {"sop_noise_estimate", "rad/sqrt(s)",
                   "the online estimate of the SOP's diffusion at the trial's end (NaN: not adapting, or too few "
                   "readings)"},
                  {"rate_noise_estimate", "rad/s/sqrt(s)",
                   "the online estimate of the angular velocity's random walk at the trial's end (NaN: as above)"}};
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
