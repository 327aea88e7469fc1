#include "bench/fused_reference_loop.hpp"

#include "framework/core/fast_sincos.hpp"
#include "framework/stats/histogram.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace poltrack::fused {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kVLimit = 70.0;                                                       // V, driver saturation
constexpr double kEps = 0.1, kDd = 0.2, kGain = 10.0, kOffset = 0.1;                   // the paper's hybrid
constexpr double kResetAt = 0.9;                                                       // of the limit
constexpr double kJumpRotation = 0.5;                                                  // rad
constexpr double kDriftSpeed = 6283.185307179586;                                      // rad/s (2 pi/200 per 5 us)
constexpr double kPeriodS = 1e-6;                                                      // s
constexpr std::int64_t kDriftEvery = 5, kTargetEvery = 20;                             // periods
constexpr double kCalMean = -0.05, kCalSd = 0.1;                                       // V
constexpr std::uint32_t kDrift = 1, kPolarimeter = 2, kTargets = 3, kCalibration = 6;  // stream purposes
constexpr double kNoise = 0.25 * kPi / 180.0;  // rad per axis, the honest variant's polarimeter

std::uint32_t point_of(Variant v) { return v == Variant::honest ? 1 : 0; }
const Vec3 kStates[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};

// The rotation by |g| about the equatorial g = (g1, g2, 0) (series near zero).
[[gnu::always_inline]] inline Quat rotation_of(double g1, double g2) {
  const double angle = std::sqrt(g1 * g1 + g2 * g2);
  double s, c;
  fast_sincos(0.5 * angle, s, c);
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : s / angle;
  return {c, k * g1, k * g2, 0.0};
}

// q v q*: v + 2w (u x v) + u x (2 u x v), u the vector part.
[[gnu::always_inline]] inline Vec3 rotate(double w, const Vec3& u, const Vec3& v) {
  const Vec3 t = 2.0 * u.cross(v);
  return v + w * t + u.cross(t);
}

// The stage's rotation for (va, vc): Gamma = (pi (D - C)/Vpi, pi (C + D)/(2 V0), 0).
template <class Stage>
[[gnu::always_inline]] inline Quat stage_rotation(const Stage& p, double va, double vc) {
  const double c = va - p.va_bias, d = vc - p.vc_bias;
  return rotation_of(p.g1 * (d - c), p.g2 * (c + d));
}

// The setting of the same rotation with the least retardation: (C, D) scaled by
// (|Gamma| - 2 pi m) / |Gamma|.
template <class Stage>
void shorten(const Stage& p, double& va, double& vc) {
  const double c = va - p.va_bias, d = vc - p.vc_bias;
  const double g = std::sqrt(p.g1 * (d - c) * (p.g1 * (d - c)) + p.g2 * (c + d) * (p.g2 * (c + d)));
  if (!(g > kPi) || !std::isfinite(g)) return;
  const double f = (g - 2.0 * kPi * std::round(g / (2.0 * kPi))) / g;
  va = p.va_bias + f * c;
  vc = p.vc_bias + f * d;
}

// Whether (va, vc) -> (na, nc) jumped to an equivalent setting: the retardation moved
// by more than pi while the rotation moved by less than kJumpRotation.
template <class Stage>
bool jumped(const Stage& p, double va, double vc, double na, double nc) {
  const double c0 = va - p.va_bias, d0 = vc - p.vc_bias, c1 = na - p.va_bias, d1 = nc - p.vc_bias;
  const double a1 = p.g1 * (d0 - c0), a2 = p.g2 * (c0 + d0), b1 = p.g1 * (d1 - c1), b2 = p.g2 * (c1 + d1);
  if (!((b1 - a1) * (b1 - a1) + (b2 - a2) * (b2 - a2) > kPi * kPi)) return false;
  const Quat qa = rotation_of(a1, a2), qb = rotation_of(b1, b2);
  const double dot = std::abs(qa.w * qb.w + qa.x * qb.x + qa.y * qb.y);
  return 2.0 * std::acos(std::min(dot, 1.0)) < kJumpRotation;
}

