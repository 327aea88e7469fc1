// `lightning`: quiescent random-walk drift (Czegledi et al.'s model) plus fast
// transients — a lightning strike on an aerial (OPGW) cable turns the SOP about a
// random axis at rates field measurements put up to about 5.1 Mrad/s (docs/design.md
// §9). Event j, arriving at a_j, rotates about a uniformly random axis e_j by the
// angle theta_j(t) = integral of its rate w(t - a_j), in closed form:
//   gaussian: w(u) = peak exp(-(u - 4 d)^2 / (2 d^2)) on [0, 8 d], d the width;
//   damped:   w(u) = peak exp(-u / d) cos(2 pi f u) on [0, 10 d], d the decay time.
// s_in(t) = E_n(t) ... E_1(t) q(t), q the quiescent walk, E_j = R(theta_j(t), e_j); an
// event that is over keeps its full angle. Arrivals are periodic (first, interval)
// or Poisson (mean interval).
//
// Per event, the loop's response: its window runs from its arrival to the next
// arrival or the trial's end; the peak chord error in it, its periods above the
// recovery chord, and its recovery time — periods from the first period above that
// chord to the first period below it after the window's peak (0 if the peak stays
// below it), a lower bound (censored) if the window ends first. Anchored at the peak,
// a noise spike after the recovery does not decide it.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "framework/config/registry.hpp"
#include "plants/czegledi_step.hpp"
#include "plants/sop_speed.hpp"
#include "plants/uniform_sop.hpp"

namespace poltrack {
namespace {

struct LightningOptions {
  double linewidth = 1.0;  // Hz, quiescent drift
  std::string envelope = "gaussian";
  double peak = 1e5;       // rad/s
  double duration = 1e-5;  // s: gaussian width or damped decay time
  double frequency = 5e4;  // Hz, damped only
  std::string arrivals = "periodic";
  double first = 1e-4;     // s, periodic
  double interval = 3e-4;  // s
  double recovery_chord = 0.1;

  // Overlapping events cost a rotation each per period: at most 1000 at a time.
  std::string validate() const {
    const double window = (envelope == "gaussian" ? 8.0 : 10.0) * duration;
    return window / interval > 1000.0 ? "an event's window (8 or 10 durations) spans over 1000 intervals" : "";
  }
};

// One event's rotation angle at time u after its arrival, and its window's length.
class Envelope {
 public:
  explicit Envelope(const LightningOptions& o)
      : gaussian_(o.envelope == "gaussian"),
        peak_(o.peak),
        d_(o.duration),
        omega_(2.0 * std::numbers::pi * o.frequency) {}
  double window() const { return gaussian_ ? 8.0 * d_ : 10.0 * d_; }
  double angle(double u) const {
    u = std::min(std::max(u, 0.0), window());
    if (gaussian_) {
      const double k = 1.0 / (std::numbers::sqrt2 * d_);
      return peak_ * d_ * std::sqrt(0.5 * std::numbers::pi) * (std::erf((u - 4.0 * d_) * k) + std::erf(4.0 * d_ * k));
    }
    const double a = 1.0 / d_;
    return peak_ * (std::exp(-a * u) * (omega_ * std::sin(omega_ * u) - a * std::cos(omega_ * u)) + a) /
           (a * a + omega_ * omega_);
  }

 private:
  bool gaussian_;
  double peak_, d_, omega_;
};

struct Event {
  double arrival;  // s
  Stokes axis;
};

// The loop's response to one event, over its window.
struct EventResponse {
  double peak_chord = 0.0;
  std::int64_t above = 0;        // periods above the recovery chord
  std::int64_t first_above = 0;  // the first of them (0: none)
  std::int64_t returned = 0;     // first period below it after the peak (0: not yet)
};

class Lightning final : public Drift {
 public:
  Lightning(const LightningOptions& o, const TrialContext& ctx)
      : o_(o),
        envelope_(o),
        rng_(ctx.rng),
        period_s_(ctx.clock.period_s),
        sigma_(std::sqrt(2.0 * std::numbers::pi * o.linewidth * ctx.clock.period_s)),
        q_(ctx.start_sop),
        s_(ctx.start_sop),
        speed_(ctx.clock.period_s) {
    active_.reserve(16);
    next_arrival_ = o.arrivals == "periodic" ? o.first : exponential();
  }

  Stokes advance(std::int64_t period) override {
    const double t = static_cast<double>(period) * period_s_;
    began_ = next_arrival_ <= t;
    while (next_arrival_ <= t) arrive(period);
    RandomStream rng = rng_;  // in a local for the step: its words stay in registers
    q_ = czegledi_step(rng, sigma_, q_).next;
    rng_ = rng;
    // Events over for good (they end in arrival order: all windows are equally long).
    while (!active_.empty() && t - active_.front().arrival >= envelope_.window()) {
      settled_ = (rotation(active_.front(), t) * settled_).normalized();
      active_.erase(active_.begin());
    }
    Eigen::Quaterniond e = settled_;
    for (const Event& ev : active_) e = rotation(ev, t) * e;
    Stokes next = e * q_;
    next *= 1.5 - 0.5 * next.squaredNorm();  // |q| = 1 to 1e-15: one Newton step keeps it
    speed_.add(s_, next);
    s_ = next;
    last_ = period;
    return s_;
  }

  void observe(std::int64_t period, double chord) override {
    if (events_ == 0 || period < current_first_) return;
    EventResponse& r = response_;
    const bool above = !(chord < o_.recovery_chord);  // NaN counts as disturbed
    r.above += above ? 1 : 0;
    if (above && r.first_above == 0) r.first_above = period;
    if (!(chord <= r.peak_chord)) {
      r.peak_chord = std::isnan(chord) ? 2.0 : chord;
      r.returned = 0;
    } else if (!above && r.returned == 0) {
      r.returned = period;
    }
  }

