// Every documented option of every strategy and plant changes behaviour as documented
// (docs/design.md §3, §9, §10; docs/strategies-and-plants.md; `poltrack list`): each
// test asserts the documented relation — exact where the documentation states a
// formula (probe offsets, step sizes, schedules), a direction where it states one.
// Strategies are driven through a port that applies an exact device model to a fixed
// input SOP and records every period, or through run_trial on small experiments.
// Also: the polarimeter's noise model against its statistics, and the drive equations
// against the forward model.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/random.hpp"
#include "framework/core/rotation.hpp"
#include "framework/engine/runner.hpp"
#include "framework/hardware/device.hpp"
#include "framework/hardware/polarimeter.hpp"

using namespace poltrack;

namespace {

constexpr double kPi = std::numbers::pi;

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::string sop_text(const Stokes& s) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", s.x(), s.y(), s.z()); }
std::string volts_text(const Voltages& v) {
  std::string out = "[";
  for (int i = 0; i < v.count; ++i) out += (i ? ", " : "") + fmt::format("{:.17g}", v[i]);
  return out + "]";
}

// One period as the port saw it: the voltages the strategy emitted, the phase it
// named, and the reading it got back.
struct Call {
  Voltages v;
  Phase phase;
  Reading r;
};

// The world as an exact model: a fixed input SOP through a Device (the calibrated one
// is the true one), a target schedule and optionally a reading override (noise, or
// a scripted reading). Records every period.
class ModelPort final : public Port {
 public:
  ModelPort(long periods, Device dev, Stokes s_in, Voltages initial)
      : periods_(periods), dev_(std::move(dev)), s_in_(s_in), v0_(initial) {
    r_.applied = v0_;
    r_.sop = dev_.apply(v0_, s_in_);
  }
  std::function<Stokes(long)> target = [](long) { return Stokes(1, 0, 0); };
  std::function<Stokes(long, const Stokes&)> reading;  // (period, true output) -> reading

