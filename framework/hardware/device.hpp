// The LiNbO3 polarization controller (docs/design.md §2): stages of linear retarders
// in series, each driven by two electrode voltages (Va, Vc) with Vb grounded.
//
// A stage rotates the Stokes vector by |Gamma| about Gamma/|Gamma|, with the
// retardation vector on the equator and linear in the voltages:
//   Gamma1 = pi (D - C) / Vpi,   Gamma2 = pi (C + D) / (2 V0),   Gamma3 = 0,
//   C = Va - Va_bias,  D = Vc - Vc_bias.
// Its inverse are the drive equations for a waveplate of retardation 2 pi delta
// whose eigenmode has Stokes azimuth alpha:
//   Va = 2 V0 delta sin(alpha) - Vpi delta cos(alpha) + Va_bias
//   Vc = 2 V0 delta sin(alpha) + Vpi delta cos(alpha) + Vc_bias
// A Device is a value: a strategy's calibrated view, or the true device of a trial
// (device_model.hpp, whose biases may drift). Reading it is thread-safe.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "framework/core/fields.hpp"
#include "framework/core/range.hpp"
#include "framework/core/rotation.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

// Parameters of one stage, all in volts.
struct StageParams {
  double v_pi = -10.5;    // voltage for a 180 degree TE/TM phase shift
  double v0 = 9.5;        // voltage converting all power TE -> TM
  double va_bias = -0.5;  // bias of electrode A
  double vc_bias = 0.5;   // bias of electrode C

  static constexpr std::array<Field<StageParams, double>, 4> fields() {
    return {{{"v_pi", "V", "half-wave voltage", &StageParams::v_pi,
              "voltage for a 180 degree TE/TM phase shift (non-zero)"},
             {"v0", "V", "TE-TM voltage", &StageParams::v0, "voltage converting all power TE -> TM (non-zero)"},
             {"va_bias", "V", "bias of electrode A", &StageParams::va_bias, "bias of electrode A"},
             {"vc_bias", "V", "bias of electrode C", &StageParams::vc_bias, "bias of electrode C"}}};
  }
  // As options of a stage (`schema_of<StageParams>()`, config/schema.hpp): each field,
  // within the drivers' range (v_limit <= 10 kV): no device needs more.
  template <class S>
  static void describe(S& s) {
    for (const auto& f : fields())
      s.number(std::string(f.name), f.member, std::string(f.unit), std::string(f.doc), between(-kMaxVolts, kMaxVolts));
  }
  // Empty when usable; otherwise what is wrong.
  std::string validate() const;
};

inline constexpr int kMaxStages = 4;

// The electrode voltages of all stages, (Va_k, Vc_k) for k = 0..stages-1, in V.
// Fixed capacity so a control loop never allocates.
struct Voltages {
  std::array<double, 2 * kMaxStages> v{};
  int count = 0;  // number of voltages, 2 per stage

  static Voltages zeros(int stages) {
    Voltages out;
    out.count = 2 * stages;
    return out;
  }
  int stages() const { return count / 2; }
  double& operator[](int i) { return v[static_cast<std::size_t>(i)]; }
  double operator[](int i) const { return v[static_cast<std::size_t>(i)]; }
  double va(int stage) const { return (*this)[2 * stage]; }
  double vc(int stage) const { return (*this)[2 * stage + 1]; }
  bool finite() const {
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(v[static_cast<std::size_t>(i)])) return false;
    return true;
  }
};

class Device {
 public:
  Device() = default;
  // v_limit: electrodes saturate at +-v_limit volts (the driver's range).
  Device(std::vector<StageParams> stages, double v_limit);

  int stages() const { return static_cast<int>(stages_.size()); }
  const StageParams& stage(int k) const { return stages_[static_cast<std::size_t>(k)].p; }
  double v_limit() const { return v_limit_; }
  // Replaces the parameters of stage k (a fit's trial point).
  void set_stage(int k, const StageParams& p) { stages_[static_cast<std::size_t>(k)] = Stage(p); }
  // Moves the biases of stage k by (dva, dvc) V: the DC drift of a true device.
  void shift_biases(int k, double dva, double dvc) {
    StageParams& p = stages_[static_cast<std::size_t>(k)].p;
    p.va_bias += dva;
    p.vc_bias += dvc;
  }

