// `hold`: keeps the initial voltages for the whole trial — the uncontrolled reference.
#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

struct HoldOptions {};

class HoldStrategy final : public Strategy {
 public:
  void run(Port& port) override {
    const Voltages v = port.initial_voltages();
    while (!port.done()) port.measure(v, Phase::hold);
  }
};

}  // namespace

void register_hold(Registry& r) {
  r.strategies.add(
      make_plugin<Strategy>("hold", "keeps the initial voltages: the uncontrolled reference", Schema<HoldOptions>{},
                            [](const HoldOptions&, const TrialContext&) { return std::make_unique<HoldStrategy>(); }));
}

}  // namespace poltrack