  const Reading& measure(const Voltages& v, Phase phase) override {
    if (done()) return r_;
    ++k_;
    r_.applied = dev_.saturate(v);
    r_.target = target(k_);
    const Stokes out = dev_.apply(r_.applied, s_in_);
    r_.sop = reading ? reading(k_, out) : out;
    r_.period = k_;
    calls.push_back({v, phase, r_});
    return r_;
  }
  bool done() const override { return k_ >= periods_; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override {
    oracle_called = true;
    return {&s_in_, &dev_, &s_in_};
  }
  void oracle_hold_path(std::span<Stokes> nodes) override {
    oracle_called = true;
    std::fill(nodes.begin(), nodes.end(), s_in_);
  }

  const Device& device() const { return dev_; }
  const Stokes& s_in() const { return s_in_; }
  std::vector<Call> calls;
  bool oracle_called = false;

 private:
  long periods_;
  long k_ = 0;
  Device dev_;
  Stokes s_in_;
  Voltages v0_;
  Reading r_;
};

std::unique_ptr<Strategy> make_strategy(const std::string& name, const std::string& params, int stages = 1,
                                        std::uint64_t seed = 9) {
  const Built<Strategy> b = registry().strategies.build(name, parse_yaml(params, "test"), Where{"test", "strategy"});
  return b.make(TrialContext{stages, TrialClock{}, RandomStream(StreamKey{seed, 0, 0, Purpose::strategy})});
}

bool built_oracle(const std::string& name, const std::string& params) {
  return registry().strategies.build(name, parse_yaml(params, "test"), Where{"test", "strategy"}).oracle;
}

// Measured chord of a reading, as the strategies compute it.
double measured(const Reading& r) {
  Stokes s;
  return normalize_sop(r.sop, r.target, s) ? chord_error(s, r.target) : -1.0;
}

// Runs `name` with `params` on a model port: reference device (stages copies), input
// SOP s_in, fixed target t, initial voltages zero unless given.
ModelPort run_model(const std::string& name, const std::string& params, long periods, int stages = 1,
                    Stokes s_in = Stokes(0, 0, 1), Voltages initial = Voltages{},
                    const std::function<void(ModelPort&)>& setup = {}) {
  if (initial.count == 0) initial = Voltages::zeros(stages);
  ModelPort port(periods, Device(std::vector<StageParams>(static_cast<std::size_t>(stages)), 70.0), s_in, initial);
  if (setup) setup(port);
  make_strategy(name, params, stages)->run(port);
  return port;
}

// A gradient update as the port saw it: the reading it started from, its probes, and
// the step's voltages (phase sgd).
struct Update {
  std::size_t base;                 // index of the reading the update started from
  std::vector<std::size_t> probes;  // indices of its probe periods
  std::size_t step;                 // index of the step period
};

// Every complete update in the calls: it starts from a non-probe period's reading (or a
// probe whose reading showed a new target, which ends the update it belongs to), then
// probes, then an sgd period.
std::vector<Update> updates_of(const std::vector<Call>& calls) {
  std::vector<Update> out;
  std::size_t i = 0;
  while (i + 1 < calls.size()) {
    Update u{i, {}, 0};
    std::size_t j = i + 1;
    bool interrupted = false;
    while (j < calls.size() && calls[j].phase == Phase::probe) {
      u.probes.push_back(j);
      if (calls[j].r.target != calls[i].r.target) {
        interrupted = true;
        break;
      }
      ++j;
    }
    if (!interrupted && j < calls.size() && calls[j].phase == Phase::sgd) {
      u.step = j;
      out.push_back(u);
    }
    i = j;
  }
  return out;
}

Voltages unit_offset(const Voltages& x, int i, double d) {
  Voltages v = x;
  v[i] = x[i] + d;
  return v;
}

void expect_voltages_eq(const Voltages& got, const Voltages& want, const std::string& what, double tol = 0.0) {
  ASSERT_EQ(got.count, want.count) << what;
  for (int i = 0; i < got.count; ++i)
    EXPECT_NEAR(got[i], want[i], tol * (1.0 + std::abs(want[i])))
        << what << ": voltage " << i << " got " << volts_text(got) << " want " << volts_text(want);
}

// SGD options as the checks need them.
struct SgdSpec {
  double dd = 0.2;
  int m = 1;
  bool central = true;
  bool constant = false;
  double gain = 10.0, offset = 0.1, rate = 0.5, momentum = 0.0;
};

// Checks every complete update of an SGD run against the documented update:
// probes x ± dd e_i (central: +,- per evaluation, m evaluations per voltage; forward:
// x + dd e_i, m per voltage), gradient (plus - minus)/(2 dd m) or (plus/m - err)/dd,
// step gain*err + offset (or rate), heavy-ball velocity v = momentum v + g reset at a
// new target, x <- x - step v. Returns the number of updates checked.
int check_sgd_updates(const std::vector<Call>& calls, const SgdSpec& s, const std::string& what) {
  const std::vector<Update> ups = updates_of(calls);
  Voltages velocity;
  Stokes last_target(HUGE_VAL, 0, 0);
  int checked = 0;
  for (const Update& u : ups) {
    const Reading& base = calls[u.base].r;
    const Voltages& x = base.applied;
    const int n = x.count;
    if (base.target != last_target) velocity = Voltages::zeros(x.stages());
    last_target = base.target;
    const double err = measured(base);
    const int per = (s.central ? 2 : 1) * s.m;
    EXPECT_EQ(u.probes.size(), static_cast<std::size_t>(per * n)) << what << " update at period " << base.period;
    if (u.probes.size() != static_cast<std::size_t>(per * n)) return checked;
    Voltages g = Voltages::zeros(x.stages());
    std::size_t p = 0;
    for (int i = 0; i < n; ++i) {
      double plus = 0.0, minus = 0.0;
      for (int j = 0; j < s.m; ++j) {
        const Call& cp = calls[u.probes[p++]];
        expect_voltages_eq(cp.v, unit_offset(x, i, s.dd), what + " +dd probe");
        plus += measured(cp.r);
        if (s.central) {
          const Call& cm = calls[u.probes[p++]];
          expect_voltages_eq(cm.v, unit_offset(x, i, -s.dd), what + " -dd probe");
          minus += measured(cm.r);
        }
      }
      g[i] = s.central ? (plus - minus) / (2.0 * s.dd * s.m) : (plus / s.m - err) / s.dd;
    }
    const double step = s.constant ? s.rate : s.gain * err + s.offset;
    Voltages next = x;
    for (int i = 0; i < n; ++i) {
      velocity[i] = s.momentum * velocity[i] + g[i];
      next[i] -= step * velocity[i];
    }
    expect_voltages_eq(calls[u.step].v, next, what + fmt::format(" step at period {}", calls[u.step].r.period), 1e-12);
    ++checked;
  }
  return checked;
}

int count_phase(const std::vector<Call>& calls, Phase p) {
  return static_cast<int>(std::count_if(calls.begin(), calls.end(), [&](const Call& c) { return c.phase == p; }));
}

// A small closed-loop experiment: reference scenario (paper_arcs, switching targets).
ExperimentConfig reference(const std::string& strategies, double noise_deg = 0.25, int trials = 4, int periods = 1000,
                           const std::string& extra_scenario = "") {
  return parse_experiment(fmt::format("experiment: opt\nseed: 11\ntrials: {}\nperiods: {}\n"
                                      "scenario:\n  drift: {{plant: paper_arcs}}\n  targets: {{plant: switching}}\n"
                                      "  polarimeter: {{noise_deg: {}}}\n{}"
                                      "strategies:\n{}",
                                      trials, periods, noise_deg, extra_scenario, strategies),
                          "opt.yaml", registry());
}

double metric_sum(const ExperimentConfig& cfg, int strategy, Metric m) {
  double sum = 0.0;
  for (std::int64_t t = 0; t < cfg.trials; ++t) sum += run_trial(cfg, TrialKey{0, strategy, t}).metrics[m];
  return sum;
}

}  // namespace

// ---------------------------------------------------------------------------
// Coverage: the options this file tests, against the registry.

TEST(OptionEffects, EveryDocumentedOptionHasATest) {
  const std::map<std::string, std::set<std::string>> covered{
      {"hybrid",
       {"eps", "stabilizer", "dd", "m", "differences", "step", "gain", "offset", "rate", "momentum", "gradient",
        "spsa_gains", "spsa_a", "spsa_c", "spsa_A", "spsa_alpha", "spsa_gamma",
        "reset_at"}},  // reset_at: test_device_model.cpp, for hybrid, sgd and spsa
      {"sgd",
       {"dd", "m", "differences", "step", "gain", "offset", "rate", "momentum", "gradient", "start", "start_range",
        "reset_at"}},
      {"spsa", {"gains", "a", "c", "A", "alpha", "gamma", "gain", "offset", "start", "start_range", "reset_at"}},
      {"nlopt", {"algorithm", "budget", "restart_every", "restart_above", "step", "xtol", "box", "unwrap"}},
      {"oracle", {"lookahead"}},  // test_predictive.cpp (OracleBounds)
      // test_predictive.cpp (PredictiveOptions)
      {"predictive",
       {"noise_deg", "sop_noise", "rate_noise", "rate_prior", "gate", "reacquire", "latency", "tau", "adapt", "memory",
        "aim", "latency_max", "identify_periods"}},
      {"hold", {}},
      {"zoh", {}},
      {"paper_arcs", {"speed", "every"}},
      {"random_walk", {"linewidth"}},                                   // test_drift_plants.cpp
      {"birefringence", {"rms_speed", "tau", "grid", "rtol", "atol"}},  // test_drift_plants.cpp
      {"static", {"sop"}},                                              // test_drift_plants.cpp
      {"random", {"every"}},
      {"waveplates", {"sections", "diffusion"}},  // test_drift_plants.cpp
      // test_transient_plants.cpp
      {"scrambler", {"rate", "ramp_to", "precession", "breakdown_chord", "breakdown_periods"}},
      {"replay", {"file", "time_scale", "offset", "loop", "start"}},  // drift and targets, test_replay.cpp
      {"lightning",
       {"linewidth", "envelope", "peak", "duration", "frequency", "arrivals", "first", "interval", "recovery_chord"}},
      {"fixed", {"state"}},
      {"switching", {"states", "every", "order"}}};
  auto check = [&](const auto& reg) {
    for (const auto& [name, plugin] : reg.all()) {
      const auto it = covered.find(name);
      ASSERT_NE(it, covered.end()) << reg.kind() << " '" << name << "' has no option-effect tests";
      for (const ParamInfo& p : plugin.params)
        EXPECT_TRUE(it->second.count(p.name)) << reg.kind() << " '" << name << "' option '" << p.name << "' untested";
    }
  };
  check(registry().strategies);
  check(registry().drifts);
  check(registry().targets);
}

// ---------------------------------------------------------------------------
// hybrid: eps and stabilizer.

// A rotation step exactly when the measured chord of the reading it acts on exceeds
// eps (docs/design.md §3.2): checked at every decision of noisy runs for several eps.
TEST(OptionEffects, HybridEpsIsTheRotationThreshold) {
  for (double eps : {0.0, 0.02, 0.1, 0.5}) {
    RandomStream noise(StreamKey{5, 0, 0, Purpose::polarimeter});
    const Polarimeter pol(PolarimeterOptions{0.05});
    const ModelPort port =
        run_model("hybrid", fmt::format("{{eps: {}}}", eps), 1500, 1, Stokes(0, 0, 1), {}, [&](ModelPort& p) {
          p.target = [](long k) { return (k / 40) % 2 ? Stokes(0, 1, 0) : Stokes(1, 0, 0); };
          p.reading = [&](long, const Stokes& s) { return pol.read(s, noise); };
        });
    int rotations = 0, decisions = 0;
    for (std::size_t i = 0; i + 1 < port.calls.size(); ++i) {
      const Call& c = port.calls[i];
      const Call& next = port.calls[i + 1];
      const bool interrupted = c.phase == Phase::probe && i > 0 && c.r.target != port.calls[i - 1].r.target;
      if (c.phase == Phase::probe && !interrupted) continue;  // mid-update: no decision
      ++decisions;
      const bool rotate = measured(c.r) > eps;
      rotations += rotate;
      EXPECT_EQ(next.phase == Phase::rotation, rotate)
          << "eps " << eps << " period " << next.r.period << " chord " << measured(c.r);
    }
    EXPECT_GT(decisions, 100);
    if (eps == 0.0) {
      EXPECT_EQ(rotations, decisions);
    }  // with noise no chord is exactly 0
    if (eps == 0.5) {
      EXPECT_LT(rotations, 50);
    }  // only at the target switches
  }
}

// Closed loop: a larger eps takes fewer rotation steps (and more stabilizer periods);
// eps = 0 rotates at every period after the first, eps = 2 (the largest chord) never.
TEST(OptionEffects, HybridLargerEpsMeansFewerRotationSteps) {
  const ExperimentConfig cfg = reference(
      "  - {strategy: hybrid, label: e0, eps: 0}\n  - {strategy: hybrid, label: e05, eps: 0.05}\n"
      "  - {strategy: hybrid, label: e1, eps: 0.1}\n  - {strategy: hybrid, label: e3, eps: 0.3}\n"
      "  - {strategy: hybrid, label: e20, eps: 2}\n");
  std::vector<double> rot, stab;
  for (int s = 0; s < 5; ++s) {
    rot.push_back(metric_sum(cfg, s, Metric::rotation_periods));
    stab.push_back(metric_sum(cfg, s, Metric::sgd_periods) + metric_sum(cfg, s, Metric::probe_periods));
  }
  EXPECT_EQ(rot[0], 4 * 999.0);  // every period but the first (which holds the initial voltages)
  EXPECT_EQ(stab[0], 0.0);
  for (int s = 1; s < 5; ++s) {
    EXPECT_LT(rot[s], rot[s - 1]) << "eps index " << s;
    EXPECT_GT(stab[s], stab[s - 1]) << "eps index " << s;
  }
  EXPECT_EQ(rot[4], 0.0);
}

// stabilizer: sgd probes 2 per voltage per update, spsa 2 per update whatever the number
// of voltages, none holds the voltages below eps (no probe or sgd period at all).
TEST(OptionEffects, HybridStabilizerChoosesWhatRunsBelowEps) {
  for (int stages : {1, 2}) {
    const Stokes s_in(0.6, 0.0, 0.8);
    const ModelPort sgd = run_model("hybrid", "{eps: 2}", 400, stages, s_in);
    const ModelPort spsa = run_model("hybrid", "{eps: 2, stabilizer: spsa}", 400, stages, s_in);
    const ModelPort none = run_model("hybrid", "{stabilizer: none}", 400, stages, s_in);
    const auto us = updates_of(sgd.calls), up = updates_of(spsa.calls);
    ASSERT_GT(us.size(), 10u);
    ASSERT_GT(up.size(), 10u);
    for (const Update& u : us) EXPECT_EQ(u.probes.size(), static_cast<std::size_t>(4 * stages));
    for (const Update& u : up) EXPECT_EQ(u.probes.size(), 2u);
    EXPECT_EQ(count_phase(none.calls, Phase::probe) + count_phase(none.calls, Phase::sgd), 0);
    EXPECT_EQ(none.calls[1].phase, Phase::rotation);  // the first reading is far from the target
    // Below eps: held, exactly the applied voltages of the reading.
    for (std::size_t i = 2; i < none.calls.size(); ++i) {
      if (measured(none.calls[i - 1].r) > 0.1) continue;
      EXPECT_EQ(none.calls[i].phase, Phase::hold);
      expect_voltages_eq(none.calls[i].v, none.calls[i - 1].r.applied, "stabilizer none holds");
    }
  }
  EXPECT_FALSE(built_oracle("hybrid", "{stabilizer: none}"));
  // The SPSA stabilizer's gradient is always measured: gradient: oracle does not make it an oracle.
  EXPECT_FALSE(built_oracle("hybrid", "{stabilizer: spsa, gradient: oracle}"));
  EXPECT_TRUE(built_oracle("hybrid", "{stabilizer: sgd, gradient: oracle}"));
  const ModelPort spsa_oracle = run_model("hybrid", "{eps: 2, stabilizer: spsa, gradient: oracle}", 100);
  EXPECT_FALSE(spsa_oracle.oracle_called);
  EXPECT_GT(count_phase(spsa_oracle.calls, Phase::probe), 40);
}

// ---------------------------------------------------------------------------
// The SGD options (sgd, and the hybrid's stabilizer below eps): exact updates.

TEST(OptionEffects, SgdOptionsGiveTheDocumentedUpdate) {
  struct Case {
    std::string params;
    SgdSpec spec;
    int stages;
  };
  std::vector<Case> cases;
  auto add = [&](const std::string& p, SgdSpec s, int stages = 1) { cases.push_back({p, s, stages}); };
  add("{}", SgdSpec{});
  add("{}", SgdSpec{}, 2);
  add("{dd: 0.7}", SgdSpec{0.7});
  add("{m: 3}", SgdSpec{0.2, 3});
  add("{differences: forward}", SgdSpec{0.2, 1, false});
  add("{differences: forward, m: 2, dd: 0.05}", SgdSpec{0.05, 2, false}, 2);
  add("{gain: 25, offset: 0}", SgdSpec{0.2, 1, true, false, 25.0, 0.0});
  add("{gain: 0, offset: 2}", SgdSpec{0.2, 1, true, false, 0.0, 2.0});
  add("{step: constant}", SgdSpec{0.2, 1, true, true});
  add("{step: constant, rate: 3, gain: 1000}", SgdSpec{0.2, 1, true, true, 1000.0, 0.1, 3.0});
  add("{momentum: 0.6}", SgdSpec{0.2, 1, true, false, 10.0, 0.1, 0.5, 0.6});
  for (const char* strategy : {"sgd", "hybrid"}) {
    for (const Case& c : cases) {
      // The hybrid never rotates with eps: 2, so every period below is its stabilizer.
      const std::string params = std::string(strategy) == "hybrid" ? "{eps: 2, " + c.params.substr(1) : c.params;
      const std::string fixed = params == "{eps: 2, }" ? "{eps: 2}" : params;
      const ModelPort port = run_model(strategy, fixed, 600, c.stages, Stokes(0.6, 0.0, 0.8), {}, [](ModelPort& p) {
        // a target change every 150 periods (momentum resets there)
        p.target = [](long k) { return (k / 150) % 2 ? Stokes(0, 1, 0) : Stokes(1, 0, 0); };
      });
      const int n = check_sgd_updates(port.calls, c.spec, std::string(strategy) + " " + fixed);
      EXPECT_GT(n, 20) << strategy << " " << fixed;
    }
  }
}

// Direction checks of the same options, beyond the formula: the gain scales the step
// (gain 20 moves exactly twice as far as gain 10 with offset 0 from the same reading),
// and forward differences use half the probes of central ones.
TEST(OptionEffects, SgdGainScalesTheStepAndForwardHalvesTheProbes) {
  const Stokes s_in(0.6, 0.0, 0.8);
  const ModelPort g10 = run_model("sgd", "{gain: 10, offset: 0}", 6, 1, s_in);
  const ModelPort g20 = run_model("sgd", "{gain: 20, offset: 0}", 6, 1, s_in);
  ASSERT_EQ(g10.calls[5].phase, Phase::sgd);
  for (int i = 0; i < 2; ++i) {
    const double d10 = g10.calls[5].v[i] - g10.calls[0].r.applied[i];
    const double d20 = g20.calls[5].v[i] - g20.calls[0].r.applied[i];
    EXPECT_NE(d10, 0.0);
    EXPECT_NEAR(d20, 2.0 * d10, 1e-13);
  }
  const ModelPort central = run_model("sgd", "{}", 1000, 2, s_in);
  const ModelPort forward = run_model("sgd", "{differences: forward}", 1000, 2, s_in);
  // Per update: central 8 probes + 1 step, forward 4 + 1.
  EXPECT_NEAR(count_phase(central.calls, Phase::probe) / double(count_phase(central.calls, Phase::sgd)), 8.0, 0.1);
  EXPECT_NEAR(count_phase(forward.calls, Phase::probe) / double(count_phase(forward.calls, Phase::sgd)), 4.0, 0.1);
}

// gradient: oracle evaluates the true model at no time cost: no probe periods, every
// period an sgd step, the trial marked as an oracle; the step follows the true central
// difference. measured: probes, no oracle access.
TEST(OptionEffects, GradientOracleUsesTheTrueModelWithoutProbes) {
  for (const char* strategy : {"sgd", "hybrid"}) {
    const std::string params = std::string(strategy) == "hybrid" ? "{eps: 2, gradient: oracle}" : "{gradient: oracle}";
    const ModelPort port = run_model(strategy, params, 200, 1, Stokes(0.6, 0.0, 0.8));
    EXPECT_TRUE(port.oracle_called) << strategy;
    EXPECT_TRUE(built_oracle(strategy, params));
    EXPECT_EQ(count_phase(port.calls, Phase::probe), 0) << strategy;
    EXPECT_EQ(count_phase(port.calls, Phase::sgd), 199) << strategy;
    for (std::size_t k = 0; k + 1 < port.calls.size(); ++k) {
      const Reading& r = port.calls[k].r;
      const Voltages& x = r.applied;
      Voltages next = x;
      const double err = measured(r), step = 10.0 * err + 0.1;
      for (int i = 0; i < x.count; ++i) {
        const double jp = chord_error(port.device().apply(unit_offset(x, i, 0.2), port.s_in()), r.target);
        const double jm = chord_error(port.device().apply(unit_offset(x, i, -0.2), port.s_in()), r.target);
        next[i] -= step * ((jp - jm) / (2.0 * 0.2));
      }
      expect_voltages_eq(port.calls[k + 1].v, next, fmt::format("{} oracle step {}", strategy, k), 1e-12);
    }
    const ModelPort measured_run = run_model(strategy, std::string(strategy) == "hybrid" ? "{eps: 2}" : "{}", 200);
    EXPECT_FALSE(measured_run.oracle_called);
    EXPECT_GT(count_phase(measured_run.calls, Phase::probe), 100);
    EXPECT_FALSE(built_oracle(strategy, std::string(strategy) == "hybrid" ? "{eps: 2}" : "{}"));
  }
}

// ---------------------------------------------------------------------------
// SPSA (the spsa strategy's options, and the hybrid's spsa_* ones).

namespace {
struct SpsaSpec {
  std::string gains = "proportional";
  double a = 0.5, c = 0.2, A = 10.0, alpha = 0.602, gamma = 0.101, gain = 3.0, offset = 0.1;
};

// Every complete SPSA update: probes x ± c_k Delta with Rademacher Delta, then
// x_i <- x_i - a_k (y+ - y-) / (2 c_k Delta_i), with c_k, a_k from the gains rule and
// k counting updates since the last target change.
int check_spsa_updates(const std::vector<Call>& calls, const SpsaSpec& s, const std::string& what) {
  int checked = 0;
  std::int64_t k = 0;
  Stokes last_target(HUGE_VAL, 0, 0);
  std::set<std::vector<int>> signs;
  for (const Update& u : updates_of(calls)) {
    const Reading& base = calls[u.base].r;
    const Voltages& x = base.applied;
    if (base.target != last_target) k = 0;
    last_target = base.target;
    EXPECT_EQ(u.probes.size(), 2u) << what;
    if (u.probes.size() != 2) return checked;
    const double kk = static_cast<double>(k);
    const double ck = s.gains == "decaying" ? s.c / std::pow(kk + 1.0, s.gamma) : s.c;
    const double err = measured(base);
    const double ak = s.gains == "decaying"   ? s.a / std::pow(kk + 1.0 + s.A, s.alpha)
                      : s.gains == "constant" ? s.a
                                              : s.gain * err + s.offset;
    const Call& cp = calls[u.probes[0]];
    const Call& cm = calls[u.probes[1]];
    std::vector<int> sign;
    Voltages next = x;
    const double yp = measured(cp.r), ym = measured(cm.r);
    for (int i = 0; i < x.count; ++i) {
      const double d = cp.v[i] - x[i];
      const double delta = d > 0 ? 1.0 : -1.0;
      sign.push_back(d > 0);
      EXPECT_NEAR(std::abs(d), ck, 1e-12) << what << " c_k of update " << k << " at period " << base.period;
      EXPECT_NEAR(cm.v[i], x[i] - ck * delta, 1e-12) << what;
      next[i] -= ak * (yp - ym) / (2.0 * ck * delta);
    }
    signs.insert(sign);
    expect_voltages_eq(calls[u.step].v, next, what + fmt::format(" step of update {}", k), 1e-11);
    ++k;
    ++checked;
  }
  EXPECT_EQ(signs.size(), static_cast<std::size_t>(1) << calls[0].v.count) << what << ": every sign pattern occurs";
  return checked;
}
}  // namespace

TEST(OptionEffects, SpsaOptionsGiveTheDocumentedUpdate) {
  struct Case {
    std::string params;
    SpsaSpec spec;
  };
  const std::vector<Case> cases{
      {"{}", SpsaSpec{}},
      {"{c: 0.5}", SpsaSpec{"proportional", 0.5, 0.5}},
      {"{gain: 7, offset: 0.3}", SpsaSpec{"proportional", 0.5, 0.2, 10, 0.602, 0.101, 7.0, 0.3}},
      {"{gains: constant, a: 2, c: 0.1}", SpsaSpec{"constant", 2.0, 0.1}},
      {"{gains: decaying}", SpsaSpec{"decaying"}},
      {"{gains: decaying, a: 4, c: 1, A: 0, alpha: 1, gamma: 0.5}", SpsaSpec{"decaying", 4.0, 1.0, 0.0, 1.0, 0.5}},
  };
  for (const Case& c : cases) {
    for (int stages : {1, 2}) {
      // spsa strategy
      const ModelPort sp = run_model("spsa", c.params, 700, stages, Stokes(0.6, 0.0, 0.8), {}, [](ModelPort& p) {
        p.target = [](long k) { return (k / 200) % 2 ? Stokes(0, 1, 0) : Stokes(1, 0, 0); };
      });
      EXPECT_GT(check_spsa_updates(sp.calls, c.spec, "spsa " + c.params), 100);
      // the hybrid's SPSA stabilizer: the same options with the spsa_ prefix; its
      // proportional gains are the hybrid's gain and offset (defaults 10 and 0.1).
      std::string hp = "{eps: 2, stabilizer: spsa";
      SpsaSpec hs = c.spec;
      hs.gain = 10.0, hs.offset = 0.1;
      const Tree t = parse_yaml(c.params, "t");
      for (std::size_t i = 0; i < t.size(); ++i) {
        const std::string key = t.key(i).text(), value = t[i].text();
        if (key == "gain" || key == "offset") {
          hp += fmt::format(", {}: {}", key, value);
          (key == "gain" ? hs.gain : hs.offset) = std::stod(value);
        } else {
          hp += fmt::format(", spsa_{}: {}", key, value);
        }
      }
      hp += "}";
      const ModelPort hy = run_model("hybrid", hp, 700, stages, Stokes(0.6, 0.0, 0.8), {}, [](ModelPort& p) {
        p.target = [](long k) { return (k / 200) % 2 ? Stokes(0, 1, 0) : Stokes(1, 0, 0); };
      });
      EXPECT_GT(check_spsa_updates(hy.calls, hs, "hybrid " + hp), 100);
    }
  }
}

// start: random draws the first voltages uniformly in ±start_range (capped at v_limit)
// from the strategy stream; start: initial uses the initial voltages.
TEST(OptionEffects, StartAndStartRangeSetTheFirstVoltages) {
  for (const char* strategy : {"sgd", "spsa"}) {
    Voltages init = Voltages::zeros(2);
    init[0] = 1.5, init[1] = -2.5, init[2] = 3.0, init[3] = 0.25;
    const ModelPort initial = run_model(strategy, "{}", 3, 2, Stokes(0, 0, 1), init);
    expect_voltages_eq(initial.calls[0].v, init, std::string(strategy) + " start: initial");
    for (double range : {3.0, 10.0, 1000.0}) {
      const double cap = std::min(range, 70.0);
      double lo = HUGE_VAL, hi = -HUGE_VAL, sum = 0.0;
      int n = 0;
      for (std::uint64_t seed = 0; seed < 200; ++seed) {
        ModelPort port(2, Device({StageParams{}, StageParams{}}, 70.0), Stokes(0, 0, 1), init);
        make_strategy(strategy, fmt::format("{{start: random, start_range: {}}}", range), 2, seed)->run(port);
        for (int i = 0; i < 4; ++i) {
          const double v = port.calls[0].v[i];
          ASSERT_LE(std::abs(v), cap) << strategy << " range " << range;
          lo = std::min(lo, v), hi = std::max(hi, v), sum += v, ++n;
        }
      }
      // 800 uniform draws: the extremes within 2% of the range of its ends, the mean near 0.
      EXPECT_GT(hi, 0.98 * cap) << strategy << " range " << range;
      EXPECT_LT(lo, -0.98 * cap) << strategy << " range " << range;
      EXPECT_NEAR(sum / n, 0.0, 4.0 * cap / std::sqrt(3.0 * n)) << strategy << " range " << range;
    }
  }
}

// ---------------------------------------------------------------------------
// nlopt.

namespace {
// The probe periods of an nlopt run, as voltages.
std::vector<Voltages> evaluations(const ModelPort& port) {
  std::vector<Voltages> out;
  for (const Call& c : port.calls)
    if (c.phase == Phase::probe) out.push_back(c.v);
  return out;
}
bool same(const Voltages& a, const Voltages& b) {
  if (a.count != b.count) return false;
  for (int i = 0; i < a.count; ++i)
    if (a[i] != b[i]) return false;
  return true;
}
// Indices (0-based) of evaluations at exactly `p`.
std::vector<std::size_t> at_point(const std::vector<Voltages>& ev, const Voltages& p) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (same(ev[i], p)) out.push_back(i);
  return out;
}
Voltages two(double a, double b) {
  Voltages v = Voltages::zeros(1);
  v[0] = a, v[1] = b;
  return v;
}
}  // namespace

