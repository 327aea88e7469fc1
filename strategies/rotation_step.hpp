// The paper's rotation step on a device of any number of stages: the first stage
// turns the input SOP about an equatorial axis so that, after the later stages (held
// at their present voltages), it lands on the target. With one stage that is the
// rotation carrying s_in onto the target itself.
#pragma once

#include <cmath>

#include "framework/core/rotation.hpp"
#include "framework/hardware/device.hpp"

namespace poltrack {

// The voltages x with stage 0 set for input `s_in` (unit) and `target` on `device`;
// x itself when the device's parameters give no finite voltages (a stage estimated
// with v_pi or v0 at zero).
inline Voltages rotation_step(const Device& device, const Voltages& x, const Stokes& s_in, const Stokes& target) {
  const Stokes aim = device.stages() > 1 ? Stokes(device.rotation(x, 1, device.stages()).conjugate() * target) : target;
  const EquatorialRotation rot = equatorial_rotation(s_in, aim);
  Voltages v = x;
  device.drive_rotation(0, rot.axis, rot.theta, v);
  return std::isfinite(v[0]) && std::isfinite(v[1]) ? v : x;
}

// The same step, among its equivalent settings — the retardation theta + 2 pi m along
// the same axis, the same rotation — the one whose stage-0 voltages are nearest to
// `near`'s, stepping m towards 0 while that setting would leave the driver's range
// (m = 0, theta <= pi, is inside it for any usable stage). The other voltages are
// x's. x itself when no finite voltages exist.
inline Voltages nearest_rotation_step(const Device& device, const Voltages& near, const Stokes& s_in,
                                      const Stokes& target) {
  const Stokes aim =
      device.stages() > 1 ? Stokes(device.rotation(near, 1, device.stages()).conjugate() * target) : target;
  const EquatorialRotation rot = equatorial_rotation(s_in, aim);
  Voltages v = near;
  device.drive_rotation(0, rot.axis, rot.theta, v);
  if (!(std::isfinite(v[0]) && std::isfinite(v[1]))) return near;
  // One more wave of retardation along the axis moves the voltages by g.
  const StageParams& p = device.stage(0);
  const double ga = 2.0 * p.v0 * rot.axis.y() - p.v_pi * rot.axis.x();
  const double gc = 2.0 * p.v0 * rot.axis.y() + p.v_pi * rot.axis.x();
  const double g2 = ga * ga + gc * gc;
  if (!(g2 > 0.0) || !std::isfinite(g2)) return v;
  double m = std::round((ga * (near[0] - v[0]) + gc * (near[1] - v[1])) / g2);
  if (!std::isfinite(m)) m = 0.0;
  const double lim = device.v_limit();
  while (m != 0.0 && (std::abs(v[0] + m * ga) > lim || std::abs(v[1] + m * gc) > lim)) m -= m > 0.0 ? 1.0 : -1.0;
  v[0] += m * ga;
  v[1] += m * gc;
  return v;
}

}  // namespace poltrack