// The angle between unit vectors from their chord (series where short).
double angle_between(const Vec3& a, const Vec3& b) {
  const double c = (a - b).norm();
  if (c < 0.05) {
    const double c2 = c * c;
    return c * (1.0 + c2 * (1.0 / 24.0 + c2 * (3.0 / 640.0)));
  }
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The rotation step of docs/design.md §3: equatorial axis e and angle theta >= 0 carrying
// `from` onto `to`, with the defined answers of the degenerate cases.
struct Equatorial {
  Vec3 e;
  double theta;
};
Equatorial equatorial_rotation(const Vec3& from, const Vec3& to) {
  const Vec3 d = to - from;
  Vec3 e(d.y(), -d.x(), 0.0);
  double n = e.norm();
  if (!(n > 1e-290)) {
    e = Vec3(-from.y(), from.x(), 0.0);
    n = e.norm();
    if (!(n > 1e-290)) e = Vec3(1, 0, 0), n = 1.0;
  }
  e /= n;
  const double c = 0.5 * (e.dot(from) + e.dot(to));
  const Vec3 p1 = from - c * e, p2 = to - c * e;
  double theta = std::atan2(e.dot(p1.cross(p2)), p1.dot(p2));
  if (theta < 0.0) theta = -theta, e = -e;
  return {e, theta};
}

// Fine log histogram bin of a chord: 0 below 2^-30, then 64 per octave up to 2 — the
// framework's table lookup (no logarithm), the fastest way we know.
int fine_bin(double x) { return LogHistogram<64>::bin(x); }

// The p-quantile of a fine histogram, interpolated geometrically within its bin.
double quantile(const std::array<std::int64_t, kFineBins>& h, double p) {
  std::int64_t n = 0;
  for (auto c : h) n += c;
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double rank = p * static_cast<double>(n - 1);
  std::int64_t before = 0;
  for (int b = 0; b < kFineBins; ++b) {
    const std::int64_t c = h[static_cast<std::size_t>(b)];
    if (c == 0) continue;
    if (rank < static_cast<double>(before + c)) {
      const double f = (rank - static_cast<double>(before) + 0.5) / static_cast<double>(c);
      const double lo = b == 0 ? 0.0 : std::exp2(-30.0 + (b - 1) / 64.0), hi = std::exp2(-30.0 + b / 64.0);
      return b == 0 ? lo + f * (hi - lo) : lo * std::pow(hi / lo, f);
    }
    before += c;
  }
  return 2.0;
}

std::array<std::int64_t, kCoarseBins> coarsen(const std::array<std::int64_t, kFineBins>& f) {
  std::array<std::int64_t, kCoarseBins> out{};
  out[0] = f[0];
  for (int b = 1; b < kFineBins; ++b) out[static_cast<std::size_t>(1 + (b - 1) / 4)] += f[static_cast<std::size_t>(b)];
  return out;
}

// Recovery-time bin: one per period below 64, then 16 per octave with integer edges.
int recovery_bin(std::int64_t n) {
  if (n < 64) return n < 0 ? 0 : static_cast<int>(n);
  static const auto edges = [] {
    std::array<std::int64_t, kRecoveryBins> e{};
    for (int b = 0; b < 64; ++b) e[static_cast<std::size_t>(b)] = b;
    for (int b = 64; b < kRecoveryBins - 1; ++b)
      e[static_cast<std::size_t>(b)] = static_cast<std::int64_t>(std::ceil(std::exp2(6.0 + (b - 64) / 16.0)));
    e[kRecoveryBins - 1] = (std::int64_t{1} << 40) + 1;
    return e;
  }();
  int b = 64;
  while (b + 1 < kRecoveryBins - 1 && edges[static_cast<std::size_t>(b + 1)] <= n) ++b;
  return b;
}

}  // namespace

Stream::Stream(std::uint64_t seed, std::uint32_t trial, std::uint32_t purpose, std::uint32_t point)
    : key_{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}},
      trial_(trial),
      word3_(purpose << 24 | point) {}

