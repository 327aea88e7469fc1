// `example_dither`: a coordinate-dither hill climber on the measured chord — an
// example strategy built out of tree as a plugin (examples/plugin/README.md).
//
// It keeps a setting x (the initial voltages at first) and the chord error c_x it
// measured there against the target in force. While c_x > eps it tries one
// electrode at a time: y = x with voltage i moved by ±step (clamped to ±v_limit of
// the calibrated device), measured for one period (a probe). If the probe's chord
// is below c_x, x = y is kept, the probe's reading is the new c_x and the step grows
// by `grow` (up to max_step), the same move being tried again; otherwise the
// direction flips, then the next electrode comes, x is measured again for a fresh
// c_x, and after a whole round of failed moves (2 per voltage) the step shrinks by
// `shrink` (down to min_step). While c_x <= eps it holds x and watches.
//
// Honesty: it uses only the readings (never oracle()); every probe is a period
// whose error counts. A missing reading (non-finite or zero) holds x for a period
// and measures it again; a probe whose reading shows a new target is discarded and
// x measured again (its chord belonged to the old target). Periods are labelled
// `probe` (a trial setting y) or `hold` (x: watching, re-measuring, after a
// missing reading). No allocation in run(); it returns as soon as port.done().
#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

struct DitherOptions {
  double step = 0.5;       // V: initial dither amplitude
  double min_step = 0.02;  // V
  double max_step = 4.0;   // V
  double grow = 1.5;       // step factor after an accepted move
  double shrink = 0.5;     // step factor after a round without improvement
  double eps = 0.05;       // chord: hold below this
  std::string validate() const {
    if (min_step > max_step) return "min_step must not exceed max_step";
    if (step < min_step || step > max_step) return "step must lie in [min_step, max_step]";
    return {};
  }
};

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

// The measured chord to the target, or NaN for a missing reading.
double measured_chord(const Reading& r) {
  Stokes s;
  if (!normalize_sop(r.sop, r.target, s)) return kMissing;
  return chord_error(s, r.target);
}

class DitherStrategy final : public Strategy {
 public:
  explicit DitherStrategy(const DitherOptions& o) : opt_(o) {}

  void run(Port& port) override {
    if (port.done()) return;
    const double limit = port.calibrated_device().v_limit();
    Voltages x = port.initial_voltages();
    const int n = x.count;
    double step = opt_.step;
    int coord = 0, sign = 1, failures = 0;
    // The reference: x measured (c_x) against target t_x.
    const Reading* r = &port.measure(x, Phase::hold);
    double cx = measured_chord(*r);
    Stokes tx = r->target;
    while (!port.done()) {
      if (!std::isfinite(cx) || cx <= opt_.eps || n == 0) {
        r = &port.measure(x, Phase::hold);  // missing reading, or close enough: hold x
        cx = measured_chord(*r);
        tx = r->target;
        continue;
      }
      Voltages y = x;
      y[coord] = std::clamp(x[coord] + sign * step, -limit, limit);
      r = &port.measure(y, Phase::probe);
      const double cy = measured_chord(*r);
      if (std::isfinite(cy) && r->target == tx && cy < cx) {
        x = y;
        cx = cy;
        step = std::min(step * opt_.grow, opt_.max_step);
        failures = 0;
        continue;  // the same move again
      }
      if (std::isfinite(cy) && r->target == tx) {
        sign = -sign;
        if (sign > 0) coord = (coord + 1) % n;
        if (++failures >= 2 * n) {
          step = std::max(step * opt_.shrink, opt_.min_step);
          failures = 0;
        }
      }
      if (port.done()) return;
      r = &port.measure(x, Phase::hold);  // a fresh reference (or after a missing reading or a new target)
      cx = measured_chord(*r);
      tx = r->target;
    }
  }

 private:
  DitherOptions opt_;
};

}  // namespace

void register_example_dither(Registry& r) {
  Schema<DitherOptions> s;
  s.number("step", &DitherOptions::step, "V", "initial dither amplitude", positive())
      .number("min_step", &DitherOptions::min_step, "V", "smallest dither amplitude", positive())
      .number("max_step", &DitherOptions::max_step, "V", "largest dither amplitude", positive())
      .number("grow", &DitherOptions::grow, "1", "step factor after an accepted move", between(1, 10))
      .number("shrink", &DitherOptions::shrink, "1", "step factor after a round of failed moves",
              Range{0.0, 1.0, true, false})
      .number("eps", &DitherOptions::eps, "1", "hold while the measured chord is at most this", between(0, 2));
  r.strategies.add(make_plugin<Strategy>(
      "example_dither", "example plugin: coordinate-dither hill climber on the measured chord", s,
      [](const DitherOptions& o, const TrialContext&) { return std::make_unique<DitherStrategy>(o); }));
}

}  // namespace poltrack
