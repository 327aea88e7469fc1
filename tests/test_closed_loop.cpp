#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/engine/runner.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/fake_ports.hpp"
#include "tests/random_cases.hpp"

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // malloc-backed new, free-backed delete: consistent
// Counts every heap allocation in this test binary, to prove the loop makes none per period.
std::atomic<long long> g_allocations{0};  // declared in alloc_counter.hpp
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too, or a sanitizer's own would pair its new with this free.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using namespace poltrack;
using test::random_sop;

namespace {
const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::string sop_text(const Stokes& s) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", s.x(), s.y(), s.z()); }

// A static input, a fixed target, a perfectly calibrated device.
std::string static_config(const Stokes& s_in, const Stokes& target, const std::string& strategy) {
  return fmt::format(
      "experiment: loop\nseed: 3\ntrials: 1\nperiods: 30\ntraces: [0]\n"
      "scenario:\n  start_sop: {}\n  drift: {{plant: static}}\n"
      "  targets: {{plant: fixed, state: {}}}\n"
      "  calibration: {{error_mean: 0, error_sd: 0}}\n"
      "strategies:\n  - {}\n",
      sop_text(s_in), sop_text(target), strategy);
}

std::unique_ptr<Strategy> make_strategy(const std::string& yaml, int stages = 1) {
  const Built<Strategy> b = registry().strategies.build("hybrid", parse_yaml(yaml, "test"), Where{"test", "strategy"});
  return b.make(TrialContext{stages, TrialClock{}, RandomStream(StreamKey{1, 0, 0, Purpose::strategy})});
}
}  // namespace

TEST(ClosedLoop, OneRotationStepLandsWithTrueParameters) {
  std::mt19937_64 gen(11);
  for (int i = 0; i < 200; ++i) {
    Stokes s = random_sop(gen), t = random_sop(gen);
    if (i == 0) s = Stokes(0, 0, 1), t = Stokes(0, 0, -1);  // pole to pole
    if (i == 1) s = Stokes(0, 0, 1), t = Stokes(0, 0, 1);
    if (i == 2) s = Stokes(0.6, 0, 0.8), t = Stokes(0.6, 0, -0.8);
    for (const char* gradient : {"oracle", "measured"}) {
      const ExperimentConfig cfg =
          parse_experiment(static_config(s, t, fmt::format("{{strategy: hybrid, gradient: {}, eps: 0}}", gradient)),
                           "t.yaml", registry());
      const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
      ASSERT_EQ(r.trace.size(), 30u);
      // Period 1 reads the initial voltages; period 2 holds the rotation step's setting.
      EXPECT_EQ(r.trace[1].phase, Phase::rotation);
      EXPECT_LT(r.trace[1].chord, 1e-9) << i << " " << gradient;
    }
  }
}

TEST(ClosedLoop, ConvergesAndStaysWithCalibrationError) {
  // With the reference calibration error one rotation step gets close and SGD
  // (oracle gradient) finishes the job on a static input.
  std::string text = static_config(Stokes(0, 0, 1), Stokes(0, 1, 0), "{strategy: hybrid, gradient: oracle}");
  text.replace(text.find("error_mean: 0, error_sd: 0"), 26, "error_mean: -0.05, error_sd: 0.1");
  const ExperimentConfig cfg = parse_experiment(text, "t.yaml", registry());
  const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
  EXPECT_LT(r.trace.back().chord, 0.01);
  EXPECT_TRUE(r.oracle_used);
}

TEST(ClosedLoop, HybridEmitsFiniteVoltagesForBrokenReadings) {
  for (const char* opts : {"{gradient: measured}", "{gradient: oracle}", "{gradient: measured, eps: 0}",
                           "{gradient: measured, eps: 10}", "{gradient: measured, m: 3}"}) {
    test::BrokenPort port(600);
    make_strategy(opts)->run(port);
    EXPECT_TRUE(port.all_finite_voltages) << opts;
    EXPECT_EQ(port.measured, 600) << opts;  // returned exactly when the trial ended
  }
}

std::string alloc_reference_config(const std::string& strategy, int periods) {
  return fmt::format(
      "experiment: alloc\nseed: 5\ntrials: 1\nperiods: {}\n"
      "scenario:\n  drift: {{plant: paper_arcs}}\n  targets: {{plant: switching}}\n"
      "  polarimeter: {{noise_deg: 0.25}}\n"
      "strategies:\n  - {}\n",
      periods, strategy);
}

long long trial_allocations(const ExperimentConfig& cfg) {
  run_trial(cfg, TrialKey{0, 0, 0});  // warm up lazily built statics
  const long long before = g_allocations.load();
  run_trial(cfg, TrialKey{0, 0, 0});
  return g_allocations.load() - before;
}

namespace {
long long allocations_for(const std::string& strategy, int periods) {
  return trial_allocations(parse_experiment(alloc_reference_config(strategy, periods), "alloc.yaml", registry()));
}
}  // namespace

TEST(ClosedLoop, NoHeapAllocationPerPeriod) {
  for (const char* s : {"{strategy: hybrid, gradient: oracle}", "{strategy: hybrid, gradient: measured}"}) {
    const long long short_run = allocations_for(s, 1000);
    const long long long_run = allocations_for(s, 20000);
    EXPECT_GT(short_run, 0);  // the counter works: a trial's setup allocates
    EXPECT_EQ(short_run, long_run) << s;
  }
}
