// The `nlopt` strategy: convergence of the local algorithms and acquisition of the
// global ones on a static input, robustness to broken readings, ending exactly at
// the trial's last period, no heap allocation per period, and config errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/input_error.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/engine/runner.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/random_cases.hpp"

using namespace poltrack;
using test::random_sop;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

const std::vector<std::string> kLocal{"LN_COBYLA", "LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX", "LN_PRAXIS"};
const std::vector<std::string> kGlobal{"GN_DIRECT_L", "GN_CRS2_LM"};
const std::vector<std::string> kAll{"LN_COBYLA",  "LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX",
                                    "LN_PRAXIS",  "GN_DIRECT", "GN_DIRECT_L",   "GN_DIRECT_L_RAND",
                                    "GN_CRS2_LM", "GN_ISRES",  "GN_ESCH"};

std::string sop_text(const Stokes& s) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", s.x(), s.y(), s.z()); }

// A static input, a fixed target, a perfectly calibrated device, a noise-free
// polarimeter, the electrodes starting at (va0, vc0).
std::string static_config(const Stokes& s_in, const Stokes& target, double va0, double vc0, int periods,
                          const std::string& strategy) {
  return fmt::format(
      "experiment: nlopt\nseed: 3\ntrials: 1\nperiods: {}\ntraces: [0]\n"
      "scenario:\n  start_sop: {}\n  drift: {{plant: static}}\n"
      "  targets: {{plant: fixed, state: {}}}\n"
      "  device: {{initial: [{:.17g}, {:.17g}]}}\n"
      "  calibration: {{error_mean: 0, error_sd: 0}}\n"
      "strategies:\n  - {}\n",
      periods, sop_text(s_in), sop_text(target), va0, vc0, strategy);
}

// The first period (1-based) whose true chord is below `threshold`, or 0 if none.
std::int64_t first_below(const TrialResult& r, double threshold) {
  for (const auto& row : r.trace)
    if (row.chord < threshold) return row.period;
  return 0;
}

struct Observed {
  std::int64_t worst = 0;  // 0 = some case never got there
  std::vector<std::int64_t> all;
  void add(std::int64_t p) {
    all.push_back(p);
    worst = (p == 0 || worst == -1) ? -1 : std::max(worst, p);
  }
  std::int64_t median() const {
    std::vector<std::int64_t> s = all;
    std::sort(s.begin(), s.end());
    return s.empty() ? 0 : s[s.size() / 2];
  }
};

// Periods to reach `threshold` from random starts (SOP, target, voltages in +-15 V).
Observed periods_to_reach(const std::string& strategy, double threshold, int periods, int cases) {
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<double> volts(-15.0, 15.0);
  Observed o;
  for (int i = 0; i < cases; ++i) {
    const Stokes s = random_sop(gen), t = random_sop(gen);
    const double va = volts(gen), vc = volts(gen);
    const ExperimentConfig cfg = parse_experiment(static_config(s, t, va, vc, periods, strategy), "t.yaml", registry());
    o.add(first_below(run_trial(cfg, TrialKey{0, 0, 0}, true), threshold));
  }
  return o;
}

}  // namespace

// Observed on this build (64 random starts: SOP, target, voltages in +-15 V; default
// options), periods until the true chord is first below 0.01, median / worst:
//   LN_COBYLA 51 / 229, LN_BOBYQA 34 / 66, LN_NELDERMEAD 42 / 89, LN_SBPLX 47 / 91,
//   LN_PRAXIS 71 / 120.
// COBYLA's tail is a start whose path crawls along a shallow curved valley.
// These are 64 starts, not all: on the 64 clang drew before random_sop sequenced its
// draws, LN_COBYLA and LN_BOBYQA each had a start still above 0.01 after 700 periods.
// Stated bounds (about twice the worst observed): 500 periods for LN_COBYLA, 250 for
// the others.
TEST(Nlopt, LocalAlgorithmsConvergeOnStaticInput) {
  for (const auto& a : kLocal) {
    const int kLocalLimit = a == "LN_COBYLA" ? 500 : 250;
    const Observed o = periods_to_reach(fmt::format("{{strategy: nlopt, algorithm: {}}}", a), 0.01, 700, 64);
    std::printf("  %-14s chord < 0.01 after median %lld, worst %lld periods\n", a.c_str(),
                static_cast<long long>(o.median()), static_cast<long long>(o.worst));
    EXPECT_GT(o.worst, 0) << a << ": some start never got below 0.01";
    EXPECT_LE(o.worst, kLocalLimit) << a;
  }
}

