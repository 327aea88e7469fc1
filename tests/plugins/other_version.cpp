// A test plugin built as if for another poltrack version (tests/CMakeLists.txt sets
// POLTRACK_TEST_PLUGIN_VERSION for it): loading it must be refused, both versions
// named (tests/test_plugins.cpp).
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

void register_other_version(Registry& r) {
  r.strategies.add(
      make_plugin<Strategy>("other_version_idle", "holds the initial voltages", Schema<NoOptions>{},
                            [](const NoOptions&, const TrialContext&) { return std::make_unique<Idle>(); }));
}

}  // namespace poltrack