std::uint32_t Stream::u32() {
  if (used_ == 4) {
    const r123::Philox4x32::ctr_type ctr = {
        {static_cast<std::uint32_t>(counter_), static_cast<std::uint32_t>(counter_ >> 32), trial_, word3_}};
    block_ = r123::Philox4x32()(ctr, key_);
    ++counter_;
    used_ = 0;
  }
  return block_[used_++];
}

double Stream::uniform() {
  const std::uint64_t a = u32(), b = u32();
  return (static_cast<double>((a << 21) ^ (b >> 11)) + 0.5) * 0x1.0p-53;
}

double Stream::normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(uniform()));
  const double phi = 2.0 * kPi * uniform();
  spare_ = r * std::sin(phi);
  have_spare_ = true;
  return r * std::cos(phi);
}

std::uint32_t Stream::below(std::uint32_t n) {
  const std::uint32_t limit = static_cast<std::uint32_t>(-n) % n;
  for (;;) {
    const std::uint64_t m = static_cast<std::uint64_t>(u32()) * n;
    if (static_cast<std::uint32_t>(m) >= limit) return static_cast<std::uint32_t>(m >> 32);
  }
}

ReferenceLoop::ReferenceLoop(std::uint64_t seed, std::uint32_t trial, bool record, Variant variant)
    : record_(record),
      variant_(variant),
      polarimeter_rng_(seed, trial, kPolarimeter, point_of(variant)),
      drift_rng_(seed, trial, kDrift, point_of(variant)),
      target_rng_(seed, trial, kTargets, point_of(variant)),
      drift_step_(kDriftSpeed * static_cast<double>(kDriftEvery) * kPeriodS) {
  Stream cal(seed, trial, kCalibration, point_of(variant));
  est_ = true_;
  for (double* x : {&est_.v_pi, &est_.v0, &est_.va_bias, &est_.vc_bias}) *x += kCalMean + kCalSd * cal.normal();
  for (Stage* p : {&true_, &est_}) p->g1 = kPi / p->v_pi, p->g2 = kPi / (2.0 * p->v0);
}

void ReferenceLoop::run(std::int64_t n) {
  const bool honest = variant_ == Variant::honest;
  if (record_)
    honest ? run_periods<true, true>(n) : run_periods<true, false>(n);
  else
    honest ? run_periods<false, true>(n) : run_periods<false, false>(n);
}

// A new arc toward a point uniform on the sphere; one shorter than a step is drawn again.
void ReferenceLoop::new_arc() {
  for (int tries = 0;; ++tries) {
    const double z = 2.0 * drift_rng_.uniform() - 1.0;
    const double phi = 2.0 * kPi * drift_rng_.uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Equatorial arc = equatorial_rotation(s_in_, Vec3(r * std::cos(phi), r * std::sin(phi), z));
    arc_left_ = static_cast<std::int64_t>(std::min(std::floor(arc.theta / drift_step_), 1e15));
    if (arc_left_ > 0 || tries >= 1000) {
      arc_left_ = std::max<std::int64_t>(arc_left_, 1);
      {
        const Vec3 g = drift_step_ * arc.e;
        turn_ = rotation_of(g.x(), g.y());
      }
      return;
    }
  }
}

void ReferenceLoop::observe(Recovery& r, std::int64_t period, double chord) {
  if (r.since < 0 || r.done || !(chord < r.threshold)) return;
  const std::int64_t t = period - r.since;
  r.sum += static_cast<double>(t);
  r.max = std::max(r.max, static_cast<double>(t));
  ++r.count;
  ++r.hist[static_cast<std::size_t>(recovery_bin(t))];
  r.done = true;
}

void ReferenceLoop::close(Recovery& r) {
  if (r.since >= 0 && !r.done) {
    ++r.never;
    ++r.hist[kRecoveryBins - 1];
  }
  r.since = -1;
}

