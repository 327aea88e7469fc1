// Helpers of the plant tests: the built-in registry, a trial context for a plant on
// the drift stream of a fixed seed, a plant built from YAML parameters, and a
// reported per-trial property.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "app/registrations.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"

namespace poltrack::test {

inline const Registry& builtin_registry() {
  static const Registry r = make_registry();
  return r;
}

inline TrialContext drift_context(std::uint64_t seed, std::uint32_t trial, std::int64_t periods, double period_s = 1e-6,
                                  Stokes start = Stokes(0, 0, 1)) {
  TrialContext ctx;
  ctx.clock = TrialClock{period_s, periods};
  ctx.rng = RandomStream(StreamKey{seed, 0, trial, Purpose::drift});
  ctx.start_sop = start;
  return ctx;
}

inline std::unique_ptr<Drift> make_drift(const std::string& name, const std::string& params, const TrialContext& ctx) {
  return builtin_registry().drifts.build(name, parse_yaml(params, "test"), Where{"test", "drift"}).make(ctx);
}

// The plant's property `name` after its report(); a test failure (and NaN) if it has none.
template <class Plant>
double property(const Plant& plant, const std::string& name) {
  TrialProperties p;
  plant.report(p);
  for (const auto& [n, v] : p.values())
    if (n == name) return v;
  ADD_FAILURE() << "no property " << name;
  return std::nan("");
}

}  // namespace poltrack::test
