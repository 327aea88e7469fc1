// Numerical property tests: 10^6 random cases per property (fixed seeds), with a
// large fraction of near-degenerate and degenerate inputs drawn on purpose — equal
// and nearly equal SOP pairs, exactly and nearly antipodal pairs, differences
// (nearly) parallel to s3 (mirror images through the equator), the poles and points
// near them, components that are -0.0, tiny (1e-300), subnormal (5e-324) or in the
// band where their square is subnormal (1e-154 .. 1e-162), huge voltages (±1e6,
// ±1e15, ±1e300 V, ±v_limit exactly), and device parameters at the validation floor
// (|v_pi|, |v0| = 1e-3 V).
//
// Properties:
//   (a) the device's forward model is finite and unit-norm;
//   (b) the state estimator inverts it, and the drive equations realize the asked
//       retardation / rotation (forward(inverse(x)) = x);
//   (c) the rotation step lands on the target from any start, antipodal included;
//   (d) every registered strategy, fed degenerate readings through a fake port, emits
//       only finite voltages (within the bounds it documents) and never throws or hangs;
//   (e) polarimeter readings are unit vectors whatever the noise.
// Every failure prints its inputs with %.17g (the first few of each property; then a
// count), so a case can be replayed.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cfloat>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/input_error.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/random.hpp"
#include "framework/core/rotation.hpp"
#include "framework/engine/runner.hpp"
#include "framework/hardware/device.hpp"
#include "framework/hardware/polarimeter.hpp"
#include "strategies/rotation_step.hpp"

using namespace poltrack;

namespace {

constexpr int kCases = 1000000;
constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::string g17(double x) { return fmt::format("{:.17g}", x); }
std::string v17(const Eigen::Vector3d& s) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", s.x(), s.y(), s.z()); }
std::string volts17(const Voltages& v) {
  std::string out = "[";
  for (int i = 0; i < v.count; ++i) out += (i ? ", " : "") + g17(v[i]);
  return out + "]";
}
std::string stage17(const StageParams& p) {
  return fmt::format("{{v_pi: {:.17g}, v0: {:.17g}, va_bias: {:.17g}, vc_bias: {:.17g}}}", p.v_pi, p.v0, p.va_bias,
                     p.vc_bias);
}
std::string device17(const Device& d) {
  std::string out = "stages [";
  for (int k = 0; k < d.stages(); ++k) out += (k ? ", " : "") + stage17(d.stage(k));
  return out + "], v_limit " + g17(d.v_limit());
}

// A norm that neither overflows nor underflows (the reference the properties are checked with).
double safe_norm(const Eigen::Vector3d& s) { return std::hypot(s.x(), s.y(), s.z()); }
bool is_unit(const Eigen::Vector3d& s, double tol) { return all_finite(s) && std::abs(safe_norm(s) - 1.0) <= tol; }

// Collects the failures of one property: the first few are reported with their inputs,
// the rest only counted (a broken property would otherwise print 10^6 lines).
class Failures {
 public:
  explicit Failures(std::string property) : property_(std::move(property)) {}
  ~Failures() {
    EXPECT_EQ(count_, 0) << property_ << ": " << count_ << " failing cases of " << cases_
                         << " (the first ones are printed above)";
  }
  template <class What>
  void check(bool ok, What&& what) {
    ++cases_;
    if (ok) return;
    if (count_++ < 6) ADD_FAILURE() << property_ << " fails for " << what();
  }
  long count() const { return count_; }

 private:
  std::string property_;
  long count_ = 0, cases_ = 0;
};

// Random inputs with the degenerate cases drawn on purpose.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : g_(seed) {}

  std::uint64_t below(std::uint64_t n) { return g_() % n; }
  double uni() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double sign() { return (g_() & 1u) ? 1.0 : -1.0; }
  double normal() { return n_(g_); }

  // Tiny magnitudes: zeros of both signs, the smallest subnormal, 1e-300, subnormals,
  // the band whose squares are subnormal, and log-uniform down to 1e-323.
  double tiny() {
    switch (below(8)) {
      case 0:
        return 0.0;
      case 1:
        return -0.0;
      case 2:
        return sign() * 5e-324;
      case 3:
        return sign() * 1e-300;
      case 4:
        return sign() * std::ldexp(1.0 + uni(), -1074 + static_cast<int>(below(52)));  // subnormal
      case 5:
        return sign() * std::pow(10.0, -153.0 - 10.0 * uni());  // squares subnormal
      default:
        return sign() * std::pow(10.0, -1.0 - 322.0 * uni());
    }
  }

  Stokes gaussian_sop() {
    for (;;) {
      const Stokes s(normal(), normal(), normal());
      if (s.norm() > 1e-3) return s / s.norm();
    }
  }

  // A unit SOP: uniform, or one of the degenerate kinds.
  Stokes sop() {
    switch (below(12)) {
      case 0:
      case 1:
      case 2:
      case 3:
        return gaussian_sop();
      case 4:
        return Stokes((g_() & 1u) ? 0.0 : -0.0, (g_() & 1u) ? 0.0 : -0.0, sign());  // a pole
      case 5:
        return unit(Stokes(tiny(), tiny(), sign()));  // near a pole
      case 6: {                                       // on the equator
        const double a = 2.0 * kPi * uni();
        return unit(Stokes(std::cos(a), std::sin(a), (g_() & 1u) ? tiny() : 0.0));
      }
      case 7: {  // on the meridians s2 = 0 or s1 = 0 (a component exactly zero or tiny)
        const double b = kPi * (uni() - 0.5);
        const double c = sign() * std::cos(b), z = std::sin(b), t = tiny();
        return unit((g_() & 1u) ? Stokes(c, t, z) : Stokes(t, c, z));
      }
      case 8: {  // the equatorial axis states (the reference targets), with signed zeros
        const double z0 = (g_() & 1u) ? 0.0 : -0.0;
        return (g_() & 1u) ? Stokes(sign(), z0, z0) : Stokes(z0, sign(), z0);
      }
      case 9: {  // one subnormal or tiny component
        Stokes s = gaussian_sop();
        s[static_cast<int>(below(3))] = tiny();
        return unit(s);
      }
      case 10:
        return unit(Stokes(sign(), tiny(), tiny()));  // near s1
      default:
        return unit(Stokes(sign() * 0.6, tiny(), sign() * 0.8));  // 0.36 + 0.64 = 1 exactly
    }
  }