// Global acquisition to a true chord below 0.1 from the same 64 starts:
//   box: principal, budget 400 — GN_DIRECT_L median 28, worst 100; GN_CRS2_LM median 128,
//   worst 602. Stated bounds: 250 and 1200 periods.
//   box: limits (all of +-70 V), budget 1000 — GN_DIRECT_L median 69, worst 759; GN_CRS2_LM
//   median 162, worst 1470. Stated bounds: 1500 and 3000 periods.
TEST(Nlopt, GlobalAlgorithmsAcquireOnStaticInput) {
  struct Case {
    const char* algorithm;
    const char* options;
    int limit;
  };
  for (const Case& c : {Case{"GN_DIRECT_L", "box: principal, budget: 400", 250},
                        Case{"GN_CRS2_LM", "box: principal, budget: 400", 1200},
                        Case{"GN_DIRECT_L", "budget: 1000", 1500}, Case{"GN_CRS2_LM", "budget: 1000", 3000}}) {
    const Observed o = periods_to_reach(fmt::format("{{strategy: nlopt, algorithm: {}, {}}}", c.algorithm, c.options),
                                        0.1, c.limit + 100, 64);
    std::printf("  %-12s %-28s chord < 0.1 after median %lld, worst %lld periods\n", c.algorithm, c.options,
                static_cast<long long>(o.median()), static_cast<long long>(o.worst));
    EXPECT_GT(o.worst, 0) << c.algorithm << " " << c.options << ": some start never got below 0.1";
    EXPECT_LE(o.worst, c.limit) << c.algorithm << " " << c.options;
  }
}

