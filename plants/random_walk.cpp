// `random_walk`: the polarization drift model of Czegledi, Karlsson, Agrell and
// Johannisson (Sci. Rep. 6:21217, 2016; docs/design.md §9).
//
// Each period the fiber's Jones matrix is multiplied by exp(-i a.sigma), a drawn
// from N(0, s^2 I3) with s^2 = 2 pi dp T (dp: the polarization linewidth, Hz; T: the
// loop period). In Stokes space that is a rotation by 2|a| about a/|a|. Closed
// forms the tests check: E[(2|a|)^2] = 12 s^2, and the lag-k autocorrelation of the
// SOP E[s(t + kT).s(t)] = rho^k with rho = (1 + 2 (1 - 4 s^2) exp(-2 s^2)) / 3.
#include <cmath>
#include <numbers>

#include "framework/config/registry.hpp"
#include "plants/czegledi_step.hpp"
#include "plants/sop_speed.hpp"

namespace poltrack {
namespace {

struct RandomWalkOptions {
  double linewidth = 1.0;  // Hz
};

class RandomWalk final : public Drift {
 public:
  RandomWalk(const RandomWalkOptions& o, const TrialContext& ctx)
      : rng_(ctx.rng),
        s_(ctx.start_sop),
        sigma_(std::sqrt(2.0 * std::numbers::pi * o.linewidth * ctx.clock.period_s)),
        speed_(ctx.clock.period_s) {}

  Stokes advance(std::int64_t) override {
    // The stream in a local for the call: its words stay in registers, not in *this.
    RandomStream rng = rng_;
    const CzeglediStep step = czegledi_step(rng, sigma_, s_);
    rng_ = rng;
    speed_.add(s_, step.next);
    rotation_squares_ += step.angle_sq;
    ++periods_;
    s_ = step.next;
    return s_;
  }

  void report(TrialProperties& out) const override {
    speed_.report(out);
    out.set("rms_rotation", std::sqrt(rotation_squares_ / static_cast<double>(std::max<long long>(periods_, 1))));
  }

 private:
  RandomStream rng_;
  Stokes s_;
  double sigma_;
  SopSpeed speed_;
  double rotation_squares_ = 0.0;
  long long periods_ = 0;
};

}  // namespace

void register_random_walk(Registry& r) {
  Schema<RandomWalkOptions> s;
  s.number("linewidth", &RandomWalkOptions::linewidth, "Hz",
           "polarization linewidth dp: per period a ~ N(0, 2 pi dp T I3), a Stokes rotation by 2|a|", between(0, 1e12));
  Plugin<Drift> p = make_plugin<Drift>(
      "random_walk", "Czegledi et al.'s random walk: an isotropic random rotation every period", s,
      [](const RandomWalkOptions& o, const TrialContext& ctx) { return std::make_unique<RandomWalk>(o, ctx); });
  p.properties = SopSpeed::properties();
  p.properties.push_back({"rms_rotation", "rad", "rms over the trial's periods of the Stokes rotation angle 2|a|"});
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