  // Nearby: a perturbation of any magnitude from 1e-1 down to subnormal.
  Stokes near(const Stokes& s) { return unit(s + Stokes(tiny(), tiny(), tiny())); }

  // A pair (from, to) of the kinds that make the rotation step degenerate.
  void pair(Stokes& from, Stokes& to) {
    from = sop();
    switch (below(10)) {
      case 0:
      case 1:
        to = sop();
        break;
      case 2:
        to = from;  // equal
        break;
      case 3:
        to = near(from);  // nearly equal
        break;
      case 4:
        to = -from;  // antipodal
        break;
      case 5:
        to = near(-from);  // nearly antipodal
        break;
      case 6:
        to = Stokes(from.x(), from.y(), -from.z());  // mirror: to - from parallel to s3
        break;
      case 7:
        to = unit(Stokes(from.x() + tiny(), from.y() + tiny(), -from.z()));  // nearly mirror
        break;
      case 8:
        from = Stokes(0, 0, sign());  // a pole to anything
        to = (g_() & 1u) ? sop() : unit(Stokes(tiny(), tiny(), sign()));
        break;
      default:
        to = (g_() & 1u) ? Stokes(0, 0, sign()) : unit(Stokes(tiny(), tiny(), sign()));  // anything to a pole
        break;
    }
  }

  // A stage whose parameters pass StageParams::validate(), the floors and ceilings included.
  StageParams stage() {
    auto magnitude = [&] {
      switch (below(6)) {
        case 0:
          return 1e-3;  // the validation floor
        case 1:
          return 1e4;
        case 2:
          return 1e-3 * (1.0 + 1e-3 * uni());
        default:
          return std::pow(10.0, -3.0 + 7.0 * uni());
      }
    };
    auto bias = [&] {
      switch (below(6)) {
        case 0:
          return (g_() & 1u) ? 0.0 : -0.0;
        case 1:
          return sign() * 1e4;
        case 2:
          return tiny();
        default:
          return (below(2) ? 1.0 : 1e4) * (2.0 * uni() - 1.0);
      }
    };
    if (below(4) == 0) return StageParams{};  // the reference stage
    StageParams p{sign() * magnitude(), sign() * magnitude(), bias(), bias()};
    return p;
  }

  Device device() {
    std::vector<StageParams> st(1 + below(kMaxStages));
    for (auto& p : st) p = stage();
    double limit = 70.0;
    switch (below(4)) {
      case 0:
        limit = 1e4;  // the largest v_limit a configuration accepts
        break;
      case 1:
        limit = std::pow(10.0, -3.0 + 7.0 * uni());
        break;
      default:
        break;
    }
    return Device(st, limit);
  }

  // A voltage, raw: anything finite, from exact zeros to ±1e300.
  double raw_voltage(const Device& d, int i) {
    const StageParams& p = d.stage(i / 2);
    switch (below(12)) {
      case 0:
        return sign() * d.v_limit();  // exactly at the limit
      case 1:
        return (g_() & 1u) ? 0.0 : -0.0;
      case 2:
        return i % 2 ? p.vc_bias : p.va_bias;  // exactly the bias: zero retardation
      case 3:
        return (i % 2 ? p.vc_bias : p.va_bias) + tiny();
      case 4:
        return sign() * 1e6;
      case 5:
        return sign() * 1e15;
      case 6:
        return sign() * 1e300;
      case 7:
        return tiny();
      default:
        return d.v_limit() * (2.0 * uni() - 1.0);
    }
  }
  Voltages raw_voltages(const Device& d) {
    Voltages v = Voltages::zeros(d.stages());
    for (int i = 0; i < v.count; ++i) v[i] = raw_voltage(d, i);
    return v;
  }

 private:
  static Stokes unit(const Stokes& s) { return s / safe_norm(s); }
  std::mt19937_64 g_;
  std::normal_distribution<double> n_;
};

}  // namespace

// ---------------------------------------------------------------------------
// (a) The forward model: R(v) s is a finite unit vector.

// For every voltage the device can receive (the environment saturates to ±v_limit,
// v_limit <= 1e4 V) and every stage that passes validation.
TEST(NumericProperties, DeviceForwardIsFiniteAndUnitForReceivableVoltages) {
  Draw draw(0xA1);
  Failures fail("|R(v) s| = 1 for saturated voltages");
  for (int i = 0; i < kCases; ++i) {
    const Device dev = draw.device();
    const Voltages v = dev.saturate(draw.raw_voltages(dev));
    const Stokes s = draw.sop();
    const Stokes out = dev.apply(v, s);
    const Eigen::Quaterniond q = dev.rotation(v);
    fail.check(is_unit(out, 1e-12) && std::isfinite(q.w()) && std::abs(q.norm() - 1.0) <= 1e-12,
               [&] { return fmt::format("{}, v = {}, s = {} -> {}", device17(dev), volts17(v), v17(s), v17(out)); });
  }
}

// For every finite voltage: Device::rotation/apply take unsaturated voltages too (and
// rotation.hpp promises a finite result "for every finite input"). Expected to fail
// while rotation_from_vector computes |v| as sqrt(v.v), which overflows to inf for
// |Gamma| > ~1.34e154 rad (e.g. 1e300 V on a reference stage): sin(inf) = NaN.
TEST(NumericProperties, DeviceForwardIsFiniteAndUnitForAnyFiniteVoltages) {
  Draw draw(0xA2);
  Failures fail("|R(v) s| = 1 for any finite voltages");
  for (int i = 0; i < kCases; ++i) {
    const Device dev = draw.device();
    const Voltages v = draw.raw_voltages(dev);
    const Stokes s = draw.sop();
    const Stokes out = dev.apply(v, s);
    fail.check(is_unit(out, 1e-12),
               [&] { return fmt::format("{}, v = {}, s = {} -> {}", device17(dev), volts17(v), v17(s), v17(out)); });
  }
}

// ---------------------------------------------------------------------------
// (b) Inverses: the state estimator and the drive equations.