// GN_DIRECT starts every run at the centre of its box and ignores x0; a local algorithm
// (COBYLA) starts at x0 (the initial voltages) and its second evaluation is `step` away.
TEST(OptionEffects, NloptAlgorithmAndStep) {
  const Voltages x0 = two(3.25, -4.5);
  const ModelPort direct = run_model("nlopt", "{algorithm: GN_DIRECT}", 30, 1, Stokes(0, 0, 1), x0);
  const ModelPort direct0 = run_model("nlopt", "{algorithm: GN_DIRECT}", 30, 1, Stokes(0, 0, 1), two(0, 0));
  const auto ed = evaluations(direct), ed0 = evaluations(direct0);
  ASSERT_EQ(ed.size(), 30u);
  expect_voltages_eq(ed[0], two(0.0, 0.0), "GN_DIRECT's first evaluation is the centre of ±v_limit");
  for (std::size_t i = 0; i < ed.size(); ++i) expect_voltages_eq(ed[i], ed0[i], "GN_DIRECT ignores x0");
  for (double step : {0.25, 1.0, 3.0}) {
    const ModelPort cobyla = run_model("nlopt", fmt::format("{{step: {}}}", step), 10, 1, Stokes(0, 0, 1), x0);
    const auto ec = evaluations(cobyla);
    expect_voltages_eq(ec[0], x0, "COBYLA starts at the initial voltages");
    const double moved = std::hypot(ec[1][0] - x0[0], ec[1][1] - x0[1]);
    EXPECT_NEAR(moved, step, 1e-12) << "COBYLA's first move is the initial step " << step;
  }
}