namespace {

std::unique_ptr<Strategy> make_nlopt(const std::string& yaml, int stages = 1, std::uint32_t trial = 0) {
  const Built<Strategy> b = registry().strategies.build("nlopt", parse_yaml(yaml, "test"), Where{"test", "strategy"});
  return b.make(TrialContext{stages, TrialClock{}, RandomStream(StreamKey{1, 0, trial, Purpose::strategy})});
}

// Readings broken in every way a real polarimeter can fail (as in test_closed_loop.cpp).
class NloptBrokenPort final : public Port {
 public:
  const Reading& measure(const Voltages& v, Phase) override {
    if (done()) {
      ++calls_after_done;
      return r_;
    }
    ++periods;
    for (int i = 0; i < v.count; ++i)
      voltages_ok = voltages_ok && std::isfinite(v[i]) && std::abs(v[i]) <= dev_.v_limit();
    voltages_ok = voltages_ok && v.count == 2;
    r_.applied = v;
    const double nan = std::nan("");
    switch (periods % 6) {
      case 0:
        r_.sop = Stokes(nan, nan, nan);
        break;
      case 1:
        r_.sop = Stokes(0, 0, 0);
        break;
      case 2:
        r_.sop = Stokes(HUGE_VAL, 0, 0);
        break;
      case 3:
        r_.sop = Stokes(1e-320, 0, 0);
        break;
      case 4:
        r_.sop = Stokes(0.2, 0.3, nan);
        break;
      default:
        r_.sop = Stokes(0, 0, 1);
        break;
    }
    r_.target = Stokes(1, 0, 0);
    r_.period = periods;
    return r_;
  }
  bool done() const override { return periods >= 600; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override { return {&s_in_, &dev_, &s_in_}; }
  void oracle_hold_path(std::span<Stokes> nodes) override { std::fill(nodes.begin(), nodes.end(), s_in_); }

  long periods = 0;
  long calls_after_done = 0;
  bool voltages_ok = true;

 private:
  Reading r_;
  Voltages v0_ = Voltages::zeros(1);
  Device dev_;
  Stokes s_in_{std::nan(""), 0, 0};
};

// A noise-free simulated plant with a perfectly known device, counting every call:
// optional target changes, an input SOP jump, and a port failure at chosen periods.
class SimPort final : public Port {
 public:
  SimPort(long periods, int stages, const Stokes& s_in, const Stokes& target)
      : periods_(periods), s_in_(s_in), target_(target), v0_(Voltages::zeros(stages)) {
    dev_ = Device(std::vector<StageParams>(static_cast<std::size_t>(stages)), 70.0);
    log.reserve(static_cast<std::size_t>(periods));
  }
  const Reading& measure(const Voltages& v, Phase phase) override {
    if (done()) {
      ++calls_after_done;
      return r_;
    }
    ++measured;
    if (measured == throw_at) throw std::runtime_error("polarimeter unplugged");
    if (measured == target_change_at) target_ = new_target;
    if (measured == jump_at) s_in_ = jump_to;
    for (int i = 0; i < v.count; ++i)
      voltages_ok = voltages_ok && std::isfinite(v[i]) && std::abs(v[i]) <= dev_.v_limit();
    voltages_ok = voltages_ok && v.count == v0_.count;
    r_.applied = dev_.saturate(v);
    r_.sop = dev_.apply(r_.applied, s_in_);
    r_.target = target_;
    r_.period = measured;
    log.push_back({r_.applied, chord_error(r_.sop, target_), phase});
    return r_;
  }
  bool done() const override { return measured >= periods_; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override { return {&s_in_, &dev_, &s_in_}; }
  void oracle_hold_path(std::span<Stokes> nodes) override { std::fill(nodes.begin(), nodes.end(), s_in_); }

  struct Row {
    Voltages v;
    double chord;
    Phase phase;
  };
  std::vector<Row> log;  // one row per period, log[k - 1] for period k
  long measured = 0;
  long calls_after_done = 0;
  bool voltages_ok = true;
  long throw_at = -1, target_change_at = -1, jump_at = -1;
  Stokes new_target{0, 1, 0}, jump_to{0, 0, 1};

 private:
  long periods_;
  Reading r_;
  Device dev_;
  Stokes s_in_, target_;
  Voltages v0_;
};

}  // namespace

TEST(Nlopt, SurvivesNanAndZeroReadingsWithFiniteVoltages) {
  for (const auto& a : kAll)
    for (const char* extra : {"", ", budget: 1", ", restart_every: 3", ", box: principal, budget: 1000, xtol: 1e-12"}) {
      NloptBrokenPort port;
      make_nlopt(fmt::format("{{algorithm: {}{}}}", a, extra))->run(port);
      EXPECT_TRUE(port.voltages_ok) << a << extra;
      EXPECT_EQ(port.periods, 600) << a << extra;
      EXPECT_EQ(port.calls_after_done, 0) << a << extra;
    }
}

// The optimizer stops cleanly when the trial ends: run() returns after exactly the
// trial's periods, done() is true, nothing is measured after, every period is a probe.
TEST(Nlopt, RunsEndExactlyAtTheLastPeriod) {
  for (const auto& a : kAll)
    for (long periods : {1L, 2L, 137L})
      for (const char* extra :
           {"budget: 1", "budget: 7", "budget: 40", "budget: 1000, xtol: 1e-12", "restart_every: 5"})
        for (int stages : {1, 2}) {
          SimPort port(periods, stages, Stokes(0, 0, 1), Stokes(1, 0, 0));
          port.target_change_at = 60;
          port.jump_at = 100;
          port.jump_to = Stokes(0.6, 0, 0.8);
          make_nlopt(fmt::format("{{algorithm: {}, {}}}", a, extra), stages)->run(port);
          const std::string what = fmt::format("{} {} periods={} stages={}", a, extra, periods, stages);
          EXPECT_TRUE(port.done()) << what;
          EXPECT_EQ(port.measured, periods) << what;
          EXPECT_EQ(port.calls_after_done, 0) << what;
          EXPECT_TRUE(port.voltages_ok) << what;
          for (const auto& row : port.log) EXPECT_EQ(row.phase, Phase::probe) << what;
        }
}

TEST(Nlopt, PortExceptionsLeaveThroughRun) {
  for (const auto& a : kAll) {
    SimPort port(500, 1, Stokes(0, 0, 1), Stokes(1, 0, 0));
    port.throw_at = 50;
    EXPECT_THROW(make_nlopt(fmt::format("{{algorithm: {}}}", a))->run(port), std::runtime_error) << a;
    EXPECT_EQ(port.measured, 50) << a;  // no measurement after the failure
  }
}

namespace {
// The index (0-based into log) of the smallest chord among log[first, last).
std::size_t best_of(const SimPort& p, std::size_t first, std::size_t last) {
  std::size_t b = first;
  for (std::size_t k = first; k < last; ++k)
    if (p.log[k].chord < p.log[b].chord) b = k;
  return b;
}
bool same_voltages(const Voltages& a, const Voltages& b) {
  for (int i = 0; i < a.count; ++i)
    if (a[i] != b[i]) return false;
  return a.count == b.count;
}
}  // namespace

// restart_every K restarts at evaluations K, 2K, ...; a target change restarts at
// once; each run starts (NLopt evaluates x0 first) from the previous run's best point.
TEST(Nlopt, RestartsOnScheduleAndTargetChangeFromTheBestPoint) {
  SimPort port(120, 1, Stokes(0, 0, 1), Stokes(1, 0, 0));
  port.target_change_at = 55;  // the reading of period 55 shows the new target
  port.new_target = Stokes(0, -1, 0);
  make_nlopt(
      "{algorithm: LN_NELDERMEAD, restart_every: 10, budget: 1000, xtol: 1e-12, restart_above: 0, unwrap: false}")
      ->run(port);
  ASSERT_EQ(port.log.size(), 120u);
  // Runs: periods 1-10, 11-20, ..., 51-55 (ended by the target change), 56-60, 61-70, ...
  struct Run {
    std::size_t first, last;  // 1-based periods of the run, inclusive; the best excludes a target-change reading
  };
  for (const Run r :
       {Run{1, 10}, Run{11, 20}, Run{21, 30}, Run{41, 50}, Run{51, 54}, Run{56, 60}, Run{61, 70}, Run{101, 110}}) {
    const std::size_t next = r.first == 51 ? 56 : r.last + 1;
    const std::size_t b = best_of(port, r.first - 1, r.last);
    EXPECT_TRUE(same_voltages(port.log[next - 1].v, port.log[b].v))
        << "the run after periods " << r.first << "-" << r.last << " starts at its best point (period " << b + 1 << ")";
  }
}

// After convergence, a disturbance of the input SOP raises the chord beyond what the
// optimizer's (tiny) moves explain: the error-rise rule restarts at once with a step
// sized by the new error, and the loop recovers. Observed: back below 0.01 after 11
// periods with the rule; 50 without it (restart_above 0: COBYLA's collapsed trust
// region has to grow back first). Stated bound: 100 periods.
TEST(Nlopt, ErrorRiseRestartsAndRecovers) {
  long recovery[2] = {0, 0};
  for (int rule = 0; rule < 2; ++rule) {
    SimPort port(1000, 1, Stokes(0, 0, 1), Stokes(1, 0, 0));
    port.jump_at = 400;
    port.jump_to = Eigen::AngleAxisd(0.3, Stokes(0.6, 0.8, 0)) * Stokes(0, 0, 1);
    make_nlopt(
        fmt::format("{{algorithm: LN_COBYLA, budget: 1000000, xtol: 1e-12, restart_above: {}}}", rule ? 0.03 : 0.0))
        ->run(port);
    ASSERT_LT(port.log[398].chord, 0.01) << "converged before the jump";
    ASSERT_GT(port.log[399].chord, 0.1) << "the jump is visible";
    for (std::size_t k = 400; k < port.log.size() && !recovery[rule]; ++k)
      if (port.log[k].chord < 0.01) recovery[rule] = static_cast<long>(k + 1 - 400);
    if (rule) {
      // The reading of period 400 fires the rule: period 401 restarts from the best point.
      EXPECT_TRUE(same_voltages(port.log[400].v, port.log[best_of(port, 0, 399)].v));
    }
  }
  std::printf("  recovery below 0.01 after the jump: %ld periods with the rule, %ld without (0 = never)\n", recovery[1],
              recovery[0]);
  EXPECT_GT(recovery[1], 0);
  EXPECT_LE(recovery[1], 100);
}

// NLopt's random generator is seeded from the trial's strategy stream before every
// run, and it is thread-local in Debian's NLopt 2.7.1: a stochastic algorithm gives
// the same trial bit for bit alone or next to other trials on other threads, and a
// different trial (stream) gives a different search.
TEST(Nlopt, StochasticAlgorithmsDependOnlyOnTheTrial) {
  for (const char* a : {"GN_CRS2_LM", "LN_PRAXIS", "GN_ESCH"}) {
    const std::string text = static_config(Stokes(0, 0, 1), Stokes(0, 1, 0), 3.0, -4.0, 2000,
                                           fmt::format("{{strategy: nlopt, algorithm: {}, box: principal}}", a));
    const ExperimentConfig cfg = parse_experiment(text, "t.yaml", registry());
    auto voltages_of = [&cfg](std::int64_t trial) {
      std::vector<double> out;
      for (const auto& row : run_trial(cfg, TrialKey{0, 0, trial}, true).trace)
        for (int i = 0; i < row.applied.count; ++i) out.push_back(row.applied[i]);
      return out;
    };
    const std::vector<double> alone = voltages_of(0);
    EXPECT_NE(alone, voltages_of(1)) << a << ": the trial's stream drives the search";
    // Four threads, each alternating trial 0 with a trial of its own, all at once.
    std::vector<std::vector<std::vector<double>>> got(4);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (int rep = 0; rep < 6; ++rep) {
          got[static_cast<std::size_t>(t)].push_back(voltages_of(0));
          voltages_of(2 + t);
        }
      });
    for (auto& th : threads) th.join();
    for (const auto& per_thread : got)
      for (const auto& v : per_thread) EXPECT_EQ(v, alone) << a;
  }
}