// invert(v, apply(v, s)) = s: both apply the same unit quaternions, one conjugated, so the
// round trip is exact up to a few roundings per stage (1e-12 leaves a margin of ~1000).
TEST(NumericProperties, StateEstimatorInvertsTheForwardModel) {
  Draw draw(0xB1);
  Failures fail("invert(v, apply(v, s)) = s");
  for (int i = 0; i < kCases; ++i) {
    const Device dev = draw.device();
    const Voltages v = dev.saturate(draw.raw_voltages(dev));
    const Stokes s = draw.sop();
    const Stokes out = dev.apply(v, s);
    const Stokes back = dev.invert(v, out);
    fail.check(is_unit(back, 1e-12) && safe_norm(back - s) <= 1e-12, [&] {
      return fmt::format("{}, v = {}, s = {} -> out {} -> back {}", device17(dev), volts17(v), v17(s), v17(out),
                         v17(back));
    });
  }
}

// The drive equations are the inverse of the retardation: drive(k, alpha, delta) gives
// finite voltages whose retardation is 2 pi delta (cos alpha, sin alpha, 0), and
// drive_rotation(k, e, theta) gives voltages whose stage rotation is R(theta e).
// Tolerance: the voltages are exact up to rounding, |dV| <= 4 eps (|Va| + |Vc| + |biases|),
// and Gamma amplifies a voltage error by pi (1/|v_pi| + 1/(2|v0|)): near the validation
// floor (1e-3 V) with 1e4 V biases that is ~1e-8 rad, the conditioning of the stage itself.
// Plus a few roundings of Gamma and of the rotation (16 eps (1 + |Gamma|)).
TEST(NumericProperties, DriveEquationsRealizeTheAskedRetardationAndRotation) {
  Draw draw(0xB2);
  Failures finite("drive voltages are finite");
  Failures plate("retardation(drive(alpha, delta)) = 2 pi delta (cos alpha, sin alpha, 0)");
  Failures rot("R(drive_rotation(e, theta)) s = R(theta e) s");
  Failures bound("|V - bias| <= hypot(2 v0, v_pi) delta for a rotation step");
  for (int i = 0; i < kCases; ++i) {
    const Device dev = draw.device();
    const int k = static_cast<int>(draw.below(static_cast<std::uint64_t>(dev.stages())));
    const StageParams& p = dev.stage(k);
    auto tol_for = [&](const Voltages& v, double gamma) {
      const double dv =
          4.0 * kEps * (std::abs(v[2 * k]) + std::abs(v[2 * k + 1]) + std::abs(p.va_bias) + std::abs(p.vc_bias));
      return kPi * 2.0 * dv * (1.0 / std::abs(p.v_pi) + 1.0 / (2.0 * std::abs(p.v0))) + 16.0 * kEps * (1.0 + gamma);
    };
    // A plate: any azimuth (including huge and exact multiples of pi/2), delta in [0, 2] or exact.
    double alpha = 0.0, delta = 0.0;
    switch (draw.below(5)) {
      case 0:
        alpha = static_cast<double>(draw.below(8)) * kPi / 4.0 - kPi;
        break;
      case 1:
        alpha = draw.sign() * std::pow(10.0, 15.0 * draw.uni());
        break;
      default:
        alpha = 2.0 * kPi * draw.uni() - kPi;
    }
    switch (draw.below(5)) {
      case 0:
        delta = static_cast<double>(draw.below(5)) * 0.25;
        break;
      case 1:
        delta = std::abs(draw.tiny());
        break;
      default:
        delta = 2.0 * draw.uni();
    }
    Voltages v = Voltages::zeros(dev.stages());
    dev.drive(k, alpha, delta, v);
    finite.check(v.finite(), [&] {
      return fmt::format("{}, stage {}, alpha {:.17g}, delta {:.17g} -> {}", device17(dev), k, alpha, delta,
                         volts17(v));
    });
    const Eigen::Vector3d want = 2.0 * kPi * delta * Eigen::Vector3d(std::cos(alpha), std::sin(alpha), 0.0);
    const Eigen::Vector3d got = dev.retardation(k, v[2 * k], v[2 * k + 1]);
    plate.check(safe_norm(got - want) <= tol_for(v, safe_norm(want)) && got.z() == 0.0, [&] {
      return fmt::format("{}, stage {}, alpha {:.17g}, delta {:.17g} -> v {} -> Gamma {} (want {})", device17(dev), k,
                         alpha, delta, volts17(v), v17(got), v17(want));
    });

    // A rotation about a unit equatorial axis by theta in [0, pi], as the rotation step asks.
    Eigen::Vector3d e;
    switch (draw.below(4)) {
      case 0:
        e = draw.below(2) ? Eigen::Vector3d(draw.sign(), draw.sign() * 0.0, 0.0)
                          : Eigen::Vector3d(draw.sign() * 0.0, draw.sign(), 0.0);
        break;
      default: {
        const double a = 2.0 * kPi * draw.uni();
        e = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      }
    }
    double theta = 0.0;
    switch (draw.below(5)) {
      case 0:
        theta = draw.below(2) ? 0.0 : kPi;
        break;
      case 1:
        theta = std::abs(draw.tiny());
        break;
      default:
        theta = kPi * draw.uni();
    }
    Voltages w = Voltages::zeros(dev.stages());
    for (int j = 0; j < dev.stages(); ++j) dev.drive(j, 0.0, 0.0, w);  // other stages: identity
    dev.drive_rotation(k, e, theta, w);
    const Stokes s = draw.sop();
    const Stokes out = dev.apply(w, s);
    const Stokes expect = rotation_from_vector(theta * e) * s;
    rot.check(w.finite() && safe_norm(out - expect) <= tol_for(w, theta), [&] {
      return fmt::format("{}, stage {}, e {}, theta {:.17g}, s {} -> v {} -> {} (want {})", device17(dev), k, v17(e),
                         theta, v17(s), volts17(w), v17(out), v17(expect));
    });
    // |Va - bias| = theta/(2 pi) |2 v0 e2 - v_pi e1| <= (theta / 2 pi) hypot(2 v0, v_pi) (Cauchy-Schwarz):
    // with theta <= pi a rotation step never needs more than half of hypot(2 v0, v_pi) from the bias.
    const double half = theta / (2.0 * kPi) * std::hypot(2.0 * p.v0, p.v_pi) * (1.0 + 1e-14);
    // (plus the rounding of the bias sum, and a few subnormal ulps when theta is subnormal)
    const double slack = 16.0 * std::numeric_limits<double>::denorm_min();
    bound.check(std::abs(w[2 * k] - p.va_bias) <= half + 4.0 * kEps * std::abs(p.va_bias) + slack &&
                    std::abs(w[2 * k + 1] - p.vc_bias) <= half + 4.0 * kEps * std::abs(p.vc_bias) + slack,
                [&] {
                  return fmt::format("{}, stage {}, e {}, theta {:.17g} -> v {}", device17(dev), k, v17(e), theta,
                                     volts17(w));
                });
  }
}

