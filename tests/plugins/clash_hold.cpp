// A test plugin that registers a strategy under a built-in name (`hold`): loading it
// must be refused with the name and both sources (tests/test_plugins.cpp).
#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

struct NoOptions {};

class Idle final : public Strategy {
 public:
  void run(Port& port) override {
    const Voltages v = port.initial_voltages();
    while (!port.done()) port.measure(v, Phase::hold);
  }
};

}  // namespace

void register_clash_hold(Registry& r) {
  r.strategies.add(
      make_plugin<Strategy>("hold", "a second 'hold'", Schema<NoOptions>{},
                            [](const NoOptions&, const TrialContext&) { return std::make_unique<Idle>(); }));
}

}  // namespace poltrack
