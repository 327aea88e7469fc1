// `scrambler`: the SOP driven round the sphere as a polarization scrambler drives
// it, at a rate r that a `ramp_to` raises linearly over the trial, and the speed at
// which the tracker breaks down (docs/design.md §9).
//
// The SOP runs along a great circle at the angle phi(t) = integral of r, and the
// circle's frame turns with phi itself — about its normal's two axes at the rates
// eps and sqrt(2) eps per radian, incommensurate, so the circles sweep the whole
// sphere:  s(t) = Q Rz(eps phi) Rx(sqrt(2) eps phi) (cos phi, sin phi, 0), with Q a
// random frame that puts s(0) at the scenario's start SOP. The SOP's speed is r times
// a factor within 1 +- (1 + sqrt(2)) eps.  r(t) = r0 + (r1 - r0) t / D, D the trial's
// duration; without a ramp r1 = r0.
//
// Each angle's sine and cosine advance by a complex rotor whose own step grows by a
// constant (phi is quadratic in k), resynchronized from the closed form every 4096
// periods: no trigonometry per period.
#include <complex>
#include <numbers>

#include "framework/config/registry.hpp"
#include "plants/breakdown.hpp"
#include "plants/sop_speed.hpp"

namespace poltrack {
namespace {

struct ScramblerOptions {
  double rate = 1e4;             // rad/s
  double ramp_to = 0.0;          // rad/s; 0: no ramp
  double precession = 0.01;      // rad of frame turn per rad of phi
  double breakdown_chord = 0.1;  // chord
  std::int64_t breakdown_periods = 100;
};

// cos + i sin of a + b k + c k^2 at k = 0, 1, 2, ... by two complex products a step.
class QuadraticPhase {
 public:
  QuadraticPhase(double a, double b, double c) : a_(a), b_(b), c_(c) { sync(0); }
  const std::complex<double>& value() const { return z_; }
  double at(double k) const { return a_ + k * (b_ + k * c_); }  // the phase at any (fractional) period
  // cos + i sin of the phase at k - 1 + i / n, i = 1 .. n - 1, after next(k): into
  // out[i - 1], by the same rotors on the finer step (two sincos in all).
  void inner(std::int64_t k, int n, std::complex<double>* out) const {
    const double h = 1.0 / n, x = static_cast<double>(k - 1);
    std::complex<double> z = prev_, step = std::polar(1.0, at(x + h) - at(x));
    const std::complex<double> growth = std::polar(1.0, 2.0 * c_ * h * h);
    for (int i = 1; i < n; ++i) {
      z *= step;
      step *= growth;
      out[i - 1] = z;
    }
  }
  void next(std::int64_t k) {  // to k, from k - 1
    prev_ = z_;
    if (k % 4096 == 0) return sync(k);
    z_ *= step_;
    step_ *= growth_;
  }

 private:
  void sync(std::int64_t k) {
    const auto x = static_cast<double>(k);
    z_ = std::polar(1.0, at(x));
    step_ = std::polar(1.0, at(x + 1.0) - at(x));  // b + c (2k + 1)
    growth_ = std::polar(1.0, 2.0 * c_);
  }
  double a_, b_, c_;
  std::complex<double> z_, step_, growth_, prev_;
};

class Scrambler final : public Drift {
 public:
  Scrambler(const ScramblerOptions& o, const TrialContext& ctx)
      : r0_(o.rate),
        r1_(o.ramp_to > 0.0 ? o.ramp_to : o.rate),
        period_s_(ctx.clock.period_s),
        duration_s_(static_cast<double>(ctx.clock.periods) * ctx.clock.period_s),
        phi_(phase(1.0)),
        tilt_(phase(std::numbers::sqrt2 * o.precession)),
        turn_(phase(o.precession)),
        detector_(o.breakdown_chord, o.breakdown_periods),
        speed_(ctx.clock.period_s) {
    RandomStream rng = ctx.rng;
    const Eigen::Quaterniond to_start = Eigen::Quaterniond::FromTwoVectors(Stokes::UnitX(), ctx.start_sop);
    frame_ = (to_start * Eigen::AngleAxisd(2.0 * std::numbers::pi * rng.uniform(), Stokes::UnitX())).toRotationMatrix();
    s_ = output();
  }

  Stokes advance(std::int64_t period) override {
    phi_.next(period);
    tilt_.next(period);
    turn_.next(period);
    const Stokes next = output();
    angle_ = speed_.add(s_, next);
    s_ = next;
    last_ = period;
    return s_;
  }

  // The closed form: the phases are quadratic in time, so the SOP at any instant of
  // the interval is output() at a fractional period.
  Stokes within(double f, const Stokes& from, const Stokes& to) const override {
    if (f <= 0.0) return from;
    if (f >= 1.0) return to;
    const double x = static_cast<double>(last_ - 1) + f;
    return output(std::polar(1.0, phi_.at(x)), std::polar(1.0, tilt_.at(x)), std::polar(1.0, turn_.at(x)));
  }