// ---------------------------------------------------------------------------
// (c) The rotation step: an equatorial axis and an angle in [0, pi] carrying from onto to.

namespace {
// Landing tolerance. Rotations keep norms, so |R from - to| >= ||from| - |to||, ~1e-16 for
// unit inputs; and because the axis is forced (the only equatorial axis perpendicular to
// to - from), the rotation runs on a circle of radius r (the distance of `from` from the
// axis), where the inputs' norm mismatch becomes a radius mismatch of ~1e-16 / r
// (test_rotation.cpp: "conditioning, not a defect"). 2e-15 / r is 4x that estimate;
// 1e-12 covers the rest with a margin of ~1000.
double landing_tolerance(const Stokes& from, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d e = axis / safe_norm(axis);
  const double r = safe_norm(from - e.dot(from) * e);
  return 1e-12 + 2e-15 / std::max(r, 1e-300);
}
}  // namespace

TEST(NumericProperties, RotationStepLandsOnTheTargetFromAnyStart) {
  Draw draw(0xC1);
  Failures shape("the rotation step gives a finite unit equatorial axis and theta in [0, pi]");
  Failures lands("the rotation step lands on the target");
  for (int i = 0; i < kCases; ++i) {
    Stokes from, to;
    draw.pair(from, to);
    const EquatorialRotation r = equatorial_rotation(from, to);
    const bool ok = std::isfinite(r.theta) && all_finite(r.axis) && r.axis.z() == 0.0 &&
                    std::abs(safe_norm(r.axis) - 1.0) <= 1e-15 && r.theta >= 0.0 && r.theta <= kPi;
    shape.check(ok, [&] {
      return fmt::format("from {}, to {} -> axis {} (|axis| - 1 = {:.3g}), theta {:.17g}", v17(from), v17(to),
                         v17(r.axis), safe_norm(r.axis) - 1.0, r.theta);
    });
    const Stokes landed = r.rotation() * from;
    lands.check(all_finite(landed) && safe_norm(landed - to) <= landing_tolerance(from, r.axis), [&] {
      return fmt::format("from {}, to {} -> axis {}, theta {:.17g} lands at {}, {:.3g} away (tolerance {:.3g})",
                         v17(from), v17(to), v17(r.axis), r.theta, v17(landed), safe_norm(landed - to),
                         landing_tolerance(from, r.axis));
    });
  }
}

// The hybrid's whole rotation step on a device (docs/design.md §3.3-3.4): estimate the
// input from a measured output through the (here exact) calibrated device, take the
// rotation step to the target as the held later stages see it, drive stage 0 and apply
// (strategies/rotation_step.hpp): the output lands on the target. Tolerance: that of the
// rotation step plus the drive equations' conditioning (as in the test above) for the
// stage's voltages, plus the rounding of the later stages' rotation, applied twice.
TEST(NumericProperties, HybridRotationStepThroughTheDeviceLands) {
  Draw draw(0xC2);
  Failures lands("estimate -> rotation step -> drive -> apply lands on the target");
  Failures limits("the rotation step's voltages stay within v_limit when the stage can");
  for (int i = 0; i < kCases; ++i) {
    const Device dev = draw.device();
    const Voltages x = dev.saturate(draw.raw_voltages(dev));  // the voltages the reading was taken with
    Stokes s_in, target;
    draw.pair(s_in, target);
    const Stokes meas = dev.apply(x, s_in);
    const Stokes s_hat = dev.invert(x, meas).normalized();
    const Stokes aim = dev.rotation(x, 1, dev.stages()).conjugate() * target;
    const EquatorialRotation r = equatorial_rotation(s_hat, aim);
    const Voltages v = rotation_step(dev, x, s_hat, target);
    const Stokes out = dev.apply(v, s_hat);
    const StageParams& p = dev.stage(0);
    const double dv = 4.0 * kEps * (std::abs(v[0]) + std::abs(v[1]) + std::abs(p.va_bias) + std::abs(p.vc_bias));
    const double tol = landing_tolerance(s_hat, r.axis) +
                       2.0 * kPi * dv * (1.0 / std::abs(p.v_pi) + 1.0 / (2.0 * std::abs(p.v0))) +
                       64.0 * kEps * dev.stages();
    lands.check(v.finite() && safe_norm(out - target) <= tol, [&] {
      return fmt::format("{}, x {}, s_in {}, target {} -> v {} -> {}, {:.3g} away (tolerance {:.3g})", device17(dev),
                         volts17(x), v17(s_in), v17(target), volts17(v), v17(out), safe_norm(out - target), tol);
    });
    // The stage needs at most hypot(2 v0, v_pi) / 2 from its bias (theta <= pi); when
    // that fits within ±v_limit the voltages the step asks for are receivable.
    const double half = 0.5 * std::hypot(2.0 * p.v0, p.v_pi);
    if (std::max(std::abs(p.va_bias), std::abs(p.vc_bias)) + half * (1.0 + 1e-12) <= dev.v_limit())
      limits.check(std::abs(v[0]) <= dev.v_limit() && std::abs(v[1]) <= dev.v_limit(), [&] {
        return fmt::format("{}, s_in {}, target {} -> v {}", device17(dev), v17(s_hat), v17(target), volts17(v));
      });
  }
}