// budget: every optimizer run makes at most `budget` evaluations, and exactly that many
// when nothing else ends it. GN_DIRECT's runs are visible: each begins at the box centre.
// restart_every: K additionally ends a run at every K-th evaluation of the trial.
TEST(OptionEffects, NloptBudgetAndRestartEveryBoundTheRuns) {
  const Voltages centre = two(0.0, 0.0);
  for (int budget : {7, 13, 40}) {
    const ModelPort port =
        run_model("nlopt", fmt::format("{{algorithm: GN_DIRECT, budget: {}, restart_above: 0}}", budget), 400, 1,
                  Stokes(0.6, 0, 0.8));
    const auto starts = at_point(evaluations(port), centre);
    ASSERT_GT(starts.size(), 5u) << budget;
    for (std::size_t i = 0; i < starts.size(); ++i)
      EXPECT_EQ(starts[i], i * static_cast<std::size_t>(budget)) << "budget " << budget << " run " << i;
  }
  for (int every : {5, 11}) {
    const ModelPort port = run_model(
        "nlopt", fmt::format("{{algorithm: GN_DIRECT, budget: 1000, restart_above: 0, restart_every: {}}}", every), 300,
        1, Stokes(0.6, 0, 0.8));
    const auto starts = at_point(evaluations(port), centre);
    ASSERT_GT(starts.size(), 5u) << every;
    for (std::size_t i = 0; i < starts.size(); ++i)
      EXPECT_EQ(starts[i], i * static_cast<std::size_t>(every)) << "restart_every " << every << " run " << i;
  }
}

