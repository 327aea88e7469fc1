// Compute time per loop period of each strategy against a zero-cost environment
// (bench/zero_cost_port.hpp), per phase where a strategy has phases. One iteration is
// one period: the strategy runs one trial as long as the benchmark's iteration count,
// after a warm-up trial, so the time column is ns per period. allocs_per_period and
// loop_budget (share of the paper's 1 us hardware loop: ADC + polarimeter + DAC) as in
// bench/alloc_counter.hpp.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "app/registrations.hpp"
#include "bench/alloc_counter.hpp"
#include "bench/zero_cost_port.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/fast_sincos.hpp"
#include "framework/hardware/device.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

void run_strategy(benchmark::State& state, const std::string& name, const std::string& params, bool near) {
  const Built<Strategy> b = registry().strategies.build(name, parse_yaml(params, "bench"), Where{"bench", "strategy"});
  auto strategy = b.make(TrialContext{1, TrialClock{}, RandomStream(StreamKey{1, 0, 0, Purpose::strategy})});
  bench::ZeroCostPort warm(10000, near);
  strategy->run(warm);
  const std::int64_t periods = state.max_iterations;
  bench::ZeroCostPort port(periods, near);
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(periods)) strategy->run(port);
  const long long allocs = bench::allocations() - before;
  bench::report_period(state, allocs, static_cast<double>(periods));
}