namespace {
long long allocations_for(const std::string& strategy, int periods, bool static_input) {
  const std::string text = static_input ? static_config(Stokes(0, 0, 1), Stokes(0, 1, 0), 5.0, -5.0, periods, strategy)
                                        : alloc_reference_config(strategy, periods);
  return trial_allocations(parse_experiment(text, "alloc.yaml", registry()));
}
}  // namespace

// The counter sees operator new only. The strategy drives NLopt's C API (no
// exceptions, no std::vector per run), so it makes no operator-new allocation per
// evaluation or per restart. NLopt's core mallocs its workspace inside every
// nlopt_optimize call — once per run — which this counter cannot see; with rare
// restarts (static input, budget 10^6) that is a fixed number per trial.
TEST(Nlopt, NoHeapAllocationPerPeriod) {
  for (const char* s : {"{strategy: nlopt}", "{strategy: nlopt, algorithm: LN_BOBYQA}",
                        "{strategy: nlopt, algorithm: LN_SBPLX, restart_every: 7}",
                        "{strategy: nlopt, algorithm: GN_CRS2_LM, box: principal}",
                        "{strategy: nlopt, algorithm: GN_DIRECT_L, budget: 400}"}) {
    for (bool static_input : {false, true}) {
      const long long short_run = allocations_for(s, 1000, static_input);
      const long long long_run = allocations_for(s, 20000, static_input);
      EXPECT_GT(short_run, 0);  // the counter works: a trial's setup allocates
      EXPECT_EQ(short_run, long_run) << s << (static_input ? " static" : " paper drift");
    }
  }
  const std::string rare =
      "{strategy: nlopt, algorithm: LN_NELDERMEAD, budget: 1000000, restart_above: 0, xtol: 1e-12}";
  EXPECT_EQ(allocations_for(rare, 1000, true), allocations_for(rare, 20000, true));
}

