// The environment port: the only way a strategy touches the world (docs/design.md §4).
//
// Each call to measure() is exactly one loop period T: the voltages are applied
// and held, the plant advances by T, the target schedule and drift move, the
// polarimeter is read, and the error of the *true* output is recorded before the
// strategy sees the reading. A simulated environment and a hardware backend (DAC
// + polarimeter) implement the same interface.
//
// Honesty: oracle() hands out the true input SOP and true device. Calling it marks
// the trial as oracle-informed, and that mark is written into every output.
//
// Not thread-safe: one port per trial, driven by one strategy.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "framework/core/stokes.hpp"
#include "framework/hardware/device.hpp"

namespace poltrack {

// What set the voltages held during a period.
enum class Phase : std::uint8_t { hold = 0, rotation, sgd, probe, calibration };
inline constexpr int kPhaseCount = 5;
std::string_view phase_name(Phase p);

struct Reading {
  Stokes sop{0.0, 0.0, 1.0};     // the polarimeter's reading (noisy; may be non-finite)
  bool valid = true;             // false when the light was lost: sop is then zero
  Stokes target{1.0, 0.0, 0.0};  // the target SOP in force at this period
  Voltages applied;              // the voltages the device received (the DAC's output)
  std::int64_t period = 0;       // 1-based index of the period just measured
};

// True quantities, for oracle strategies and oracle gradients only.
struct OracleView {
  const Stokes* s_in = nullptr;    // the controller's true input SOP now
  const Device* device = nullptr;  // the true device
  // The true input SOP at the instant the newest reading describes: s_in with no
  // polarimeter latency, L periods before it with latency L.
  const Stokes* s_in_read = nullptr;
};

class Port {
 public:
  virtual ~Port() = default;

  // One period with `v` applied. After the last period of the trial, calls do
  // nothing and return the last reading, so a strategy that is mid-sequence
  // simply finishes; it should check done() at the top of its loop.
  virtual const Reading& measure(const Voltages& v, Phase phase) = 0;
  virtual bool done() const = 0;

  // The voltages on the electrodes before the first period.
  virtual const Voltages& initial_voltages() const = 0;
  // The stages the strategy drives: the first n in the light's path. The others
  // hold their initial voltages whatever the strategy emits for them.
  virtual int driven_stages() const { return initial_voltages().stages(); }
  // The device as the strategy's calibration knows it (estimated parameters).
  virtual const Device& calibrated_device() const = 0;
  // True state; marks the trial as oracle-informed.
  virtual OracleView oracle() = 0;
  // The true input SOP of the next period, the one the next measure() acts in (a drift
  // does not depend on the control, so it is known ahead); marks the trial as
  // oracle-informed. A port that cannot look ahead throws StrategyError.
  virtual Stokes oracle_lookahead();
  // The true input SOP through the next period's hold (docs/design.md §4), at the
  // nodes.size() >= 2 equally spaced instants from its start to its end, the last being
  // oracle_lookahead()'s; marks the trial as oracle-informed. A port that cannot look
  // ahead throws StrategyError.
  virtual void oracle_hold_path(std::span<Stokes> nodes);
};

}  // namespace poltrack