// restart_above: a reading whose chord exceeds the run's best by more than restart_above
// plus what its voltage distance explains (L |dx|) ends the run; the next run starts at
// the best point. Scripted readings: the first evaluation reads exactly the target
// (chord 0), the second a chord of 0.5 after a move of `step` = 0.01 V (explains 0.0042).
TEST(OptionEffects, NloptRestartAboveRestartsOnAnErrorRise) {
  auto run = [](double restart_above) {
    return run_model("nlopt", fmt::format("{{step: 0.01, unwrap: false, restart_above: {}}}", restart_above), 6, 1,
                     Stokes(0, 0, 1), two(1.0, 2.0), [](ModelPort& p) {
                       p.reading = [](long k, const Stokes& s) {
                         if (k == 1) return Stokes(1, 0, 0);  // exactly the target
                         if (k == 2) return Stokes(std::cos(2 * std::asin(0.25)), std::sin(2 * std::asin(0.25)), 0);
                         return s;
                       };
                     });
  };
  for (double ra : {0.03, 0.4}) {
    const auto ev = evaluations(run(ra));
    EXPECT_TRUE(same(ev[2], ev[0])) << "restart_above " << ra
                                    << ": the third evaluation restarts at the best point, got " << volts_text(ev[2]);
  }
  for (double ra : {0.0, 0.6}) {  // 0 = off; 0.6 > 0.5 - 0 - 0.0042
    const auto ev = evaluations(run(ra));
    EXPECT_FALSE(same(ev[2], ev[0])) << "restart_above " << ra << ": no restart expected";
  }
}

