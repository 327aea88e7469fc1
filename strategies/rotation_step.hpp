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

}  // namespace poltrack
