// `zoh`: the zero-order-hold bound, an oracle. For each hold (docs/design.md §4) it
// reads the true input SOP through the coming period (Port::oracle_hold_path) and sets
// the one constant setting that minimizes the hold's time-averaged chord: the exact
// rotation carrying the path's point of least mean chord distance — its spherical
// geometric median, by Weiszfeld's iteration on the quadrature's weights — onto the
// target. Each hold's error depends only on its own setting when the electrodes take a
// command at once, so on a device without lag no strategy that holds its voltages
// through a period can have a lower time-averaged chord (a property test checks it); a
// target change, known to no strategy before its reading, still costs it a hold. With a
// lag the electrodes move within the period and a strategy that shapes that motion can
// do better: there it is a reference, not a floor. On a steady rotation by phi per
// period along a great circle the median is the arc's midpoint, and the time-averaged
// chord (8 / phi)(1 - cos(phi / 4)) = rT/4 to first order.
#include <array>
#include <cmath>
#include <vector>

#include "framework/config/registry.hpp"
#include "framework/loop/hold_error.hpp"
#include "strategies/rotation_step.hpp"

namespace poltrack {
namespace {

struct ZohOptions {};

constexpr int kWeiszfeldSteps = 5;  // a start for the search: the search decides the result

// The unit p that minimizes sum w_i |s_i - p| over unit vectors: Weiszfeld's fixed point
// p = normalize(sum w_i s_i / |s_i - p|), from the normalized weighted mean. Defined for
// any path: a point on it when the weights cancel (a path round a great circle).
Stokes spherical_median(const std::vector<Stokes>& s, const std::vector<double>& w) {
  Stokes mean = Stokes::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) mean += w[i] * s[i];
  Stokes p = mean.norm() > 1e-12 ? Stokes(mean.normalized()) : s[s.size() / 2];
  for (int it = 0; it < kWeiszfeldSteps; ++it) {
    Stokes next = Stokes::Zero();
    for (std::size_t i = 0; i < s.size(); ++i) next += w[i] / std::max((s[i] - p).norm(), 1e-12) * s[i];
    if (!(next.norm() > 1e-300)) break;
    p = next.normalized();
  }
  return p;
}

// The hold's time-averaged chord, as the recorder's quadrature has it, with the output
// at p when the input is at s_i.
double hold_chord(const std::vector<Stokes>& s, const Stokes& p, std::vector<double>& q) {
  for (std::size_t i = 0; i < s.size(); ++i) q[i] = (s[i] - p).squaredNorm();
  return hold_mean_chord(q);
}

// From the median, a pattern search on the tangent plane for the least hold chord of the
// recorder's own quadrature (which Simpson's weights only approximate where the chord
// touches zero between instants): the bound is then a floor for the metric as recorded.
Stokes refine(const std::vector<Stokes>& s, Stokes p, std::vector<double>& q) {
  const Stokes u = p.unitOrthogonal(), v = p.cross(u);
  // Down to 1/256 of the path's length: the chord's average is quadratic about its least,
  // so within about 1e-5 of it.
  const double length = std::max((s.front() - s.back()).norm(), 1e-9);
  double best = hold_chord(s, p, q), step = length / 32.0;  // the median is near
  for (int evaluations = 0; step > length / 256.0 && evaluations < 100;) {
    bool moved = false;
    for (const Stokes& d : {u, Stokes(-u), v, Stokes(-v)}) {
      const Stokes trial = (p + step * d).normalized();
      const double c = hold_chord(s, trial, q);
      ++evaluations;
      if (c < best) {
        best = c;
        p = trial;
        moved = true;
        break;
      }
    }
    if (!moved) step *= 0.5;
  }
  return p;
}

class ZohStrategy final : public Strategy {
 public:
  explicit ZohStrategy(const TrialContext& ctx)
      : path_(static_cast<std::size_t>(ctx.hold_intervals > 0 ? ctx.hold_intervals : 8) + 1),
        weights_(path_.size()),
        q_(path_.size()) {
    // Simpson's weights on the path's instants, as the hold's quadrature has them.
    const std::size_t n = path_.size() - 1;
    for (std::size_t i = 0; i <= n; ++i) weights_[i] = (i == 0 || i == n ? 1.0 : i % 2 == 1 ? 4.0 : 2.0) / (3.0 * n);
  }

  void run(Port& port) override {
    const OracleView truth = port.oracle();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    while (!port.done()) {
      port.oracle_hold_path(path_);
      const Stokes median = spherical_median(path_, weights_);
      const Stokes aim = all_finite(median) ? refine(path_, median, q_) : median;
      Stokes s;
      if (!normalize_sop(aim, r->target, s)) {  // no defined truth: hold
        r = &port.measure(r->applied, Phase::hold);
        continue;
      }
      r = &port.measure(rotation_step(*truth.device, r->applied, s, r->target), Phase::rotation);
    }
  }

 private:
  std::vector<Stokes> path_;
  std::vector<double> weights_, q_;
};

}  // namespace

void register_zoh(Registry& r) {
  Schema<ZohOptions> s;
  Plugin<Strategy> p = make_plugin<Strategy>(
      "zoh",
      "the zero-order-hold bound: per hold the constant setting of least time-averaged chord on the true path "
      "(an oracle)",
      s, [](const ZohOptions&, const TrialContext& ctx) { return std::make_unique<ZohStrategy>(ctx); },
      std::function<bool(const ZohOptions&)>([](const ZohOptions&) { return true; }));
  p.max_stages = 1;  // one stage makes every rotation the loop needs
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