TEST(Nlopt, UnknownAlgorithmIsAConfigErrorListingTheValidOnes) {
  const std::string text =
      static_config(Stokes(0, 0, 1), Stokes(1, 0, 0), 0, 0, 10, "{strategy: nlopt, algorithm: LN_COBYLAA}");
  try {
    parse_experiment(text, "t.yaml", registry());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& a : kAll) EXPECT_NE(msg.find(a), std::string::npos) << a << " missing from: " << msg;
    EXPECT_NE(msg.find("algorithm"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'LN_COBYLA'"), std::string::npos) << msg;
  }
  EXPECT_THROW(parse_experiment(
                   static_config(Stokes(0, 0, 1), Stokes(1, 0, 0), 0, 0, 10, "{strategy: nlopt, algorithm: LD_MMA}"),
                   "t.yaml", registry()),
               InputError);  // gradient-based algorithms are not on offer: there is no gradient
  for (const char* bad : {"{strategy: nlopt, budget: 0}", "{strategy: nlopt, xtol: 0}", "{strategy: nlopt, step: 0}",
                          "{strategy: nlopt, box: everything}", "{strategy: nlopt, restart_above: -1}"})
    EXPECT_THROW(parse_experiment(static_config(Stokes(0, 0, 1), Stokes(1, 0, 0), 0, 0, 10, bad), "t.yaml", registry()),
                 InputError)
        << bad;
}