// xtol: a larger tolerance ends runs sooner, so more runs (restarts) fit in a trial.
// Runs are counted by COBYLA's restart at the best point: an evaluation exactly at an
// earlier one (unwrap off, so the best point is not moved).
TEST(OptionEffects, NloptLargerXtolEndsRunsSooner) {
  auto runs = [](double xtol) {
    const auto ev = evaluations(run_model("nlopt", fmt::format("{{xtol: {}, unwrap: false, restart_above: 0}}", xtol),
                                          400, 1, Stokes(0.6, 0, 0.8), two(2.0, 1.0)));
    int repeats = 0;
    for (std::size_t i = 1; i < ev.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (same(ev[i], ev[j])) {
          ++repeats;
          break;
        }
    return repeats;
  };
  const int tight = runs(1e-6), mid = runs(1e-3), loose = runs(0.3);
  EXPECT_LT(tight, mid);
  EXPECT_LT(mid, loose);
}

// box: principal keeps every evaluation within the per-stage bounding box of |Gamma| <= pi
// widened by 10% (bias ± 1.1 hypot(2 v0, v_pi)/2, about ±11.3 V), limits searches ±v_limit.
TEST(OptionEffects, NloptBoxBoundsTheSearch) {
  const StageParams p;
  const double half = 1.1 * 0.5 * std::hypot(2 * p.v0, p.v_pi);
  for (const char* algorithm : {"GN_DIRECT", "GN_CRS2_LM", "LN_COBYLA"}) {
    const auto principal = evaluations(run_model(
        "nlopt", fmt::format("{{algorithm: {}, box: principal, step: 50}}", algorithm), 600, 1, Stokes(0.6, 0, 0.8)));
    const auto limits = evaluations(
        run_model("nlopt", fmt::format("{{algorithm: {}, step: 50}}", algorithm), 600, 1, Stokes(0.6, 0, 0.8)));
    double far_p = 0.0, far_l = 0.0;
    for (const Voltages& v : principal) {
      EXPECT_LE(std::abs(v[0] - p.va_bias), half * (1 + 1e-12)) << algorithm << " " << volts_text(v);
      EXPECT_LE(std::abs(v[1] - p.vc_bias), half * (1 + 1e-12)) << algorithm << " " << volts_text(v);
      far_p = std::max({far_p, std::abs(v[0] - p.va_bias), std::abs(v[1] - p.vc_bias)});
    }
    for (const Voltages& v : limits) {
      EXPECT_LE(std::max(std::abs(v[0]), std::abs(v[1])), 70.0) << algorithm;
      far_l = std::max({far_l, std::abs(v[0]), std::abs(v[1])});
    }
    EXPECT_GT(far_p, 0.5 * half) << algorithm;  // it does search its box
    EXPECT_GT(far_l, half + 1.0) << algorithm;  // limits goes beyond the principal box
  }
}

// unwrap: a restart point with |Gamma| > pi moves to the voltages of the same rotation
// with |Gamma| <= pi (calibrated = true device here, so exactly the same rotation up to
// rounding); unwrap: false restarts at the best point itself.
TEST(OptionEffects, NloptUnwrapMovesRestartsIntoThePrincipalDomain) {
  const Voltages x0 = two(30.0, -30.0);  // |Gamma| ~ 18.4 rad
  const Device dev({StageParams{}}, 70.0);
  ASSERT_GT(dev.retardation(0, x0[0], x0[1]).norm(), 5 * kPi);
  for (bool unwrap : {true, false}) {
    const ModelPort port =
        run_model("nlopt", fmt::format("{{budget: 4, step: 0.01, restart_above: 0, unwrap: {}}}", unwrap), 8, 1,
                  Stokes(0.6, 0, 0.8), x0);
    const auto ev = evaluations(port);
    ASSERT_GE(ev.size(), 5u);
    // The best point of the first run (4 evaluations) by measured chord.
    std::size_t best = 0;
    for (std::size_t i = 1; i < 4; ++i)
      if (measured(port.calls[i].r) < measured(port.calls[best].r)) best = i;
    const Voltages& b = ev[best];
    const Voltages& restart = ev[4];
    if (!unwrap) {
      EXPECT_TRUE(same(restart, b)) << volts_text(restart) << " vs " << volts_text(b);
    } else {
      EXPECT_LE(dev.retardation(0, restart[0], restart[1]).norm(), kPi + 1e-9) << volts_text(restart);
      for (const Stokes& s : {Stokes(1, 0, 0), Stokes(0, 1, 0), Stokes(0, 0, 1)})
        EXPECT_LT((dev.apply(restart, s) - dev.apply(b, s)).norm(), 1e-12) << "unwrapped to a different rotation";
    }
  }
}

// ---------------------------------------------------------------------------
// Plants.

namespace {
std::unique_ptr<Drift> make_drift(const std::string& name, const std::string& params, const TrialContext& ctx) {
  return registry().drifts.build(name, parse_yaml(params, "test"), Where{"test", "drift"}).make(ctx);
}
std::unique_ptr<TargetSchedule> make_targets(const std::string& name, const std::string& params,
                                             std::uint64_t seed = 3) {
  TrialContext ctx;
  ctx.rng = RandomStream(StreamKey{seed, 0, 0, Purpose::targets});
  return registry().targets.build(name, parse_yaml(params, "test"), Where{"test", "targets"}).make(ctx);
}
}  // namespace

// paper_arcs: the input moves only at periods 1, 1 + every, 1 + 2 every, ..., and each
// move is a rotation by speed·every·T about an equatorial axis (docs/design.md §9): the
// axis is the equatorial direction perpendicular to the move, and R(±step e) maps the
// old state exactly onto the new. The SOP's own angle per move is at most the step.
// speed 0 never moves.
TEST(OptionEffects, PaperArcsSpeedAndEveryFixTheSteps) {
  struct Case {
    double speed;
    int every;
    double period_s;
  };
  for (const Case& c : {Case{6283.185307179586, 5, 1e-6}, Case{20000.0, 5, 1e-6}, Case{6283.185307179586, 3, 1e-6},
                        Case{1000.0, 1, 1e-5}, Case{3e5, 7, 1e-6}}) {
    TrialContext ctx;
    ctx.clock.period_s = c.period_s;
    ctx.start_sop = Stokes(0, 0, 1);
    ctx.rng = RandomStream(StreamKey{21, 0, 0, Purpose::drift});
    auto drift = make_drift("paper_arcs", fmt::format("{{speed: {:.17g}, every: {}}}", c.speed, c.every), ctx);
    const double step = c.speed * c.every * c.period_s;
    Stokes prev = ctx.start_sop;
    int moves = 0;
    double largest = 0.0;
    for (std::int64_t k = 1; k <= 5000; ++k) {
      const Stokes s = drift->advance(k);
      const bool due = (k - 1) % c.every == 0;
      if (!due) {
        ASSERT_EQ(s, prev) << "moved off schedule at period " << k;
        continue;
      }
      const Eigen::Vector3d d = s - prev;
      const Eigen::Vector3d e = Eigen::Vector3d(d.y(), -d.x(), 0.0).normalized();
      const double miss = std::min((rotation_from_vector(step * e) * prev - s).norm(),
                                   (rotation_from_vector(-step * e) * prev - s).norm());
      ASSERT_LT(miss, 1e-12) << "speed " << c.speed << " every " << c.every << " period " << k;
      largest = std::max(largest, angle_from_chord(d.norm()));
      ++moves;
      prev = s;
    }
    EXPECT_EQ(moves, (5000 - 1) / c.every + 1);
    EXPECT_LE(largest, step * (1 + 1e-9));
    EXPECT_GT(largest, 0.9 * step);  // some arcs run near a great circle
  }
  TrialContext ctx;
  ctx.start_sop = Stokes(0.6, 0, 0.8);
  auto still = make_drift("paper_arcs", "{speed: 0}", ctx);
  for (std::int64_t k = 1; k <= 100; ++k) ASSERT_EQ(still->advance(k), ctx.start_sop);
}

// static: the input stays at the start SOP; fixed: the target is `state` at every period.
TEST(OptionEffects, StaticDriftAndFixedState) {
  TrialContext ctx;
  ctx.start_sop = Stokes(0, -0.6, 0.8);
  auto drift = make_drift("static", "{}", ctx);
  for (std::int64_t k = 1; k <= 1000; ++k) ASSERT_EQ(drift->advance(k), ctx.start_sop);
  for (const char* state : {"[0, 0, -1]", "[0, 1, 0]", "[-1, 0, 0]"}) {
    auto t = make_targets("fixed", fmt::format("{{state: {}}}", state));
    const Tree tree = parse_yaml(state, "t");
    const Stokes want(std::stod(tree[0].text()), std::stod(tree[1].text()), std::stod(tree[2].text()));
    for (std::int64_t k = 1; k <= 1000; ++k) ASSERT_EQ(t->advance(k), want) << state;
  }
  auto def = make_targets("fixed", "{}");
  EXPECT_EQ(def->advance(1), Stokes(1, 0, 0));
}

// switching: a draw at period 1 and every `every` periods, from `states` only;
// order: sequence cycles in list order; order: random draws uniformly with replacement
// (chi-square over 3·10^4 draws; repeats at rate 1/n).
TEST(OptionEffects, SwitchingStatesEveryAndOrder) {
  const std::vector<Stokes> states{{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}};
  const std::string list = "[[0, 0, 1], [0, 1, 0], [-1, 0, 0]]";
  for (int every : {1, 7, 20}) {
    auto seq = make_targets("switching", fmt::format("{{states: {}, every: {}, order: sequence}}", list, every));
    for (std::int64_t k = 1; k <= 500; ++k) {
      const std::size_t draw = static_cast<std::size_t>((k - 1) / every);
      ASSERT_EQ(seq->advance(k), states[draw % 3]) << "every " << every << " period " << k;
    }
  }
  for (int every : {1, 20}) {
    auto rnd = make_targets("switching", fmt::format("{{states: {}, every: {}}}", list, every));
    std::vector<int> count(3, 0);
    int repeats = 0, draws = 0;
    Stokes prev(HUGE_VAL, 0, 0);
    for (std::int64_t k = 1; k <= 30000LL * every; ++k) {
      const Stokes t = rnd->advance(k);
      if ((k - 1) % every != 0) {
        ASSERT_EQ(t, prev) << "changed off schedule at period " << k;
        continue;
      }
      const auto it = std::find(states.begin(), states.end(), t);
      ASSERT_NE(it, states.end()) << sop_text(t);
      ++count[static_cast<std::size_t>(it - states.begin())];
      repeats += draws > 0 && t == prev;
      ++draws;
      prev = t;
    }
    double chi2 = 0.0;
    for (int c : count) chi2 += (c - draws / 3.0) * (c - draws / 3.0) / (draws / 3.0);
    EXPECT_LT(chi2, 13.8) << "2 degrees of freedom, p = 0.001";
    EXPECT_NEAR(repeats / double(draws - 1), 1.0 / 3.0, 0.015) << "with replacement";
  }
  // The default states: the four equatorial axis states.
  auto def = make_targets("switching", "{order: sequence, every: 1}");
  const Stokes four[] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (std::int64_t k = 1; k <= 8; ++k) EXPECT_EQ(def->advance(k), four[(k - 1) % 4]);
}

// ---------------------------------------------------------------------------
// Scenario options the strategies depend on: polarimeter noise and calibration error.

// noise_deg is noise in degrees: noise_deg: 1 stores exactly pi/180 rad and behaves
// exactly like noise: 0.017453292519943295 (every reading and metric of a trial).
TEST(OptionEffects, NoiseDegIsNoiseInDegrees) {
  const auto cfg = [](const std::string& pol) {
    return parse_experiment(fmt::format("experiment: n\nseed: 2\ntrials: 2\nperiods: 300\ntraces: [0, 1]\n"
                                        "scenario:\n  drift: {{plant: paper_arcs}}\n  targets: {{plant: switching}}\n"
                                        "  polarimeter: {}\nstrategies:\n  - {{strategy: hybrid}}\n",
                                        pol),
                            "n.yaml", registry());
  };
  const ExperimentConfig deg = cfg("{noise_deg: 1}"), rad = cfg("{noise: 0.017453292519943295}");
  EXPECT_EQ(deg.points[0].scenario.polarimeter.noise, kPi / 180.0);
  EXPECT_EQ(deg.points[0].scenario.polarimeter.noise, rad.points[0].scenario.polarimeter.noise);
  EXPECT_EQ(cfg("{noise_deg: 0.25}").points[0].scenario.polarimeter.noise, 0.25 * (kPi / 180.0));
  for (std::int64_t t = 0; t < 2; ++t) {
    const TrialResult a = run_trial(deg, TrialKey{0, 0, t}, true), b = run_trial(rad, TrialKey{0, 0, t}, true);
    ASSERT_EQ(a.trace.size(), b.trace.size());
    for (std::size_t i = 0; i < a.trace.size(); ++i) ASSERT_EQ(a.trace[i].meas, b.trace[i].meas) << i;
    for (std::size_t m = 0; m < kMetricCount; ++m)  // bitwise: NaN (undefined) metrics compare equal too
      EXPECT_EQ(std::memcmp(&a.metrics.values[m], &b.metrics.values[m], sizeof(double)), 0) << "metric " << m;
  }
}

// calibration: each estimated parameter is true + error_mean + error_sd·N(0,1). With
// error_sd: 0 it is exactly true + error_mean; over trials the errors have mean
// error_mean and sd error_sd. With no error the hybrid's first rotation step lands.
TEST(OptionEffects, CalibrationErrorMeanAndSd) {
  const std::string two_stages =
      "  device: {stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}, "
      "{v_pi: 8, v0: -12, va_bias: 0.25, vc_bias: -0.75}], initial: [0, 0, 0, 0]}\n";
  for (double mean : {0.0, -0.05, 0.3}) {
    const ExperimentConfig cfg =
        reference("  - {strategy: hold}\n", 0.0, 3, 20,
                  two_stages + fmt::format("  calibration: {{error_mean: {}, error_sd: 0}}\n", mean));
    const auto& truth = cfg.points[0].scenario.device.stages;
    for (std::int64_t t = 0; t < 3; ++t) {
      const TrialResult r = run_trial(cfg, TrialKey{0, 0, t});
      ASSERT_EQ(r.estimated.size(), 2u);
      for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(r.estimated[k].v_pi, truth[k].v_pi + mean);
        EXPECT_EQ(r.estimated[k].v0, truth[k].v0 + mean);
        EXPECT_EQ(r.estimated[k].va_bias, truth[k].va_bias + mean);
        EXPECT_EQ(r.estimated[k].vc_bias, truth[k].vc_bias + mean);
      }
    }
  }
  const ExperimentConfig noisy =
      reference("  - {strategy: hold}\n", 0.0, 500, 1, "  calibration: {error_mean: 0.2, error_sd: 0.5}\n");
  const StageParams truth;
  double sum = 0.0, sq = 0.0;
  int n = 0;
  for (std::int64_t t = 0; t < 500; ++t) {
    const StageParams e = calibrated_stages(noisy, TrialKey{0, 0, t})[0];
    for (double d : {e.v_pi - truth.v_pi, e.v0 - truth.v0, e.va_bias - truth.va_bias, e.vc_bias - truth.vc_bias}) {
      sum += d, sq += d * d, ++n;
    }
  }
  const double m = sum / n, sd = std::sqrt(sq / n - m * m);
  EXPECT_NEAR(m, 0.2, 4 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.5, 0.05);
  // Exact calibration: one rotation step lands (period 2), so calibration error is what
  // the default scenario's residual after a rotation step comes from.
  const ExperimentConfig exact = parse_experiment(
      "experiment: c\nseed: 1\ntrials: 1\nperiods: 5\ntraces: [0]\nscenario:\n  start_sop: [0, 0, 1]\n"
      "  drift: {plant: static}\n  targets: {plant: fixed, state: [0, 1, 0]}\n"
      "  calibration: {error_mean: 0, error_sd: 0}\nstrategies:\n  - {strategy: hybrid}\n",
      "c.yaml", registry());
  EXPECT_LT(run_trial(exact, TrialKey{0, 0, 0}, true).trace[1].chord, 1e-12);
  std::string off =
      "experiment: c\nseed: 1\ntrials: 1\nperiods: 5\ntraces: [0]\nscenario:\n  start_sop: [0, 0, 1]\n"
      "  drift: {plant: static}\n  targets: {plant: fixed, state: [0, 1, 0]}\n"
      "  calibration: {error_mean: 0.5, error_sd: 0}\nstrategies:\n  - {strategy: hybrid}\n";
  EXPECT_GT(run_trial(parse_experiment(off, "c.yaml", registry()), TrialKey{0, 0, 0}, true).trace[1].chord, 1e-3);
}

