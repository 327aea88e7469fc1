// `paper_arcs`: the reference drift of the authors' code (docs/design.md §5).
//
// Every `every` periods (from period 1) the input SOP turns by one step of
// speed * every * T rad about a fixed equatorial axis, along an arc toward a
// point drawn uniformly on the sphere. The arc's axis and angle come from the
// rotation step of §3 toward that point (generally not a great circle); it lasts
// floor(angle / step) steps, then a new point is drawn (at once again if that
// gives zero steps). In continuous time each step is taken right after the reading
// that closes the period before it.
#include <numbers>

#include "framework/config/registry.hpp"
#include "framework/core/rotation.hpp"
#include "plants/sop_speed.hpp"
#include "plants/uniform_sop.hpp"

namespace poltrack {
namespace {

struct PaperArcsOptions {
  double speed = 2.0 * std::numbers::pi / 200.0 / 5e-6;  // rad/s: 2 pi/200 per 5 us
  std::int64_t every = 5;                                // periods between drift steps
};

class PaperArcs final : public Drift {
 public:
  PaperArcs(const PaperArcsOptions& o, const TrialContext& ctx)
      : opt_(o),
        rng_(ctx.rng),
        s_(ctx.start_sop),
        step_(o.speed * static_cast<double>(o.every) * ctx.clock.period_s),
        speed_(ctx.clock.period_s) {}

  Stokes advance(std::int64_t period) override {
    if ((period - 1) % opt_.every != 0 || step_ == 0.0) {
      speed_.add_still();
      return s_;
    }
    if (left_ == 0) new_arc();
    const Stokes next = (turn_ * s_).normalized();
    speed_.add(s_, next);
    s_ = next;
    --left_;
    return s_;
  }
  // Continuous time: the SOP steps right after a reading and holds until the next
  // step, so a hold sees the SOP its closing reading sees (and the time-averaged error
  // of a hold is its sampled one).
  bool path(const Stokes&, const Stokes&, std::span<Stokes>) override { return false; }
  Stokes within(double f, const Stokes& from, const Stokes& to) const override { return f <= 0.0 ? from : to; }
  void report(TrialProperties& out) const override { speed_.report(out); }

 private:
  void new_arc() {
    // An arc shorter than one step is drawn again, as the reference code does.
    // With a step beyond pi no arc is long enough: after many tries take one step.
    for (int tries = 0;; ++tries) {
      const EquatorialRotation arc = equatorial_rotation(s_, uniform_sop(rng_));
      left_ = static_cast<std::int64_t>(std::min(std::floor(arc.theta / step_), 1e15));
      if (left_ > 0 || tries >= 1000) {
        left_ = std::max<std::int64_t>(left_, 1);
        turn_ = rotation_from_vector(step_ * arc.axis);
        return;
      }
    }
  }

  PaperArcsOptions opt_;
  RandomStream rng_;
  Stokes s_;
  Eigen::Quaterniond turn_ = Eigen::Quaterniond::Identity();
  double step_ = 0.0;
  SopSpeed speed_;
  std::int64_t left_ = 0;
};

}  // namespace

void register_paper_arcs(Registry& r) {
  Schema<PaperArcsOptions> s;
  s.number("speed", &PaperArcsOptions::speed, "rad/s",
           "rotation rate about the arc's axis (the SOP's own speed on the sphere is at most this)", between(0, 1e12))
      .integer("every", &PaperArcsOptions::every, "periods", "periods between drift steps (from period 1)",
               at_least(1));
  Plugin<Drift> p = make_plugin<Drift>(
      "paper_arcs", "the reference code's drift: arcs toward random points, stepped every few periods", s,
      [](const PaperArcsOptions& o, const TrialContext& ctx) { return std::make_unique<PaperArcs>(o, ctx); });
  p.properties = SopSpeed::properties();
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
