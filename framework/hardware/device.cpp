#include "framework/hardware/device.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "framework/core/rotation.hpp"

namespace poltrack {

std::string StageParams::validate() const {
  for (double x : {v_pi, v0, va_bias, vc_bias})
    if (!std::isfinite(x)) return "stage parameters must be finite";
  if (!(std::abs(v_pi) >= 1e-3 && std::abs(v_pi) <= 1e4)) return "|v_pi| must be between 1e-3 and 1e4 V";
  if (!(std::abs(v0) >= 1e-3 && std::abs(v0) <= 1e4)) return "|v0| must be between 1e-3 and 1e4 V";
  if (!(std::abs(va_bias) <= 1e4 && std::abs(vc_bias) <= 1e4)) return "biases must be within +-1e4 V";
  return {};
}

bool Voltages::finite() const {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite((*this)[i])) return false;
  return true;
}

Device::Device(std::vector<StageParams> stages, double v_limit)
    : stages_(stages.begin(), stages.end()), v_limit_(v_limit) {}

void Device::apply_each(const Voltages* v, int n, const Stokes& s_in, Stokes* out) const {
  std::array<Eigen::Quaterniond, kMaxSettings> q;
  std::array<Eigen::Vector3d, kMaxSettings> g;
  std::array<double, kMaxSettings> angle, sin_half, cos_half;
  for (int k = 0; k < stages(); ++k) {
    for (int j = 0; j < n; ++j) {
      g[j] = retardation(k, v[j].va(k), v[j].vc(k));
      angle[j] = rotation_angle(g[j]);
    }
    for (int j = 0; j < n; ++j) fast_sincos(0.5 * angle[j], sin_half[j], cos_half[j]);
    for (int j = 0; j < n; ++j) {
      const Eigen::Quaterniond r = rotation_from_vector(g[j], angle[j], sin_half[j], cos_half[j]);
      q[j] = k == 0 ? r : r * q[j];
    }
  }
  for (int j = 0; j < n; ++j) out[j] = stages_.empty() ? s_in : Stokes(q[j] * s_in);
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

bool Device::equivalent_jump(const Voltages& before, const Voltages& after) const {
  const int n = std::min({before.stages(), after.stages(), stages()});
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d a = retardation(k, before.va(k), before.vc(k));
    const Eigen::Vector3d b = retardation(k, after.va(k), after.vc(k));
    if (!((b - a).squaredNorm() > std::numbers::pi * std::numbers::pi)) continue;
    const double dot = std::abs(rotation_from_vector(a).dot(rotation_from_vector(b)));
    if (2.0 * std::acos(std::min(dot, 1.0)) < kJumpRotation) return true;
  }
  return false;
}

}  // namespace poltrack