// The polarimeter's reading of s: moved |n| rad along the great circle toward a tangent
// Gaussian n of kNoise rad per axis (the framework's Polarimeter::read).
Vec3 noisy_reading(const Vec3& s, Stream& rng) {
  const Vec3 a = std::abs(s.x()) < 0.6 ? Vec3::UnitX() : std::abs(s.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ();
  const Vec3 u = s.cross(a).normalized();
  const Vec3 w = s.cross(u);
  const double gu = rng.normal();
  const double gw = rng.normal();
  const Vec3 n = kNoise * (gu * u + gw * w);
  const double len = n.norm();
  return len != 0.0 ? Vec3(std::cos(len) * s + (std::sin(len) / len) * n) : s;
}

// Rotation step: estimate s_in through the calibrated stage, rotate it onto the target.
void ReferenceLoop::rotation_step(double va, double vc, const Vec3& meas) {
  const Quat e = stage_rotation(est_, va, vc);
  const Vec3 s_hat = rotate(e.w, Vec3(-e.x, -e.y, -e.z), meas).normalized();
  const Equatorial rot = equatorial_rotation(s_hat, target_);
  const double delta = rot.theta / (2.0 * kPi);
  const double s = 2.0 * est_.v0 * delta * rot.e.y(), c = est_.v_pi * delta * rot.e.x();
  const double na = s - c + est_.va_bias, nc = s + c + est_.vc_bias;
  const bool ok = std::isfinite(na) && std::isfinite(nc);
  va_next_ = ok ? na : va;
  vc_next_ = ok ? nc : vc;
  phase_ = 1;
}

// The SGD step from the costs at (va +- dd, vc), (va, vc +- dd): x <- x - (10 err + 0.1)
// grad J, then, near the driver's limits, the equivalent setting of least retardation on
// the calibrated stage (the framework's reset_at 0.9).
void ReferenceLoop::sgd_step(double va, double vc, double err, const double cost[4]) {
  const double ga = (cost[0] - cost[1]) / (2.0 * kDd);
  const double gc = (cost[2] - cost[3]) / (2.0 * kDd);
  const double step = kGain * err + kOffset;
  double na = va - step * ga, nc = vc - step * gc;
  if (std::abs(na) > kResetAt * kVLimit || std::abs(nc) > kResetAt * kVLimit) shorten(est_, na, nc);
  const bool ok = std::isfinite(na) && std::isfinite(nc);
  va_next_ = ok ? na : va;
  vc_next_ = ok ? nc : vc;
  phase_ = 2;
}

// The framework's hybrid with the measured gradient, one period at a time: a base
// reading either takes a rotation step or starts four probe periods (va +- dd, vc +- dd
// about the base voltages), whose measured chords give the central differences; a
// probe that reads a new target ends the update and is the next base reading.
void ReferenceLoop::honest_step(double va, double vc, bool moved, const Vec3& reading) {
  const Vec3 meas = reading.normalized();
  if (probe_ >= 0 && moved) probe_ = -1;  // interrupted: this reading is the base
  if (probe_ >= 0) {
    costs_[probe_] = (meas - base_target_).norm();
    if (++probe_ < 4) {
      const double a[4] = {base_va_ + kDd, base_va_ - kDd, base_va_, base_va_};
      const double c[4] = {base_vc_, base_vc_, base_vc_ + kDd, base_vc_ - kDd};
      va_next_ = a[probe_], vc_next_ = c[probe_], phase_ = 3;
      return;
    }
    probe_ = -1;
    return sgd_step(base_va_, base_vc_, base_err_, costs_);
  }
  const double err = (meas - target_).norm();
  if (err > kEps) return rotation_step(va, vc, meas);
  base_va_ = va, base_vc_ = vc, base_err_ = err, base_target_ = target_;
  probe_ = 0;
  va_next_ = va + kDd, vc_next_ = vc, phase_ = 3;
}

template <bool kRecord, bool kHonest>
void ReferenceLoop::run_periods(std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t k = ++period_;
    // The driver holds the controller's voltages, saturated.
    const double va = std::clamp(va_next_, -kVLimit, kVLimit);
    const double vc = std::clamp(vc_next_, -kVLimit, kVLimit);
    if constexpr (kRecord) {
      clipped_ += std::abs(va_next_) > kVLimit || std::abs(vc_next_) > kVLimit;
      jumps_ += jumped(true_, va_held_, vc_held_, va, vc);
      va_held_ = va, vc_held_ = vc;
    }
    // Targets: one of four states at period 1 and every 20 after.
    bool moved = false;
    if ((k - 1) % kTargetEvery == 0) {
      const int j = static_cast<int>(target_rng_.below(4));
      moved = target_index_ < 0 || j != target_index_;
      target_index_ = j;
      target_ = kStates[j];
    }
    // Drift: one step along the current arc every 5 periods from period 1.
    if ((k - 1) % kDriftEvery == 0) {
      if (arc_left_ == 0) new_arc();
      const Vec3 next = rotate(turn_.w, Vec3(turn_.x, turn_.y, turn_.z), s_in_).normalized();
      if constexpr (kRecord) {
        const double move = angle_between(s_in_, next);
        speed_sum_ += move;
        speed_squares_ += move * move;
        speed_max_ = std::max(speed_max_, move);
      }
      s_in_ = next;
      --arc_left_;
    }
    // The true stage; the polarimeter reads it without noise.
    const Quat q = stage_rotation(true_, va, vc);
    const Vec3 s_out = rotate(q.w, Vec3(q.x, q.y, q.z), s_in_);
    const double chord = (s_out - target_).norm();

    // The true error, before the controller acts.
    if constexpr (kRecord) {
      const int bin = fine_bin(chord);
      const double h = 0.5 * chord;
      const double angle = 2.0 * std::asin(h >= 1.0 ? 1.0 : h);
      auto add = [&](Errors& e) {
        ++e.hist[static_cast<std::size_t>(bin)];
        e.sum += chord;
        e.angle_sum += angle;
        e.min = std::min(e.min, chord);
        e.max = std::max(e.max, chord);
        ++e.n;
      };
      add(all_);
      if (moved) {
        ++changes_;
        for (Recovery* r : {&rec_0p1_, &rec_0p01_}) {
          close(*r);
          r->since = k;
          r->done = false;
        }
      } else {
        add(track_);
      }
      observe(rec_0p1_, k, chord);
      observe(rec_0p01_, k, chord);
      const double kept = (2.0 - chord) * (2.0 + chord) / 4.0;
      penalty_sum_ += kept > 1e-16 ? -10.0 * std::log10(kept) : 160.0;
      if (chord > 0.1) ++above_0p1_;
      ++phase_count_[phase_];
      v_min_ = std::min({v_min_, va, vc});
      v_max_ = std::max({v_max_, va, vc});
    } else {
      all_.sum += chord;
      ++all_.n;
    }

    if constexpr (kHonest) {
      honest_step(va, vc, moved, noisy_reading(s_out, polarimeter_rng_));
      continue;
    }
    // The controller: the paper's hybrid with the oracle gradient.
    const double norm = s_out.norm();
    if (!(norm > 1e-300) || !std::isfinite(norm)) {  // no reading: hold
      va_next_ = va, vc_next_ = vc, phase_ = 0;
      continue;
    }
    const Vec3 meas = s_out / norm;
    const double err = (meas - target_).norm();
    if (err > kEps) {
      rotation_step(va, vc, meas);
    } else {
      // SGD on J = |R(x) s_in - t| with the true stage and input, central differences:
      // the four settings evaluated in lockstep, so their chains overlap.
      const double a[4] = {va + kDd, va - kDd, va, va}, c[4] = {vc, vc, vc + kDd, vc - kDd};
      double g1[4], g2[4], angle[4], sn[4], cs[4], cost[4];
      for (int j = 0; j < 4; ++j) {
        const double cc = a[j] - true_.va_bias, dd = c[j] - true_.vc_bias;
        g1[j] = true_.g1 * (dd - cc), g2[j] = true_.g2 * (cc + dd);
        angle[j] = std::sqrt(g1[j] * g1[j] + g2[j] * g2[j]);
      }
      for (int j = 0; j < 4; ++j) fast_sincos(0.5 * angle[j], sn[j], cs[j]);
      for (int j = 0; j < 4; ++j) {
        const double kk = angle[j] < 1e-4 ? 0.5 - angle[j] * angle[j] / 48.0 : sn[j] / angle[j];
        cost[j] = (rotate(cs[j], Vec3(kk * g1[j], kk * g2[j], 0.0), s_in_) - target_).norm();
      }
      sgd_step(va, vc, err, cost);
    }
  }
}

