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
#include <optional>
#include <vector>

#include "framework/config/registry.hpp"
#include "strategies/loop_model.hpp"
#include "strategies/motion_noise.hpp"
#include "strategies/rotation_step.hpp"
#include "strategies/sop_tracker.hpp"

namespace poltrack {
namespace {

struct PredictiveOptions {
  double noise_deg = 0.25;              // deg: angular noise of the estimated input SOP, per axis
  double sop_noise = 0.0;               // rad/sqrt(s): diffusion of the SOP (unpredictable motion)
  double rate_noise = 3e5;              // rad/s/sqrt(s): random walk of the angular velocity (with adapt, a floor)
  double rate_prior = 1e6;              // rad/s: spread of the angular velocity at acquisition
  double gate = 40.0;                   // chi-square (2 dof) beyond which a reading is an outlier
  std::int64_t reacquire = 3;           // net outliers (a used reading takes one back) that start it over
  std::int64_t latency = -1;            // periods: the polarimeter latency it compensates; -1 = identified
  double tau = -1.0;                    // s: the device response time it compensates; -1 = identified
  std::int64_t latency_max = 4;         // periods: the largest latency it identifies
  std::int64_t identify_periods = 256;  // periods of identification from the first reading
  bool adapt = true;                    // estimate sop_noise and rate_noise online (motion_noise.hpp)
  double memory = 4096;                 // estimates: the online estimate's averaging length
  double aim = 0.5;                     // the fraction of the coming hold whose predicted SOP it aims at
  std::string validate() const {
    if (tau < 0.0 && tau != -1.0) return "tau must be >= 0 s, or -1 (identified online)";
    return {};
  }
};

constexpr double kDeg = 3.14159265358979323846 / 180.0;

class PredictiveStrategy final : public Strategy {
 public:
  PredictiveStrategy(const PredictiveOptions& o, const TrialContext& ctx)
      : opt_(o),
        tracker_options_{ctx.clock.period_s, o.noise_deg * kDeg, o.sop_noise, o.rate_noise, o.rate_prior, o.gate},
        tracker_(tracker_options_),
        motion_(o.memory),
        period_s_(ctx.clock.period_s) {}

  void run(Port& port) override {
    const Device& est = port.calibrated_device();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    start_models(r->applied);
    for (std::int64_t k = 0; !port.done(); ++k) {
      Stokes meas;
      const bool valid = r->valid && normalize_sop(r->sop, r->target, meas);
      const bool replayed = identifier_ && identify(est, valid ? &meas : nullptr, k);
      if (!replayed) {
        if (valid)
          observe(est.invert(model_->seen(), meas).normalized());
        else
          gap();
      }
      if (!tracker_.acquired() || (k > 0 && k < probe_end_)) {
        r = &port.measure(r->applied, Phase::hold);
      } else {
        const Stokes next = tracker_.ahead(static_cast<double>(model_->latency()) + opt_.aim);
        const Voltages& e = model_->electrodes();
        Voltages v = nearest_rotation_step(est, e, next, r->target);
        if (overdrive_ > 0.0)
          for (int i = 0; i < 2; ++i) v[i] = (v[i] - overdrive_ * e[i]) / (1.0 - overdrive_);
        if (!v.finite()) v = r->applied;
        r = &port.measure(v, Phase::rotation);
      }
      model_->applied(r->applied);
      if (identifier_) identifier_->applied(r->applied);
    }
  }

  void report(TrialProperties& out) const override {
    out.set("prediction_error_rms", updates_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(updates_)) : NAN);
    out.set("outliers", static_cast<double>(outliers_));
    out.set("reacquisitions", static_cast<double>(reacquisitions_));
    const bool adapted = opt_.adapt && motion_.samples() >= kMinSamples;
    out.set("sop_noise_estimate", adapted ? motion_.sop_noise(period_s_) : NAN);
    out.set("rate_noise_estimate", adapted ? motion_.rate_noise(period_s_) : NAN);
    out.set("latency_estimate", model_ ? static_cast<double>(model_->latency()) : NAN);
    out.set("tau_estimate", model_ ? model_->tau() : NAN);
    out.set("loop_model_changes", static_cast<double>(switches_));
  }