  // within() at every inner instant, its phases by the rotors (QuadraticPhase::inner).
  bool path(const Stokes& from, const Stokes& to, std::span<Stokes> nodes) override {
    const int n = static_cast<int>(nodes.size()) - 1;
    nodes[0] = from;
    nodes[static_cast<std::size_t>(n)] = to;
    std::complex<double> p[64], t[64], u[64];
    phi_.inner(last_, n, p);
    tilt_.inner(last_, n, t);
    turn_.inner(last_, n, u);
    for (int i = 1; i < n; ++i) nodes[static_cast<std::size_t>(i)] = output(p[i - 1], t[i - 1], u[i - 1]);
    return true;
  }

  void observe(std::int64_t period, double chord) override { detector_.observe(period, chord, angle_); }

  void report(TrialProperties& out) const override {
    speed_.report(out);
    // Never locked: it failed at the first window's speed.
    const double angle = detector_.angle_per_period();
    out.set("breakdown_speed", angle >= 0.0 ? angle / period_s_ : std::numeric_limits<double>::quiet_NaN());
    out.set("breakdown_rate",
            detector_.broke() ? rate(detector_.broke_at()) : std::numeric_limits<double>::quiet_NaN());
    out.set("breakdown_censored", detector_.broke() || !detector_.locked() ? 0.0 : 1.0);
    out.set("lock_period",
            detector_.locked() ? static_cast<double>(detector_.locked_at()) : std::numeric_limits<double>::quiet_NaN());
  }

 private:
  double rate(std::int64_t period) const {
    return r0_ + (r1_ - r0_) * static_cast<double>(period) * period_s_ / duration_s_;
  }
  // scale * phi(k T), phi(t) = r0 t + (r1 - r0) t^2 / (2 D), as a + b k + c k^2.
  QuadraticPhase phase(double scale) const {
    return QuadraticPhase(0.0, scale * r0_ * period_s_,
                          scale * 0.5 * (r1_ - r0_) * period_s_ * period_s_ / duration_s_);
  }
  Stokes output() const { return output(phi_.value(), tilt_.value(), turn_.value()); }
  Stokes output(const std::complex<double>& p, const std::complex<double>& t, const std::complex<double>& u) const {
    const Stokes tilted(p.real(), t.real() * p.imag(), t.imag() * p.imag());  // Rx(tilt) (cos phi, sin phi, 0)
    const Stokes turned(u.real() * tilted.x() - u.imag() * tilted.y(), u.imag() * tilted.x() + u.real() * tilted.y(),
                        tilted.z());
    return (frame_ * turned).normalized();
  }

  double r0_, r1_, period_s_, duration_s_;
  QuadraticPhase phi_, tilt_, turn_;
  Eigen::Matrix3d frame_;
  Stokes s_;
  BreakdownDetector detector_;
  SopSpeed speed_;
  std::int64_t last_ = 0;
  double angle_ = 0.0;  // the SOP's move in the last period, rad
};

}  // namespace

void register_scrambler(Registry& r) {
  Schema<ScramblerOptions> s;
  s.number("rate", &ScramblerOptions::rate, "rad/s", "scrambling rate r (the ramp's start r0)", between(0, 1e12))
      .number("ramp_to", &ScramblerOptions::ramp_to, "rad/s",
              "the rate at the trial's end, reached linearly from `rate`; 0: no ramp", between(0, 1e12))
      .number("precession", &ScramblerOptions::precession, "rad/rad",
              "turn of the great circle's frame per radian of the SOP's angle (eps)", between(0, 0.2))
      .number("breakdown_chord", &ScramblerOptions::breakdown_chord, "chord",
              "time-averaged chord whose moving mean at or above it is lost", between(1e-6, 2))
      .integer("breakdown_periods", &ScramblerOptions::breakdown_periods, "periods", "window of that moving mean",
               between(1, kMaxBreakdownWindow));
  Plugin<Drift> p = make_plugin<Drift>(
      "scrambler", "a scrambler's great circles round the whole sphere at rate r, optionally ramped", s,
      [](const ScramblerOptions& o, const TrialContext& ctx) { return std::make_unique<Scrambler>(o, ctx); });
  p.properties = SopSpeed::properties();
  p.properties.push_back({"breakdown_speed", "rad/s",
                          "the SOP's mean speed on the sphere over the first window of `breakdown_periods` whose mean "
                          "time-averaged chord is >= `breakdown_chord`, after the first below it; over the trial's "
                          "last window if none (censored), its first if it never locked",
                          "breakdown_censored"});
  p.properties.push_back({"breakdown_rate", "rad/s",
                          "the scrambling rate r at that window's middle (NaN: no breakdown); the speed is r times "
                          "a factor within 1 +- (1 + sqrt(2)) precession"});
  p.properties.push_back({"breakdown_censored", "1", "1 if tracking never broke down (breakdown_speed a lower bound)"});
  p.properties.push_back({"lock_period", "periods",
                          "last period of the first window whose mean chord is below `breakdown_chord` (NaN: never)"});
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