// ---------------------------------------------------------------------------
// The polarimeter's noise model (docs/design.md §4): the reading is the true SOP moved
// along the sphere by a tangent vector of two independent N(0, sigma^2) components, so
// the angle to the truth is Rayleigh(sigma): E[angle^2] = 2 sigma^2, E[angle] =
// sigma sqrt(pi/2), P(angle <= sigma) = 1 - exp(-1/2). 2·10^5 readings per sigma.
TEST(OptionEffects, PolarimeterNoiseHasTheDocumentedStatistics) {
  std::mt19937_64 gen(31);
  std::normal_distribution<double> nd;
  for (double sigma : {1e-5, 1e-3, 0.25 * kPi / 180.0, 0.02}) {
    const Polarimeter pol(PolarimeterOptions{sigma});
    RandomStream rng(StreamKey{4, 0, 0, Purpose::polarimeter});
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0, below = 0.0, worst_norm = 0.0;
    for (int i = 0; i < n; ++i) {
      Stokes s(nd(gen), nd(gen), nd(gen));
      s.normalize();
      if (i % 10 == 0) s = Stokes(0, 0, i % 20 ? 1 : -1);  // the poles too
      const Stokes m = pol.read(s, rng);
      worst_norm = std::max(worst_norm, std::abs(m.norm() - 1.0));
      const double a = angle_from_chord((m - s).norm());
      sum += a, sum2 += a * a, below += a <= sigma;
    }
    const double ms = sum2 / n, mean = sum / n, p = below / n;
    EXPECT_LT(worst_norm, 1e-15) << sigma;
    // Standard errors: E[a^2] 2 sigma^2 / sqrt(n) (0.22%), E[a] 0.12%, P 0.0011.
    EXPECT_NEAR(ms / (2 * sigma * sigma), 1.0, 0.012) << "mean squared angle, sigma " << sigma;
    EXPECT_NEAR(mean / (sigma * std::sqrt(kPi / 2)), 1.0, 0.006) << "mean angle, sigma " << sigma;
    EXPECT_NEAR(p, 1.0 - std::exp(-0.5), 0.0055) << "P(angle <= sigma), sigma " << sigma;
  }
  // noise 0: the reading is the truth and no random number is drawn.
  RandomStream a(StreamKey{4, 0, 0, Purpose::polarimeter}), b = a;
  const Stokes s(0.48, 0.6, 0.64);
  EXPECT_EQ(Polarimeter(PolarimeterOptions{0.0}).read(s, a), s);
  EXPECT_EQ(a.next_u32(), b.next_u32());
  // Two normals, one Philox block, per noisy reading: the next reading starts a new block.
  RandomStream c(StreamKey{4, 0, 0, Purpose::polarimeter}), d = c;
  Polarimeter(PolarimeterOptions{0.01}).read(s, c);
  for (int i = 0; i < 4; ++i) d.next_u32();
  EXPECT_EQ(c.next_u32(), d.next_u32());
}

