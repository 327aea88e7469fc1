#include "framework/hardware/device.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "framework/core/rotation.hpp"

namespace poltrack {

std::string StageParams::validate() const {
  bool finite = true;
  visit_fields(*this, [&](const auto&, double x) { finite = finite && std::isfinite(x); });
  if (!finite) return "stage parameters must be finite";
  if (!(std::abs(v_pi) >= 1e-3 && std::abs(v_pi) <= 1e4)) return "|v_pi| must be between 1e-3 and 1e4 V";
  if (!(std::abs(v0) >= 1e-3 && std::abs(v0) <= 1e4)) return "|v0| must be between 1e-3 and 1e4 V";
  if (!(std::abs(va_bias) <= 1e4 && std::abs(vc_bias) <= 1e4)) return "biases must be within +-1e4 V";
  return {};
}

Device::Device(std::vector<StageParams> stages, double v_limit)
    : stages_(stages.begin(), stages.end()), v_limit_(v_limit) {}

// One stage and both its voltages: the settings in straight lines, every value in a
// register (the same operations as the general loop below, so the same numbers).
void Device::apply_central_one_stage(const Voltages& x, double dd, const Stokes& s_in, Stokes* out) const {
  const double va[4] = {x[0] + dd, x[0] - dd, x[0], x[0]};
  const double vc[4] = {x[1], x[1], x[1] + dd, x[1] - dd};
  Eigen::Vector3d g[4];
  double angle[4], sin_half[4], cos_half[4];
  for (int j = 0; j < 4; ++j) {
    g[j] = retardation(0, va[j], vc[j]);
    angle[j] = rotation_angle(g[j]);
  }
  for (int j = 0; j < 4; ++j) fast_sincos(0.5 * angle[j], sin_half[j], cos_half[j]);
  for (int j = 0; j < 4; ++j) out[j] = rotation_from_vector(g[j], angle[j], sin_half[j], cos_half[j]) * s_in;
}

void Device::apply_central(const Voltages& x, double dd, int n, const Stokes& s_in, Stokes* out) const {
  if (stages() == 1 && n == 2) return apply_central_one_stage(x, dd, s_in, out);
  const int m = 2 * n;
  std::array<Eigen::Quaterniond, kMaxSettings> q;
  for (int k = 0; k < stages(); ++k) {
    // Settings 4k .. 4k+3 move this stage's voltages: va + dd, va - dd, vc + dd, vc - dd;
    // every other setting has the stage at x.
    const int first = 4 * k, own = std::clamp(m - first, 0, 4);
    std::array<Eigen::Vector3d, 4> g;
    std::array<double, 4> angle, sin_half, cos_half;
    for (int j = 0; j < own; ++j) {
      const double va = j == 0 ? x.va(k) + dd : j == 1 ? x.va(k) - dd : x.va(k);
      const double vc = j == 2 ? x.vc(k) + dd : j == 3 ? x.vc(k) - dd : x.vc(k);
      g[j] = retardation(k, va, vc);
      angle[j] = rotation_angle(g[j]);
    }
    for (int j = 0; j < own; ++j) fast_sincos(0.5 * angle[j], sin_half[j], cos_half[j]);
    const Eigen::Quaterniond held =
        own < m ? rotation_from_vector(retardation(k, x.va(k), x.vc(k))) : Eigen::Quaterniond::Identity();
    for (int j = 0; j < m; ++j) {
      const int o = j - first;
      const Eigen::Quaterniond r =
          o >= 0 && o < own ? rotation_from_vector(g[o], angle[o], sin_half[o], cos_half[o]) : held;
      if (k == 0)
        q[j] = r;
      else
        q[j] = r * q[j];
    }
  }
  for (int j = 0; j < m; ++j) out[j] = stages_.empty() ? s_in : Stokes(q[j] * s_in);
}

void Device::drive(int k, double alpha, double delta, Voltages& v) const {
  const StageParams& p = stage(k);
  const double s = 2.0 * p.v0 * delta * std::sin(alpha);
  const double c = p.v_pi * delta * std::cos(alpha);
  v[2 * k] = s - c + p.va_bias;
  v[2 * k + 1] = s + c + p.vc_bias;
}

void Device::drive_rotation(int k, const Eigen::Vector3d& e, double theta, Voltages& v) const {
  const StageParams& p = stage(k);
  const double delta = theta / (2.0 * std::numbers::pi);
  const double s = 2.0 * p.v0 * delta * e.y();
  const double c = p.v_pi * delta * e.x();
  v[2 * k] = s - c + p.va_bias;
  v[2 * k + 1] = s + c + p.vc_bias;
}

Voltages Device::saturate(const Voltages& v) const {
  Voltages out = v;
  for (int i = 0; i < out.count; ++i) out[i] = std::clamp(out[i], -v_limit_, v_limit_);
  return out;
}

// Gamma is linear in (C, D) = (Va - Va_bias, Vc - Vc_bias), and a rotation by
// |Gamma| - 2 pi m about the same axis is the same rotation, so (C, D) scale by
// (|Gamma| - 2 pi m) / |Gamma|.
void Device::shortest_equivalent(int k, Voltages& v) const {
  const double g = retardation(k, v.va(k), v.vc(k)).norm();
  if (!(g > std::numbers::pi) || !std::isfinite(g)) return;  // a non-finite setting is left for the caller
  const double f = (g - 2.0 * std::numbers::pi * std::round(g / (2.0 * std::numbers::pi))) / g;
  const StageParams& p = stage(k);
  v[2 * k] = p.va_bias + f * (v[2 * k] - p.va_bias);
  v[2 * k + 1] = p.vc_bias + f * (v[2 * k + 1] - p.vc_bias);
}

bool Device::rotations_close(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double dot = std::abs(rotation_from_vector(a).dot(rotation_from_vector(b)));
  return 2.0 * std::acos(std::min(dot, 1.0)) < kJumpRotation;
}

}  // namespace poltrack
