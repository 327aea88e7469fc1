// `static`: the input SOP never moves. For acquisition tests and noise floors.
#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

struct StaticOptions {};

class StaticDrift final : public Drift {
 public:
  explicit StaticDrift(const TrialContext& ctx) : s_(ctx.start_sop) {}
  Stokes advance(std::int64_t) override { return s_; }

 private:
  Stokes s_;
};

}  // namespace

void register_static_drift(Registry& r) {
  r.drifts.add(make_plugin<Drift>(
      "static", "no drift: the input SOP stays at scenario.start_sop", Schema<StaticOptions>{},
      [](const StaticOptions&, const TrialContext& ctx) { return std::make_unique<StaticDrift>(ctx); }));
}

}  // namespace poltrack