  // Retardation vector of stage k for voltages (va, vc), in rad: the gains pi/Vpi and
  // pi/(2 V0) are kept with the stage, so a period multiplies where it divided.
  Eigen::Vector3d retardation(int k, double va, double vc) const {
    const Stage& s = stages_[static_cast<std::size_t>(k)];
    const double c = va - s.p.va_bias;
    const double d = vc - s.p.vc_bias;
    return {s.g1 * (d - c), s.g2 * (c + d), 0.0};
  }
  // The rotation of the whole device, R_N ... R_1. Inline (every closed-loop period
  // and every oracle-gradient evaluation runs it); the first stage's rotation is
  // taken as it is rather than multiplied onto the identity (the same numbers).
  Eigen::Quaterniond rotation(const Voltages& v) const {
    if (stages_.empty()) return Eigen::Quaterniond::Identity();
    Eigen::Quaterniond q = rotation_from_vector(retardation(0, v.va(0), v.vc(0)));
    for (int k = 1; k < stages(); ++k) q = rotation_from_vector(retardation(k, v.va(k), v.vc(k))) * q;
    return q;
  }
  // The rotation of stages first..last-1 alone, R_{last-1} ... R_first (identity if
  // the range is empty): what the stages after a driven one do to its output.
  Eigen::Quaterniond rotation(const Voltages& v, int first, int last) const {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (int k = first; k < last; ++k) q = rotation_from_vector(retardation(k, v.va(k), v.vc(k))) * q;
    return q;
  }
  // s_out = R(v) s_in.
  Stokes apply(const Voltages& v, const Stokes& s_in) const { return rotation(v) * s_in; }
  // The central-difference settings of x's first n voltages (n <= 2 * kMaxStages):
  // out[2i] = apply(x + dd e_i, s_in), out[2i+1] = apply(x - dd e_i, s_in), the same
  // numbers — evaluated stage by stage over all 2n settings, so that their independent
  // chains of square roots, sines and divisions overlap (the oracle gradient).
  static constexpr int kMaxSettings = 4 * kMaxStages;
  void apply_central(const Voltages& x, double dd, int n, const Stokes& s_in, Stokes* out) const;
  // s_in = R(v)^-1 s_out: the state estimator of docs/design.md §3.
  Stokes invert(const Voltages& v, const Stokes& s_out) const { return rotation(v).conjugate() * s_out; }

  // Drive equations of stage k: the voltages that make it a waveplate of
  // retardation 2 pi delta (delta in waves) with Stokes azimuth alpha (rad).
  void drive(int k, double alpha, double delta, Voltages& v) const;
  // The same for a rotation of theta rad about the unit equatorial axis e
  // (alpha = atan2(e2, e1), delta = theta / 2 pi), without the trigonometry.
  void drive_rotation(int k, const Eigen::Vector3d& e, double theta, Voltages& v) const;

  // Clamps every voltage to [-v_limit, v_limit], as the driver does.
  Voltages saturate(const Voltages& v) const;

  // The setting of stage k with the same rotation and the least retardation
  // (|Gamma| <= pi): Gamma shortened by a multiple of 2 pi along its own axis, the
  // equivalent setting a strategy moves to when its voltages near the limits.
  void shortest_equivalent(int k, Voltages& v) const;
  // Whether going from `before` to `after` is a jump to an equivalent setting: some
  // stage's retardation moved by more than pi rad while its rotation moved by less
  // than kJumpRotation rad (a 2 pi reset, made while the SOP keeps drifting).
  // Inline: every period asks, and the answer is nearly always settled by the first test.
  bool equivalent_jump(const Voltages& before, const Voltages& after) const {
    const int n = std::min({before.stages(), after.stages(), stages()});
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d a = retardation(k, before.va(k), before.vc(k));
      const Eigen::Vector3d b = retardation(k, after.va(k), after.vc(k));
      if ((b - a).squaredNorm() > std::numbers::pi * std::numbers::pi && rotations_close(a, b)) [[unlikely]]
        return true;
    }
    return false;
  }
  static constexpr double kJumpRotation = 0.5;

 private:
  // Whether the rotations by a and by b are less than kJumpRotation apart.
  static bool rotations_close(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  void apply_central_one_stage(const Voltages& x, double dd, const Stokes& s_in, Stokes* out) const;

  struct Stage {
    Stage() : Stage(StageParams{}) {}
    explicit Stage(const StageParams& params)
        : p(params), g1(std::numbers::pi / params.v_pi), g2(std::numbers::pi / (2.0 * params.v0)) {}
    StageParams p;
    double g1, g2;  // rad/V: Gamma1 = g1 (D - C), Gamma2 = g2 (C + D)
  };
  std::vector<Stage> stages_{Stage{}};
  double v_limit_ = 70.0;
};

}  // namespace poltrack