// normalize_sop (docs/design.md §1): a reading names a direction unless it is non-finite
// or its norm is <= 1e-300; then it is scaled to a unit vector. Checked on readings of
// every magnitude from subnormal to 1e300. Expected to fail while it computes the norm
// as sqrt(s.s): readings of norm below ~1.5e-154 (squares underflow) are rejected or,
// between ~1e-162 and 1e-154, "normalized" to a non-unit vector; readings above ~1.3e154
// (squares overflow) are rejected.
TEST(NumericProperties, NormalizeSopAcceptsEveryDirectionAndReturnsUnitVectors) {
  Draw draw(0xC3);
  Failures fail("normalize_sop accepts a reading iff finite with norm > 1e-300, and returns a unit vector");
  const Stokes fallback(1, 0, 0);
  for (int i = 0; i < kCases; ++i) {
    Stokes s = draw.sop();
    switch (draw.below(4)) {
      case 0:
        break;  // unit
      case 1:
        s *= std::pow(10.0, 600.0 * draw.uni() - 300.0);  // 1e-300 .. 1e300
        break;
      case 2:
        s *= std::pow(10.0, -170.0 + 30.0 * draw.uni());  // around the underflow band
        break;
      default:
        s *= draw.sign() * std::abs(draw.tiny());
    }
    Stokes out;
    const bool ok = normalize_sop(s, fallback, out);
    const double n = safe_norm(s);
    const bool should = std::isfinite(n) && n > 1e-300;
    fail.check(ok == should && (!ok || is_unit(out, 1e-15)) && (ok || out == fallback), [&] {
      return fmt::format("reading {} (norm {:.17g}) -> {} {} (|out| - 1 = {:.3g})", v17(s), n,
                         ok ? "accepted" : "rejected", v17(out), safe_norm(out) - 1.0);
    });
  }
}

// ---------------------------------------------------------------------------
// (d) Every registered strategy through a port whose readings are degenerate on purpose.

namespace {

// A port that returns random and degenerate readings: exactly at the target, antipodal,
// at and near the poles, mirrored, nearly equal, scaled by 1e-250 .. 1e200, subnormal,
// zero, NaN, inf; targets switch often among the equatorial states, the poles and random
// SOPs; the true input SOP (for oracles) is degenerate too. It checks every voltage it is
// given: the right count, finite, and within the bounds the strategy documents:
//   - rotation steps (hybrid, oracle): stage 0 within hypot(2 v0, v_pi)/2 of its biases
//     (so within ±v_limit whenever the stage can reach every rotation inside it), later
//     stages held exactly at the voltages of the last reading, and the step lands on the
//     target through them (like the tests above);
//   - the hybrid switches to a rotation step exactly when the measured chord > eps;
//   - probes of sgd-type updates within dd (or SPSA's c) of the update's applied voltages,
//     and nlopt within ±v_limit (its documented bounds).
// Gradient steps (sgd, spsa, the hybrid's stabilizer) may leave ±v_limit: the driver clamps
// (docs/design.md §2 "Saturation", §4), so only finiteness is asserted for them.
// After the last period it counts calls and throws after 10^5 (a strategy that loops on
// a finished port would hang).
class ChaosPort final : public Port {
 public:
  struct Limits {
    bool nlopt = false;      // every voltage within ±v_limit
    double probe = -1.0;     // probes within this of the applied voltages (< 0: unchecked)
    bool oracle = false;     // rotation steps are computed from the true input, not the reading
    double eps = -1.0;       // hybrid: a rotation step iff the measured chord > eps (< 0: unchecked)
    bool predicted = false;  // rotation steps aim at a prediction (predictive): finiteness only
  };
  ChaosPort(std::uint64_t seed, long periods, Device dev, Voltages initial, Limits lim, Failures& fail,
            Failures& landing, std::string who)
      : draw_(seed),
        periods_(periods),
        dev_(std::move(dev)),
        v0_(initial),
        lim_(lim),
        fail_(fail),
        landing_(landing),
        who_(std::move(who)) {
    r_.applied = v0_;
    r_.sop = dev_.apply(v0_, s_in_);
    base_ = r_;
  }