#define STRATEGY_BENCH(id, name, params, near)                               \
  void BM_##id(benchmark::State& s) { run_strategy(s, name, params, near); } \
  BENCHMARK(BM_##id)->Unit(benchmark::kNanosecond)

STRATEGY_BENCH(HybridRotation, "hybrid", "{}", false);                  // rotation step + state estimator
STRATEGY_BENCH(HybridSgdMeasured, "hybrid", "{}", true);                // SGD with measured probes
STRATEGY_BENCH(HybridSgdOracle, "hybrid", "{gradient: oracle}", true);  // SGD on the true model
STRATEGY_BENCH(HybridSpsa, "hybrid", "{stabilizer: spsa}", true);
STRATEGY_BENCH(Sgd, "sgd", "{}", true);
STRATEGY_BENCH(Spsa, "spsa", "{}", true);
STRATEGY_BENCH(NloptCobyla, "nlopt", "{algorithm: LN_COBYLA}", true);  // per evaluation, restarts included
STRATEGY_BENCH(NloptBobyqa, "nlopt", "{algorithm: LN_BOBYQA}", true);
STRATEGY_BENCH(NloptNelderMead, "nlopt", "{algorithm: LN_NELDERMEAD}", true);
STRATEGY_BENCH(NloptSbplx, "nlopt", "{algorithm: LN_SBPLX}", true);
STRATEGY_BENCH(NloptPraxis, "nlopt", "{algorithm: LN_PRAXIS}", true);
STRATEGY_BENCH(Oracle, "oracle", "{}", true);
// state estimate + Kalman predict and update + prediction + nearest equivalent setting
STRATEGY_BENCH(Predictive, "predictive", "{latency: 0, tau: 0}", true);  // told: the steady state
STRATEGY_BENCH(PredictiveIdentifying, "predictive", "{}", true);         // identifying its loop first
STRATEGY_BENCH(PredictiveLatencyLag, "predictive", "{latency: 3, tau: 0.3e-6}", true);
STRATEGY_BENCH(Hold, "hold", "{}", true);

// The rotation-step period written as plain scalar code, as fast as we can: the same
// work as BM_HybridRotation on the same inputs (reading (0, 0, 1), target (1, 0, 0),
// the default stage; each period's voltages are the next one's, so the dependent
// chain is timed as the strategy's is) — normalize the reading, its chord error, the
// state estimate through the stage (fast_sincos), normalize it, the equatorial
// rotation onto the target (std::atan2) and the drive equations. The floor for the
// rotation step with these kernels on this machine.
[[gnu::always_inline]] inline void plain_rotation_period(const StageParams& p, double g1, double g2, double& va,
                                                         double& vc, const Eigen::Vector3d& reading,
                                                         const Eigen::Vector3d& target, double& err) {
  const double norm = reading.norm();
  const Eigen::Vector3d meas = reading / norm;
  err = (meas - target).norm();
  const double c = va - p.va_bias, d = vc - p.vc_bias;
  const double a1 = g1 * (d - c), a2 = g2 * (c + d);
  const double angle = std::sqrt(a1 * a1 + a2 * a2);
  double sn, cs;
  fast_sincos(0.5 * angle, sn, cs);
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : sn / angle;
  const Eigen::Vector3d u(-k * a1, -k * a2, 0.0);  // the inverse rotation's vector part
  const Eigen::Vector3d t = 2.0 * u.cross(meas);
  const Eigen::Vector3d s_hat = (meas + cs * t + u.cross(t)).normalized();
  const Eigen::Vector3d dd = target - s_hat;
  Eigen::Vector3d e(dd.y(), -dd.x(), 0.0);
  const double n = e.norm();
  e = n > 1e-290 ? Eigen::Vector3d(e / n) : Eigen::Vector3d(1.0, 0.0, 0.0);
  const double cc = 0.5 * (e.dot(s_hat) + e.dot(target));
  const Eigen::Vector3d p1 = s_hat - cc * e, p2 = target - cc * e;
  double theta = std::atan2(e.dot(p1.cross(p2)), p1.dot(p2));
  if (theta < 0.0) theta = -theta, e = -e;
  const double delta = theta / (2.0 * std::numbers::pi);
  const double s = 2.0 * p.v0 * delta * e.y(), cv = p.v_pi * delta * e.x();
  const double na = s - cv + p.va_bias, nc = s + cv + p.vc_bias;
  if (std::isfinite(na) && std::isfinite(nc)) va = na, vc = nc;
}

void BM_PlainRotationPeriod(benchmark::State& state) {
  const StageParams p = Device{}.stage(0);
  const double g1 = std::numbers::pi / p.v_pi, g2 = std::numbers::pi / (2.0 * p.v0);
  const Eigen::Vector3d reading(0, 0, 1), target(1, 0, 0);
  double va = 0.0, vc = 0.0, err = 0.0;
  for (auto _ : state) {
    plain_rotation_period(p, g1, g2, va, vc, reading, target, err);
    benchmark::DoNotOptimize(err);
  }
  benchmark::DoNotOptimize(va);
  bench::report_period(state, 0, static_cast<double>(state.iterations()));
}
BENCHMARK(BM_PlainRotationPeriod)->Unit(benchmark::kNanosecond);

// The oracle-gradient SGD period of BM_HybridSgdOracle written as plain scalar code:
// the four model evaluations at (va +- dd, vc), (va, vc +- dd) on the true stage and
// input in lockstep (fast_sincos), their chords to the target, the central differences
// and the paper's step; each period's voltages are the next one's. The floor for that
// period with these kernels.
void BM_PlainSgdOraclePeriod(benchmark::State& state) {
  const StageParams p = Device{}.stage(0);
  const double g1 = std::numbers::pi / p.v_pi, g2 = std::numbers::pi / (2.0 * p.v0);
  const double dd = 0.2, gain = 10.0, offset = 0.1, err = 0.05, reset = 0.9 * Device{}.v_limit();
  const Eigen::Vector3d s_in(0.6, 0.0, 0.8), target(1, 0, 0);  // as the zero-cost port's oracle
  double va = 0.0, vc = 0.0;
  for (auto _ : state) {
    const double a[4] = {va + dd, va - dd, va, va}, c[4] = {vc, vc, vc + dd, vc - dd};
    double x1[4], x2[4], angle[4], sn[4], cs[4], cost[4];
    for (int j = 0; j < 4; ++j) {
      const double cc = a[j] - p.va_bias, d = c[j] - p.vc_bias;
      x1[j] = g1 * (d - cc), x2[j] = g2 * (cc + d);
      angle[j] = std::sqrt(x1[j] * x1[j] + x2[j] * x2[j]);
    }
    for (int j = 0; j < 4; ++j) fast_sincos(0.5 * angle[j], sn[j], cs[j]);
    for (int j = 0; j < 4; ++j) {
      const double k = angle[j] < 1e-4 ? 0.5 - angle[j] * angle[j] / 48.0 : sn[j] / angle[j];
      const Eigen::Vector3d u(k * x1[j], k * x2[j], 0.0);
      const Eigen::Vector3d t = 2.0 * u.cross(s_in);
      cost[j] = (s_in + cs[j] * t + u.cross(t) - target).norm();
    }
    const double step = gain * err + offset;
    const double na = va - step * (cost[0] - cost[1]) / (2.0 * dd), nc = vc - step * (cost[2] - cost[3]) / (2.0 * dd);
    const bool inside = std::abs(na) <= reset && std::abs(nc) <= reset;  // the reset itself is rare
    if (inside && std::isfinite(na) && std::isfinite(nc)) va = na, vc = nc;
  }
  benchmark::DoNotOptimize(va);
  benchmark::DoNotOptimize(vc);
  bench::report_period(state, 0, static_cast<double>(state.iterations()));
}
BENCHMARK(BM_PlainSgdOraclePeriod)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