 private:
  // The loop model it controls with: the one told, or the first of the identifier's
  // bank (latency 0, no lag) until the bank has a better one.
  void start_models(const Voltages& e0) {
    std::vector<std::int64_t> latencies;
    for (std::int64_t l = 0; l <= opt_.latency_max; ++l) latencies.push_back(l);
    std::vector<double> taus;
    for (const double f : kTausInPeriods) taus.push_back(f * period_s_);
    if (opt_.latency >= 0) latencies = {opt_.latency};
    if (opt_.tau >= 0.0) taus = {opt_.tau};
    if (latencies.size() * taus.size() > 1 && opt_.identify_periods > 0) {
      probe_end_ = std::min(latencies.back() + 4, opt_.identify_periods);
      identifier_.emplace(latencies, taus, period_s_, e0, static_cast<std::size_t>(probe_end_ + 1));
    }
    use(LoopModel(latencies.front(), taus.front(), period_s_, e0));
  }
  void use(const LoopModel& m) {
    model_ = m;
    const double lag = m.lag();
    overdrive_ = lag == 0.0 ? 0.0 : opt_.aim >= 1.0 ? lag : (1.0 - lag) * m.tau() / period_s_;
  }
  // Identification. After its first command the strategy holds its voltages until
  // reading probe_end_ (latency_max + 4), so every model of the bank sees that step's
  // response; there it takes the best model and replays the filter over the inputs that
  // model infers from readings 0 .. probe_end_ (returns true: this reading is in). Then
  // every 8th reading it takes the best model again — the filter and its noise estimate
  // start over if it changed — and it stops after identify_periods.
  bool identify(const Device& est, const Stokes* measured, std::int64_t k) {
    identifier_->reading(est, measured);
    if (k == probe_end_) {
      const LoopModel& b = identifier_->best();
      if (b.latency() != model_->latency() || b.tau() != model_->tau()) ++switches_;
      use(b);
      replay(identifier_->inputs_of_best());
      return true;
    }
    if (k < probe_end_ || (k & 7) != 0) return false;
    const LoopModel& b = identifier_->best();
    if (b.latency() != model_->latency() || b.tau() != model_->tau()) {
      use(b);
      restart_ = true;
      ++switches_;
      // The estimates so far were through the wrong model: their motion is not the input's.
      motion_ = MotionNoise(opt_.memory);
      tracker_.set_motion_noise(opt_.sop_noise, opt_.rate_noise);
    }
    if (k >= opt_.identify_periods) identifier_.reset();
    return false;
  }
  // A fresh filter and noise estimate over `inputs` (a zero one was lost).
  void replay(const std::vector<Stokes>& inputs) {
    tracker_ = SopTracker(tracker_options_);
    motion_ = MotionNoise(opt_.memory);
    updates_ = outliers_ = reacquisitions_ = in_a_row_ = 0;
    sum_sq_ = 0.0;
    restart_ = false;
    for (const Stokes& z : inputs) {
      if (z.squaredNorm() > 0.0)
        observe(z.normalized());
      else
        gap();
    }
  }
  void gap() {
    motion_.gap();
    if (tracker_.acquired()) tracker_.predict();
  }
  static constexpr double kTausInPeriods[] = {0.0, 0.25, 0.5, 1.0, 2.0, 4.0};

  // One valid estimate z: acquisition, or predict + update (outliers counted). A filter
  // whose state is no longer finite (extreme noise settings) starts over at z.
  void observe(const Stokes& z) {
    if (opt_.adapt) adapt(z);
    if (!tracker_.acquired() || restart_) {
      restart_ = false;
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
  SopTrackerOptions tracker_options_;
  SopTracker tracker_;
  MotionNoise motion_;
  double period_s_;
  std::optional<LoopModel> model_;            // the loop it controls with
  std::optional<LoopIdentifier> identifier_;  // while it identifies the loop
  bool restart_ = false;                      // the model changed: the filter starts over
  std::int64_t switches_ = 0;                 // models taken from the identifier
  std::int64_t probe_end_ = 0;                // the reading that ends the identifying hold
  double overdrive_ = 0.0;                    // the weight of the present electrodes in the command's overdrive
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
      .integer("latency", &PredictiveOptions::latency, "periods",
               "the polarimeter latency it compensates (-1 = identified online, 0 .. latency_max)", between(-1, 10000))
      .number("tau", &PredictiveOptions::tau, "s",
              "the device response time it compensates (0 = instant; -1 = identified online among 0, 0.25, 0.5, "
              "1, 2 and 4 periods)",
              between(-1, 1))
      .integer("latency_max", &PredictiveOptions::latency_max, "periods", "the largest latency it identifies",
               between(0, 64))
      .integer("identify_periods", &PredictiveOptions::identify_periods, "periods",
               "how long it identifies the latency and tau not told, from its first reading", between(0, 1e9))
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
  p.properties = {
      {"prediction_error_rms", "rad",
       "rms angle between the filter's prediction of the input SOP and the estimate from the reading it "
       "predicted, over the readings it used"},
      {"outliers", "readings", "readings the filter refused as outliers"},
      {"reacquisitions", "count", "times the filter started over after `reacquire` net outliers"},
      {"sop_noise_estimate", "rad/sqrt(s)",
       "the online estimate of the SOP's diffusion at the trial's end (NaN: not adapting, or too few "
       "readings)"},
      {"rate_noise_estimate", "rad/s/sqrt(s)",
       "the online estimate of the angular velocity's random walk at the trial's end (NaN: as above)"},
      {"latency_estimate", "periods", "the polarimeter latency it compensated at the end (told or identified)"},
      {"tau_estimate", "s", "the device response time it compensated at the end (told or identified)"},
      {"loop_model_changes", "count", "times identification changed the loop model it controls with"}};
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