  const Reading& measure(const Voltages& v, Phase phase) override {
    if (done()) {
      if (++after_done > 100000) throw std::runtime_error("a strategy keeps measuring after the trial's end");
      return r_;
    }
    ++measured;
    check(v, phase);
    r_.applied = dev_.saturate(v);
    next_state();
    r_.period = measured;
    // An update starts from a reading taken after a non-probe period, or from a probe
    // whose reading shows a new target (the update ends there, docs/design.md §3.6).
    decision_next_ = phase != Phase::probe || r_.target != base_.target;
    if (decision_next_) base_ = r_;
    return r_;
  }
  bool done() const override { return measured >= periods_; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override { return {&s_in_, &dev_, &s_in_}; }
  void oracle_hold_path(std::span<Stokes> nodes) override { std::fill(nodes.begin(), nodes.end(), s_in_); }

  long measured = 0;
  long after_done = 0;

 private:
  std::string context(const Voltages& v, Phase phase) const {
    return fmt::format(
        "{}: period {} ({}), {}; emitted {}; last reading {} with target {} taken with {} (true input {}; update "
        "started from {})",
        who_, measured, phase_name(phase), device17(dev_), volts17(v), v17(r_.sop), v17(r_.target), volts17(r_.applied),
        v17(s_in_), volts17(base_.applied));
  }

  void check(const Voltages& v, Phase phase) {
    const double lim = dev_.v_limit();
    bool ok = v.count == v0_.count && v.finite();
    if (ok && lim_.nlopt)
      for (int i = 0; i < v.count; ++i) ok = ok && std::abs(v[i]) <= lim;
    if (ok && lim_.probe >= 0.0 && phase == Phase::probe)
      for (int i = 0; i < v.count; ++i)
        ok = ok && std::abs(v[i] - base_.applied[i]) <= lim_.probe * (1.0 + 1e-12) + 4.0 * kEps * std::abs(v[i]);
    Stokes meas;
    const bool valid = normalize_sop(r_.sop, r_.target, meas);
    if (ok && lim_.eps >= 0.0 && valid && decision_next_ && measured > 1) {
      // The hybrid's switch: a rotation step exactly when the measured chord exceeds eps.
      const bool rotate = chord_error(meas, r_.target) > lim_.eps;
      ok = ok && (phase == Phase::rotation) == rotate;
    }
    if (ok && phase == Phase::rotation && !lim_.predicted) {
      // Stage 0 within its reach of the biases, the others held, and it lands.
      const StageParams& p = dev_.stage(0);
      const double reach = 0.5 * std::hypot(2.0 * p.v0, p.v_pi) * (1.0 + 1e-12);
      ok = ok && std::abs(v[0] - p.va_bias) <= reach + 4.0 * kEps * std::abs(p.va_bias) &&
           std::abs(v[1] - p.vc_bias) <= reach + 4.0 * kEps * std::abs(p.vc_bias);
      for (int i = 2; i < v.count; ++i) ok = ok && v[i] == r_.applied[i];
      Stokes from = s_in_;
      bool known = true;
      if (!lim_.oracle) {
        if (valid) from = dev_.invert(r_.applied, meas).normalized();
        known = valid;
      } else {
        known = normalize_sop(s_in_, r_.target, from);
      }
      if (ok && known) {
        // Stage 0 carries `from` onto the target as the held later stages see it.
        const Stokes aim = dev_.rotation(v, 1, dev_.stages()).conjugate() * r_.target;
        const Stokes out = dev_.rotation(v, 0, 1) * from;
        // The conditioning of the rotation step's own problem: its axis is forced (the only
        // equatorial axis perpendicular to aim - from), so the tolerance of (c) with the
        // distance of `from` from that axis, plus the drive equations' voltage rounding.
        const Eigen::Vector3d axis = equatorial_rotation(from, aim).axis;
        const double tol = landing_tolerance(from, axis) +
                           2.0 * kPi * 4.0 * kEps * (std::abs(v[0]) + std::abs(v[1]) + 2e4) *
                               (1.0 / std::abs(dev_.stage(0).v_pi) + 1.0 / (2.0 * std::abs(dev_.stage(0).v0)));
        landing_.check(safe_norm(out - aim) <= tol, [&] {
          return context(v, phase) +
                 fmt::format(" -> lands {:.3g} from the target (tolerance {:.3g})", safe_norm(out - aim), tol);
        });
      }
    }
    fail_.check(ok, [&] { return context(v, phase); });
  }

  Stokes reading_for(const Stokes& s_out, const Stokes& target) {
    Stokes s;
    switch (draw_.below(16)) {
      case 0:
        s = target;  // exactly at the target
        break;
      case 1:
        s = -target;  // antipodal
        break;
      case 2:
        s = Stokes(0, 0, draw_.sign());  // a pole
        break;
      case 3:
        s = draw_.near(target);
        break;
      case 4:
        s = draw_.near(-target);
        break;
      case 5:
        s = Stokes(target.x(), target.y(), -target.z());  // mirror of the target
        break;
      case 6:
        s = draw_.sop();
        break;
      case 7:
        s = draw_.sop() * std::pow(10.0, -250.0 + 450.0 * draw_.uni());  // any scale
        break;
      case 8: {  // missing readings
        const double nan = std::numeric_limits<double>::quiet_NaN(), inf = HUGE_VAL;
        const Stokes bad[] = {Stokes(nan, nan, nan), Stokes(0, 0, 0),          Stokes(inf, 0, 0),
                              Stokes(1e-320, 0, 0),  Stokes(0.2, 0.3, nan),    Stokes(-inf, inf, 0),
                              Stokes(-0.0, 0, -0.0), Stokes(5e-324, 0, 5e-324)};
        s = bad[draw_.below(8)];
        break;
      }
      default:
        s = s_out;  // the honest reading of the device
    }
    return s;
  }

  void next_state() {
    if (draw_.below(7) == 0) {  // switch the target often
      switch (draw_.below(4)) {
        case 0: {
          const Stokes axes[] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
          r_.target = axes[draw_.below(4)];
          break;
        }
        case 1:
          r_.target = Stokes(0, 0, draw_.sign());
          break;
        default:
          r_.target = draw_.sop();
      }
    }
    if (draw_.below(5) == 0) {  // the true input moves, sometimes to a degenerate state
      s_in_ = draw_.below(50) == 0 ? Stokes(std::numeric_limits<double>::quiet_NaN(), 0, 0) : draw_.sop();
    }
    Stokes s_in_unit = s_in_;
    if (!normalize_sop(s_in_, r_.target, s_in_unit)) s_in_unit = r_.target;
    r_.sop = reading_for(dev_.apply(r_.applied, s_in_unit), r_.target);
  }

  Draw draw_;
  long periods_;
  Device dev_;
  Voltages v0_;
  Limits lim_;
  Failures& fail_;
  Failures& landing_;
  std::string who_;
  Reading r_;     // the last reading returned
  Reading base_;  // the reading the current update started from
  bool decision_next_ = false;
  Stokes s_in_{0, 0, 1};
};

struct StrategyCase {
  const char* name;
  const char* params;
};

// Devices for the port: the reference, two stages, the validation floor, odd biases.
Device port_device(int which, Voltages& initial) {
  switch (which % 5) {
    case 0:
      initial = Voltages::zeros(1);
      return Device({StageParams{}}, 70.0);
    case 1:
      initial = Voltages::zeros(2);
      initial[0] = 70.0, initial[3] = -70.0;  // exactly at the limit
      return Device({StageParams{}, StageParams{9.0, -11.0, 0.2, -0.3}}, 70.0);
    case 2:
      initial = Voltages::zeros(1);
      return Device({StageParams{1e-3, -1e-3, 0.0, -0.0}}, 70.0);  // the validation floor
    case 3:
      initial = Voltages::zeros(3);
      return Device({StageParams{-1e4, 1e4, 1e4, -1e4}, StageParams{}, StageParams{-1e-3, 1e4, 0.5, 0.5}}, 1e4);
    default:
      initial = Voltages::zeros(4);
      for (int i = 0; i < 8; ++i) initial[i] = (i % 2 ? -1.0 : 1.0) * 1e-3;
      return Device(std::vector<StageParams>(4, StageParams{}), 1e-3);  // a tiny driver range
  }
}

double option(const char* params, const char* key, double fallback) {
  const Tree t = parse_yaml(params, "test");
  const Tree* v = t.find(key);
  return v ? std::strtod(v->text().c_str(), nullptr) : fallback;  // strtod: subnormals too
}

void run_strategy_cases(const std::vector<StrategyCase>& cases, long total_periods, std::uint64_t seed) {
  const long per_run = 2000;
  const long runs = total_periods / per_run;
  Failures fail("strategy emits finite voltages within its documented bounds and returns at the trial's end");
  Failures landing("a rotation step (hybrid: from the estimated input; oracle: from the true one) lands on the target");
  for (long run = 0; run < runs; ++run) {
    const StrategyCase& c = cases[static_cast<std::size_t>(run) % cases.size()];
    Voltages initial;
    const int which = static_cast<int>((run / static_cast<long>(cases.size())) % 5);
    Device dev = port_device(which, initial);
    const std::string name = c.name;
    ChaosPort::Limits lim;
    lim.nlopt = name == "nlopt";
    lim.oracle = name == "oracle" || name == "zoh";
    lim.predicted = name == "predictive";
    const std::string params = c.params;
    const bool spsa = name == "spsa" || params.find("stabilizer: spsa") != std::string::npos;
    if (name == "hybrid" || name == "sgd" || name == "spsa") {
      // SPSA's c_k = c / (k+1)^gamma <= c; SGD's probes are x ± dd.
      lim.probe = spsa ? option(c.params, name == "spsa" ? "c" : "spsa_c", 0.2) : option(c.params, "dd", 0.2);
    }
    if (name == "hybrid") lim.eps = option(c.params, "eps", 0.1);
    const std::uint64_t port_seed = seed * 1000003u + static_cast<std::uint64_t>(run);
    const std::string who = fmt::format("{} {} (port seed {}, device {})", c.name, c.params, port_seed, which);
    ChaosPort port(port_seed, per_run, dev, initial, lim, fail, landing, who);
    const Built<Strategy> b = registry().strategies.build(c.name, parse_yaml(c.params, "test"), Where{"test", "s"});
    try {
      b.make(TrialContext{dev.stages(), TrialClock{}, RandomStream(StreamKey{port_seed, 0, 0, Purpose::strategy})})
          ->run(port);
      fail.check(port.done() && port.measured == per_run,
                 [&] { return fmt::format("{}: returned after {} of {} periods", who, port.measured, per_run); });
    } catch (const std::exception& e) {
      fail.check(false, [&] { return fmt::format("{}: threw '{}' at period {}", who, e.what(), port.measured); });
    }
  }
}

}  // namespace

// Every registered strategy appears in one of the tests below.
TEST(NumericProperties, EveryRegisteredStrategyIsCovered) {
  for (const auto& [name, plugin] : registry().strategies.all())
    EXPECT_TRUE(name == "hybrid" || name == "sgd" || name == "spsa" || name == "nlopt" || name == "oracle" ||
                name == "hold" || name == "predictive" || name == "zoh")
        << "strategy '" << name << "' has no degenerate-reading property test";
}

TEST(NumericProperties, HybridActionsAreFiniteOnDegenerateReadings) {
  run_strategy_cases({{"hybrid", "{}"},
                      {"hybrid", "{eps: 0}"},
                      {"hybrid", "{eps: 2}"},
                      {"hybrid", "{eps: 0.5, m: 3}"},
                      {"hybrid", "{differences: forward}"},
                      {"hybrid", "{step: constant, rate: 1e12}"},
                      {"hybrid", "{momentum: 0.999}"},
                      {"hybrid", "{gradient: oracle}"},
                      {"hybrid", "{gain: 1e12, offset: 1e12}"},
                      {"hybrid", "{gain: -1e12, offset: 0}"},
                      {"hybrid", "{dd: 1e-300}"},
                      {"hybrid", "{dd: 5e-324}"},
                      {"hybrid", "{dd: 1e4}"},
                      {"hybrid", "{stabilizer: spsa}"},
                      {"hybrid", "{stabilizer: spsa, spsa_gains: decaying, spsa_A: 0, spsa_gamma: 2}"},
                      {"hybrid", "{stabilizer: spsa, spsa_gains: constant, spsa_a: 1e12, spsa_c: 5e-324}"},
                      {"hybrid", "{stabilizer: none}"}},
                     kCases, 1);
}

TEST(NumericProperties, SgdActionsAreFiniteOnDegenerateReadings) {
  run_strategy_cases({{"sgd", "{}"},
                      {"sgd", "{start: random}"},
                      {"sgd", "{start: random, start_range: 1e4}"},
                      {"sgd", "{differences: forward, m: 4}"},
                      {"sgd", "{momentum: 0.999, step: constant, rate: 1e12}"},
                      {"sgd", "{gradient: oracle}"},
                      {"sgd", "{gain: 1e12, offset: 1e12}"},
                      {"sgd", "{dd: 1e-300}"},
                      {"sgd", "{dd: 1e4}"},
                      {"spsa", "{}"},
                      {"spsa", "{start: random}"},
                      {"spsa", "{gains: decaying, A: 0, alpha: 2, gamma: 2}"},
                      {"spsa", "{gains: constant, a: 1e12, c: 5e-324}"},
                      {"spsa", "{gains: constant, a: 5e-324, c: 1e4}"},
                      {"spsa", "{gain: 1e12, offset: -1e12}"}},
                     kCases, 2);
}

// The predictive tracker's voltages aim at its prediction, so only their count and
// finiteness are checked; its filter sees the same degenerate readings, with extreme
// models.
TEST(NumericProperties, PredictiveActionsAreFiniteOnDegenerateReadings) {
  run_strategy_cases({{"predictive", "{}"},
                      {"predictive", "{latency: 3}"},
                      {"predictive", "{tau: 1e-6}"},
                      {"predictive", "{gate: 1e-300}"},
                      {"predictive", "{gate: 1e12, reacquire: 1}"},
                      {"predictive", "{rate_prior: 1e12, rate_noise: 1e12}"},
                      {"predictive", "{noise_deg: 1e-300, sop_noise: 1e12}"},
                      {"predictive", "{noise_deg: 1e12, rate_noise: 0}"}},
                     kCases, 5);
}

TEST(NumericProperties, OracleAndHoldActionsAreFiniteOnDegenerateStates) {
  run_strategy_cases({{"oracle", "{}"}, {"hold", "{}"}, {"zoh", "{}"}}, kCases, 3);
}

// NLopt evaluations cost about four hybrid periods (each run re-enters the C core): 10^6
// periods took ~1.9 s on the shared machine, so this property uses 5·10^5 periods, spread
// over every algorithm.
TEST(NumericProperties, NloptActionsAreFiniteAndWithinBoundsOnDegenerateReadings) {
  run_strategy_cases({{"nlopt", "{}"},
                      {"nlopt", "{algorithm: LN_BOBYQA}"},
                      {"nlopt", "{algorithm: LN_NELDERMEAD, unwrap: false}"},
                      {"nlopt", "{algorithm: LN_SBPLX, step: 1e4}"},
                      {"nlopt", "{algorithm: LN_PRAXIS, restart_above: 0}"},
                      {"nlopt", "{algorithm: GN_DIRECT, box: principal}"},
                      {"nlopt", "{algorithm: GN_DIRECT_L, budget: 1}"},
                      {"nlopt", "{algorithm: GN_DIRECT_L_RAND, restart_every: 3}"},
                      {"nlopt", "{algorithm: GN_CRS2_LM, box: principal}"},
                      {"nlopt", "{algorithm: GN_ISRES}"},
                      {"nlopt", "{algorithm: GN_ESCH, xtol: 1e4}"},
                      {"nlopt", "{xtol: 5e-324, step: 5e-324}"}},
                     500000, 4);
}

// Device parameters at and near zero through the calibration: the estimated parameter is
// true + error_mean + error_sd·N(0,1) (docs/design.md §2) and the configuration accepts any
// error_mean, so error_mean: 10.5 makes the estimated v_pi exactly 0 (-10.5 + 10.5) and
// -9.5 the estimated v0; 10.499999999999 leaves v_pi ~ -1e-12, tiny but non-zero. Either the
// configuration refuses such a calibration (InputError), or every strategy still emits
// finite voltages (§3.7: "every degenerate input gives a defined, finite action").
// Expected to fail for the exact zeros while the hybrid's rotation step divides by the
// estimated v_pi / v0 with no finiteness guard: the run aborts with a StrategyError.
TEST(NumericProperties, CalibrationThatZeroesAnEstimatedParameterIsRefusedOrHarmless) {
  for (const char* cal : {"{error_mean: 10.5, error_sd: 0}", "{error_mean: -9.5, error_sd: 0}",
                          "{error_mean: 10.499999999999, error_sd: 0}", "{error_mean: 9.5, error_sd: 3}"}) {
    for (const char* strategy :
         {"{strategy: hybrid}", "{strategy: hybrid, stabilizer: none}", "{strategy: hybrid, gradient: oracle}",
          "{strategy: sgd}", "{strategy: spsa}", "{strategy: nlopt}", "{strategy: oracle}"}) {
      const std::string text = fmt::format(
          "experiment: cal\nseed: 1\ntrials: 4\nperiods: 200\nscenario:\n  drift: {{plant: paper_arcs}}\n"
          "  targets: {{plant: switching}}\n  polarimeter: {{noise_deg: 0.25}}\n  calibration: {}\n"
          "strategies:\n  - {}\n",
          cal, strategy);
      ExperimentConfig cfg;
      try {
        cfg = parse_experiment(text, "cal.yaml", registry());
      } catch (const InputError&) {
        continue;  // refused before anything runs: fine
      }
      for (std::int64_t t = 0; t < cfg.trials; ++t) {
        try {
          const TrialResult r = run_trial(cfg, TrialKey{0, 0, t});
          EXPECT_TRUE(std::isfinite(r.metrics[Metric::chord_mean])) << cal << " " << strategy << " trial " << t;
        } catch (const std::exception& e) {
          const StageParams est = calibrated_stages(cfg, TrialKey{0, 0, t})[0];
          ADD_FAILURE() << "calibration " << cal << ", " << strategy << ", trial " << t << " (estimated "
                        << stage17(est) << "): " << e.what();
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------
// (e) The polarimeter: every reading is a unit vector.

namespace {
double noise_sigma(Draw& draw, double top_exponent) {
  switch (draw.below(8)) {
    case 0:
      return 0.0;
    case 1:
      return 5e-324;
    case 2:
      return 1e-300;
    case 3:
      return 0.25 * kPi / 180.0;
    case 4:
      return draw.below(2) ? kPi : 2.0 * kPi;
    default:
      return std::pow(10.0, -20.0 + (top_exponent + 20.0) * draw.uni());
  }
}
}  // namespace

// Noise up to 1e100 rad (a whole number of turns means nothing physically, but the
// model must still return a point of the sphere).
TEST(NumericProperties, PolarimeterReadingsAreUnit) {
  Draw draw(0xE1);
  Failures fail("|polarimeter reading| = 1");
  RandomStream rng(StreamKey{7, 0, 0, Purpose::polarimeter});
  for (int i = 0; i < kCases; ++i) {
    const double sigma = noise_sigma(draw, 100.0);
    const Polarimeter pol(PolarimeterOptions{sigma});
    const Stokes s = draw.sop();
    const Stokes m = pol.read(s, rng);
    fail.check(is_unit(m, 1e-12),
               [&] { return fmt::format("noise {:.17g} rad, true SOP {} -> reading {}", sigma, v17(s), v17(m)); });
  }
}

// Any noise the configuration accepts (finite, >= 0: docs/configuration.md "noise: >= 0"). Expected to
// fail while the tangent vector's length is computed as sqrt(n.n): for noise above ~1e153
// rad it overflows to inf and the reading is NaN.
TEST(NumericProperties, PolarimeterReadingsAreUnitForAnyAcceptedNoise) {
  Draw draw(0xE2);
  Failures fail("|polarimeter reading| = 1 for any finite noise");
  RandomStream rng(StreamKey{8, 0, 0, Purpose::polarimeter});
  for (int i = 0; i < kCases; ++i) {
    // Up to the accepted maximum, pi rad (the draw reaches 1e308; validate() refuses more).
    const double sigma = std::min(noise_sigma(draw, 308.0), std::numbers::pi);
    const Polarimeter pol(PolarimeterOptions{sigma});
    ASSERT_TRUE(pol.options().validate().empty());
    const Stokes s = draw.sop();
    const Stokes m = pol.read(s, rng);
    fail.check(is_unit(m, 1e-12),
               [&] { return fmt::format("noise {:.17g} rad, true SOP {} -> reading {}", sigma, v17(s), v17(m)); });
  }
}
