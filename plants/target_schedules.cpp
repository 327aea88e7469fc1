// Target schedules: `fixed` (one target SOP), `switching` (a list of states, a new
// one every K periods from period 1, drawn at random with replacement or taken in
// order) and `random` (a new target uniform on the sphere every K periods).
#include "framework/config/registry.hpp"
#include "plants/uniform_sop.hpp"

namespace poltrack {
namespace {

struct FixedOptions {
  Stokes state{1.0, 0.0, 0.0};
};

class FixedTarget final : public TargetSchedule {
 public:
  explicit FixedTarget(const FixedOptions& o) : t_(o.state) {}
  Stokes advance(std::int64_t) override { return t_; }

 private:
  Stokes t_;
};

struct SwitchingOptions {
  std::vector<Stokes> states{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  std::int64_t every = 20;
  std::string order = "random";
};

class SwitchingTarget final : public TargetSchedule {
 public:
  SwitchingTarget(const SwitchingOptions& o, const TrialContext& ctx) : opt_(o), rng_(ctx.rng) {}
  Stokes advance(std::int64_t period) override {
    if ((period - 1) % opt_.every == 0) {
      const auto n = static_cast<std::uint32_t>(opt_.states.size());
      const std::uint32_t i = opt_.order == "random" ? rng_.below(n) : static_cast<std::uint32_t>(next_++ % n);
      t_ = opt_.states[i];
    }
    return t_;
  }

 private:
  SwitchingOptions opt_;
  RandomStream rng_;
  Stokes t_{1.0, 0.0, 0.0};
  std::uint64_t next_ = 0;
};

struct RandomTargetOptions {
  std::int64_t every = 20;
};

class RandomTarget final : public TargetSchedule {
 public:
  RandomTarget(const RandomTargetOptions& o, const TrialContext& ctx) : every_(o.every), rng_(ctx.rng) {}
  Stokes advance(std::int64_t period) override {
    if ((period - 1) % every_ == 0) t_ = uniform_sop(rng_);
    return t_;
  }

 private:
  std::int64_t every_;
  RandomStream rng_;
  Stokes t_{1.0, 0.0, 0.0};
};

}  // namespace

void register_target_schedules(Registry& r) {
  Schema<FixedOptions> f;
  f.sop("state", &FixedOptions::state, "the target SOP [s1, s2, s3]");
  r.targets.add(make_plugin<TargetSchedule>(
      "fixed", "one target SOP for the whole trial", f,
      [](const FixedOptions& o, const TrialContext&) { return std::make_unique<FixedTarget>(o); }));

  Schema<SwitchingOptions> s;
  s.sops("states", &SwitchingOptions::states, "the target SOPs to switch between")
      .integer("every", &SwitchingOptions::every, "periods", "periods between target draws (from period 1)",
               at_least(1))
      .choice("order", &SwitchingOptions::order, {"random", "sequence"},
              "random: uniform with replacement; sequence: in list order, cycling");
  r.targets.add(make_plugin<TargetSchedule>(
      "switching", "a new target every K periods, from a list of states", s,
      [](const SwitchingOptions& o, const TrialContext& ctx) { return std::make_unique<SwitchingTarget>(o, ctx); }));

  Schema<RandomTargetOptions> u;
  u.integer("every", &RandomTargetOptions::every, "periods", "periods between target draws (from period 1)",
            at_least(1));
  r.targets.add(make_plugin<TargetSchedule>(
      "random", "a new target uniform on the sphere every K periods", u,
      [](const RandomTargetOptions& o, const TrialContext& ctx) { return std::make_unique<RandomTarget>(o, ctx); }));
}

}  // namespace poltrack