  bool transient_began() const override { return began_; }

  void report(TrialProperties& out) const override {
    Totals all = totals_;
    if (events_ > 0) all.add(response_, o_.recovery_chord, last_);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto n = static_cast<double>(events_);
    speed_.report(out);
    out.set("events", n);
    out.set("event_peak_chord", events_ > 0 ? all.peak_sum / n : nan);
    out.set("event_peak_chord_max", events_ > 0 ? all.peak_max : nan);
    out.set("event_periods_above", events_ > 0 ? static_cast<double>(all.above_sum) / n : nan);
    out.set("event_recovery", events_ > 0 ? static_cast<double>(all.recovery_max) : nan);
    out.set("event_recovery_censored", all.unrecovered > 0 ? 1.0 : 0.0);
    out.set("event_unrecovered", static_cast<double>(all.unrecovered));
  }

 private:
  struct Totals {
    double peak_sum = 0.0, peak_max = 0.0;
    std::int64_t above_sum = 0, recovery_max = 0, unrecovered = 0;
    void add(const EventResponse& r, double chord, std::int64_t last) {
      peak_sum += r.peak_chord;
      peak_max = std::max(peak_max, r.peak_chord);
      above_sum += r.above;
      const bool disturbed = !(r.peak_chord < chord);
      if (disturbed && r.returned == 0) ++unrecovered;
      // Unrecovered: at least to the window's end.
      const std::int64_t recovery = !disturbed ? 0 : (r.returned > 0 ? r.returned : last + 1) - r.first_above;
      recovery_max = std::max(recovery_max, recovery);
    }
  };

  double exponential() { return -o_.interval * std::log(rng_.uniform()); }

  void arrive(std::int64_t period) {
    if (events_ > 0) totals_.add(response_, o_.recovery_chord, period - 1);
    response_ = {};
    current_first_ = period;
    ++events_;
    active_.push_back({next_arrival_, uniform_sop(rng_)});
    next_arrival_ += o_.arrivals == "periodic" ? o_.interval : exponential();
  }

  Eigen::Quaterniond rotation(const Event& ev, double t) const {
    const double half = 0.5 * envelope_.angle(t - ev.arrival);
    const Stokes v = std::sin(half) * ev.axis;
    return Eigen::Quaterniond(std::cos(half), v.x(), v.y(), v.z());
  }

  LightningOptions o_;
  Envelope envelope_;
  RandomStream rng_;
  double period_s_, sigma_;
  Stokes q_, s_;
  Eigen::Quaterniond settled_ = Eigen::Quaterniond::Identity();
  std::vector<Event> active_;
  double next_arrival_ = 0.0;
  std::int64_t events_ = 0, current_first_ = 0, last_ = 0;
  bool began_ = false;  // an event arrived at the last advance
  EventResponse response_;
  Totals totals_;
  SopSpeed speed_;
};

}  // namespace

void register_lightning(Registry& r) {
  Schema<LightningOptions> s;
  s.number("linewidth", &LightningOptions::linewidth, "Hz", "the quiescent random walk's polarization linewidth",
           between(0, 1e12))
      .choice("envelope", &LightningOptions::envelope, {"gaussian", "damped"},
              "an event's rotation rate: gaussian pulse, or damped oscillation from its peak")
      .number("peak", &LightningOptions::peak, "rad/s", "an event's peak rotation rate", between(0, 1e12))
      .number("duration", &LightningOptions::duration, "s", "gaussian: the pulse's width d; damped: the decay time d",
              between(1e-12, 1e6))
      .number("frequency", &LightningOptions::frequency, "Hz", "damped: the oscillation frequency f", between(0, 1e15))
      .choice("arrivals", &LightningOptions::arrivals, {"periodic", "poisson"},
              "periodic: at first + k interval; poisson: exponential gaps of mean interval")
      .number("first", &LightningOptions::first, "s", "periodic: the first event's arrival", between(0, 1e9))
      .number("interval", &LightningOptions::interval, "s", "time between arrivals (poisson: its mean)",
              between(1e-9, 1e9))
      .number("recovery_chord", &LightningOptions::recovery_chord, "chord",
              "chord error above which an event's period counts as disturbed", between(1e-6, 2));
  Plugin<Drift> p = make_plugin<Drift>(
      "lightning", "random-walk drift with fast transients: rotations about random axes, gaussian or damped", s,
      [](const LightningOptions& o, const TrialContext& ctx) { return std::make_unique<Lightning>(o, ctx); });
  p.properties = SopSpeed::properties();
  p.properties.push_back({"events", "count", "transient events that arrived during the trial"});
  p.properties.push_back(
      {"event_peak_chord", "chord", "mean over the trial's events of the peak chord error in the event's window"});
  p.properties.push_back({"event_peak_chord_max", "chord", "largest peak chord error over the trial's events"});
  p.properties.push_back(
      {"event_periods_above", "periods", "mean over events of the window's periods above recovery_chord"});
  p.properties.push_back({"event_recovery", "periods",
                          "largest over events of the periods from the first period above recovery_chord to the "
                          "first below it after the window's peak (a lower bound when a window ends before it)",
                          "event_recovery_censored"});
  p.properties.push_back({"event_recovery_censored", "1", "1 if some event's window ended before it recovered"});
  p.properties.push_back({"event_unrecovered", "count", "events whose window ended before they recovered"});
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
