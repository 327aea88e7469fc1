// `example_precession`: the input SOP precesses about a fixed axis — an example
// drift plant built out of tree as a plugin (examples/plugin/README.md).
//
// Model: s_in(k) = R(a, omega * k * T) s0 at control instant k = 1, 2, ..., with s0 =
// scenario.start_sop, a the unit `axis` in Stokes space, omega = `speed` in rad/s
// (the rotation rate about a, right-handed), T = the loop period (clock.period_s).
// Closed form (Rodrigues): s_in(k) = s0 cos(theta) + (a x s0) sin(theta) + a (a.s0)(1 - cos(theta)),
// theta = omega k T. The SOP moves on a circle of the sphere at angular speed
// omega * |a x s0| = omega sin(angle between a and s0): omega on a great circle
// (a perpendicular to s0), 0 when s0 lies on the axis. No random numbers.
#include <cmath>

#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

struct PrecessionOptions {
  double speed = 6283.185307179586;  // rad/s: one turn per ms
  Stokes axis{1.0, 0.0, 0.0};        // unit vector in Stokes space
};

class Precession final : public Drift {
 public:
  Precession(const PrecessionOptions& o, const TrialContext& ctx)
      : s0_(ctx.start_sop),
        cross_(o.axis.cross(ctx.start_sop)),
        along_(o.axis * o.axis.dot(ctx.start_sop)),
        rate_(o.speed * ctx.clock.period_s) {}

  Stokes advance(std::int64_t period) override {
    const double theta = rate_ * static_cast<double>(period);
    const double c = std::cos(theta), s = std::sin(theta);
    return (s0_ * c + cross_ * s + along_ * (1.0 - c)).normalized();
  }

 private:
  Stokes s0_, cross_, along_;
  double rate_;  // rad per period
};

}  // namespace

void register_example_precession(Registry& r) {
  Schema<PrecessionOptions> s;
  s.number("speed", &PrecessionOptions::speed, "rad/s", "precession rate about the axis", between(-1e12, 1e12))
      .sop("axis", &PrecessionOptions::axis, "precession axis, a unit vector [s1, s2, s3] in Stokes space");
  r.drifts.add(make_plugin<Drift>(
      "example_precession", "example plugin: the input SOP precesses about a fixed axis at a constant rate", s,
      [](const PrecessionOptions& o, const TrialContext& ctx) { return std::make_unique<Precession>(o, ctx); }));
}

}  // namespace poltrack