// ---------------------------------------------------------------------------
// The drive equations (docs/design.md §2), checked by the forward model: the voltages
// drive_rotation returns make the stage rotate by theta about e; drive() follows the
// written equations; the two agree; and the rotation step's voltages on a calibrated
// device carry the estimated input onto the target.
TEST(OptionEffects, DriveEquationsProduceTheAskedRotation) {
  std::mt19937_64 gen(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_rot = 0.0, worst_eq = 0.0, worst_same = 0.0;
  for (int i = 0; i < 20000; ++i) {
    StageParams p{-12.0 + 4.0 * u(gen), 8.0 + 3.0 * u(gen), u(gen) - 0.5, u(gen) - 0.5};
    if (i % 2) p.v_pi = -p.v_pi;
    if (i % 3) p.v0 = -p.v0;
    const Device dev({StageParams{}, p}, 70.0);
    const double alpha = 2.0 * kPi * u(gen) - kPi, theta = kPi * u(gen);
    const Eigen::Vector3d e(std::cos(alpha), std::sin(alpha), 0.0);
    Voltages v = Voltages::zeros(2);
    dev.drive(0, 0.0, 0.0, v);
    dev.drive_rotation(1, e, theta, v);
    Stokes s(u(gen) - 0.5, u(gen) - 0.5, u(gen) - 0.5);
    s.normalize();
    worst_rot = std::max(worst_rot, (dev.apply(v, s) - rotation_from_vector(theta * e) * s).norm());
    const double delta = theta / (2 * kPi);
    const double va = 2 * p.v0 * delta * std::sin(alpha) - p.v_pi * delta * std::cos(alpha) + p.va_bias;
    const double vc = 2 * p.v0 * delta * std::sin(alpha) + p.v_pi * delta * std::cos(alpha) + p.vc_bias;
    Voltages w = Voltages::zeros(2);
    dev.drive(1, alpha, delta, w);
    worst_eq = std::max({worst_eq, std::abs(w[2] - va), std::abs(w[3] - vc)});
    worst_same = std::max({worst_same, std::abs(w[2] - v[2]), std::abs(w[3] - v[3])});
  }
  EXPECT_LT(worst_rot, 1e-13);
  EXPECT_LT(worst_eq, 1e-13);
  EXPECT_LT(worst_same, 1e-13);
}

// device: initial sets the voltages of period 1; v_limit clamps what the device receives
// (a strategy pushed beyond by a huge constant step reaches exactly ±v_limit).
TEST(OptionEffects, DeviceInitialAndVLimit) {
  for (double limit : {5.0, 70.0}) {
    const ExperimentConfig cfg =
        parse_experiment(fmt::format("experiment: d\nseed: 1\ntrials: 1\nperiods: 200\ntraces: [0]\nscenario:\n"
                                     "  start_sop: [0, 0, 1]\n  drift: {{plant: static}}\n  targets: {{plant: fixed}}\n"
                                     "  device: {{v_limit: {}, initial: [1.25, -2.5]}}\nstrategies:\n"
                                     "  - {{strategy: sgd, step: constant, rate: 1e6, reset_at: 0}}\n"
                                     "  - {{strategy: hold}}\n",
                                     limit),
                         "d.yaml", registry());
    const TrialResult sgd = run_trial(cfg, TrialKey{0, 0, 0}, true), hold = run_trial(cfg, TrialKey{0, 1, 0}, true);
    EXPECT_EQ(sgd.trace[0].applied[0], 1.25);
    EXPECT_EQ(sgd.trace[0].applied[1], -2.5);
    EXPECT_LE(sgd.metrics[Metric::v_max], limit);
    EXPECT_GE(sgd.metrics[Metric::v_min], -limit);
    EXPECT_EQ(std::max(sgd.metrics[Metric::v_max], -sgd.metrics[Metric::v_min]), limit);  // pushed to the limit
    EXPECT_EQ(hold.metrics[Metric::v_max], 1.25);
    EXPECT_EQ(hold.metrics[Metric::v_min], -2.5);
  }
}