Stats ReferenceLoop::finish() {
  Stats s;
  const double n = static_cast<double>(all_.n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.chord_mean = all_.n > 0 ? all_.sum / n : nan;
  if (!record_) return s;
  auto describe = [](const Errors& e, double& mean, double& p50, double& p90, double& p99, double& max,
                     double& angle_mean) {
    const double m = static_cast<double>(e.n);
    if (e.n == 0) {
      mean = p50 = p90 = p99 = max = angle_mean = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    mean = e.sum / m;
    angle_mean = e.angle_sum / m;
    max = e.max;
    p50 = std::clamp(quantile(e.hist, 0.5), e.min, e.max);
    p90 = std::clamp(quantile(e.hist, 0.9), e.min, e.max);
    p99 = std::clamp(quantile(e.hist, 0.99), e.min, e.max);
  };
  describe(all_, s.chord_mean, s.chord_p50, s.chord_p90, s.chord_p99, s.chord_max, s.angle_mean);
  describe(track_, s.track_chord_mean, s.track_chord_p50, s.track_chord_p90, s.track_chord_p99, s.track_chord_max,
           s.track_angle_mean);
  s.penalty_db_mean = all_.n > 0 ? penalty_sum_ / n : nan;
  s.frac_chord_gt_0p1 = all_.n > 0 ? static_cast<double>(above_0p1_) / n : nan;
  s.target_changes = changes_;
  close(rec_0p1_);
  close(rec_0p01_);
  s.recover_0p1_mean = rec_0p1_.count > 0 ? rec_0p1_.sum / static_cast<double>(rec_0p1_.count) : nan;
  s.recover_0p1_max = rec_0p1_.count > 0 ? rec_0p1_.max : nan;
  s.recover_0p1_never = rec_0p1_.never;
  s.recover_0p01_mean = rec_0p01_.count > 0 ? rec_0p01_.sum / static_cast<double>(rec_0p01_.count) : nan;
  s.recover_0p01_max = rec_0p01_.count > 0 ? rec_0p01_.max : nan;
  s.recover_0p01_never = rec_0p01_.never;
  s.hold_periods = phase_count_[0];
  s.rotation_periods = phase_count_[1];
  s.sgd_periods = phase_count_[2];
  s.probe_periods = phase_count_[3];
  s.clipped_periods = clipped_;
  s.jump_periods = jumps_;
  s.mean_speed = all_.n > 0 ? speed_sum_ / n / kPeriodS : nan;
  s.rms_speed = all_.n > 0 ? std::sqrt(speed_squares_ / n) / kPeriodS : nan;
  s.max_speed = all_.n > 0 ? speed_max_ / kPeriodS : nan;
  s.v_min = all_.n > 0 ? v_min_ : nan;
  s.v_max = all_.n > 0 ? v_max_ : nan;
  s.chord_hist = coarsen(all_.hist);
  s.track_hist = coarsen(track_.hist);
  s.recover_0p1_hist = rec_0p1_.hist;
  s.recover_0p01_hist = rec_0p01_.hist;
  return s;
}

Stats run_trial(std::uint64_t seed, std::uint32_t trial, std::int64_t periods, Variant variant) {
  ReferenceLoop loop(seed, trial, true, variant);
  loop.run(periods);
  return loop.finish();
}

}  // namespace poltrack::fused
