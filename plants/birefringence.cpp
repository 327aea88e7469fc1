// `birefringence`: continuous stochastic birefringence (docs/design.md §9).
//
// ds/dt = Omega(t) x s, each component of the rotation rate Omega (rad/s) an
// Ornstein-Uhlenbeck process of correlation time `tau` (plants/ou_spline.hpp). For
// an isotropic Omega, E|Omega x s|^2 = 2 sigma^2, so sigma = rms_speed / sqrt(2)
// gives the asked rms SOP speed. CVODE integrates the whole trial in its own steps
// and the control instants, and the instants within each period the continuous-time
// metrics ask for, are read from its dense output (plants/rotation_ode.hpp).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "framework/config/registry.hpp"
#include "plants/ou_spline.hpp"
#include "plants/rotation_ode.hpp"
#include "plants/sop_speed.hpp"

namespace poltrack {
namespace {

struct BirefringenceOptions {
  double rms_speed = 1e4;  // rad/s
  double tau = 1e-3;       // s
  std::int64_t grid = 32;  // OU samples per tau
  double rtol = 1e-6;
  double atol = 1e-9;
};

class OuRate final : public RateSource {
 public:
  explicit OuRate(OuSpline spline) : spline_(spline) {}
  bool rate(double t, Eigen::Vector3d& out) override { return spline_.rate(t, out); }
  double reach_back() const { return spline_.reach_back(); }

 private:
  OuSpline spline_;
};

class Birefringence final : public Drift {
 public:
  Birefringence(const BirefringenceOptions& o, const TrialContext& ctx)
      : period_s_(ctx.clock.period_s),
        rate_(OuSpline(o.rms_speed / std::sqrt(2.0), o.tau, static_cast<int>(o.grid), ctx.rng)),
        ode_(rate_, ctx.start_sop, rate_.reach_back(), OdeTolerances{o.rtol, o.atol}),
        s_(ctx.start_sop),
        speed_(ctx.clock.period_s),
        inner_(static_cast<std::size_t>(std::max(ctx.hold_intervals - 1, 0))) {}

  Stokes advance(std::int64_t period) override {
    // The instants within the period first, from the same dense output as the control
    // instants (CVODE's steps do not depend on the instants asked).
    const double n = static_cast<double>(inner_.size() + 1);
    for (std::size_t i = 0; i < inner_.size(); ++i)
      inner_[i] = ode_.at((static_cast<double>(period - 1) + static_cast<double>(i + 1) / n) * period_s_);
    const Stokes next = ode_.at(static_cast<double>(period) * period_s_);
    speed_.add(s_, next);
    s_ = next;
    return s_;
  }

  bool path(const Stokes& from, const Stokes& to, std::span<Stokes> nodes) override {
    if (nodes.size() != inner_.size() + 2) return Drift::path(from, to, nodes);
    nodes[0] = from;
    std::copy(inner_.begin(), inner_.end(), nodes.begin() + 1);
    nodes[nodes.size() - 1] = to;
    return true;
  }

  void report(TrialProperties& out) const override {
    speed_.report(out);
    const OdeCounts c = ode_.counts();
    out.set("cvode_steps", static_cast<double>(c.steps));
    out.set("cvode_rejected", static_cast<double>(c.rejected));
    out.set("cvode_rhs", static_cast<double>(c.rhs));
    out.set("cvode_restarts", static_cast<double>(c.restarts));
    out.set("norm_drift", ode_.norm_drift());
  }

 private:
  double period_s_;
  OuRate rate_;
  RotationOde ode_;
  Stokes s_;
  SopSpeed speed_;
  std::vector<Stokes> inner_;  // the input SOP at the hold_intervals - 1 inner instants of the last period
};

}  // namespace

void register_birefringence(Registry& r) {
  Schema<BirefringenceOptions> s;
  s.number("rms_speed", &BirefringenceOptions::rms_speed, "rad/s", "rms angular speed of the input SOP",
           between(0, 1e9))
      .number("tau", &BirefringenceOptions::tau, "s", "correlation time of each component of the rotation rate",
              between(1e-7, 1e6))
      .integer("grid", &BirefringenceOptions::grid, "samples per tau",
               "Ornstein-Uhlenbeck samples per correlation time, joined by a quintic B-spline", between(16, 1024))
      .number("rtol", &BirefringenceOptions::rtol, "1", "CVODE's relative tolerance per step", between(1e-14, 1e-4))
      .number("atol", &BirefringenceOptions::atol, "1", "CVODE's absolute tolerance per step, per Stokes component",
              between(1e-16, 1e-3));
  Plugin<Drift> p = make_plugin<Drift>(
      "birefringence", "continuous stochastic birefringence: ds/dt = Omega x s, Omega Ornstein-Uhlenbeck, CVODE", s,
      [](const BirefringenceOptions& o, const TrialContext& ctx) { return std::make_unique<Birefringence>(o, ctx); });
  p.properties = SopSpeed::properties();
  p.properties.push_back({"cvode_steps", "count", "internal steps CVODE took over the trial"});
  p.properties.push_back({"cvode_rejected", "count", "CVODE steps that failed the error test and were retried"});
  p.properties.push_back({"cvode_rhs", "count", "evaluations of Omega x s"});
  p.properties.push_back(
      {"cvode_restarts", "count", "restarts of CVODE after putting the state back on the unit sphere"});
  p.properties.push_back({"norm_drift", "1", "largest | |s| - 1 | of the integrated state before renormalizing"});
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
