// Cost of the pieces of one loop period, each in ns per call:
//   BM_DeviceForward/<stages>   Device::apply: voltages -> output SOP for an input SOP
//                               (the stage equations of docs/design.md §2, R_N ... R_1 s_in)
//   BM_DeviceInvert/<stages>    Device::invert: the state estimator s_in = R(v)^-1 s_out
//   BM_DeviceInverse/<stages>   voltages for a wanted rotation (strategies/rotation_step.hpp,
//                               the hybrid's rotation step after its state estimate): the
//                               later stages' rotation at their held voltages, then
//                               equatorial_rotation + Device::drive_rotation on stage 1
//   BM_DeviceDrive/<stages>     Device::drive (alpha, delta) -> (Va, Vc) on every stage
//   BM_Polarimeter/ideal|noisy  Polarimeter::read, noise 0 and 0.25 deg
//   BM_DeviceModel/<kind>/<stages>  one period of the trial's device (the built-in linbo3
//                               model): command (limits, DAC) + advance (lag, bias drift) +
//                               output; ideal: no flaw; flaws: 14-bit DAC, tau = 0.3 us,
//                               bias drift 1 V/sqrt(s); dac, lag, drift: one of them alone;
//                               s_per_stage is the time divided by the stages; pure: the
//                               clamp and Device::apply alone, the bar for ideal
//   BM_PolarimeterMeasure/flaws Polarimeter::measure with every flaw on: latency 3,
//                               0.5 deg misalignment, 0.25 deg noise, DOP 0.95, 14-bit ADC,
//                               1% random loss
//   BM_CalibrationFit/<K>       the calibration fit of one stage and the input SOP from K
//                               probes read with 0.25 deg noise (strategies/device_fit.hpp):
//                               CPU time per calibration; evaluations of the cost per fit
//   BM_DriftAdvance/<plant>     Drift::advance, one period, every registered drift plant
//   BM_TargetAdvance/<plant>    TargetSchedule::advance, every registered target schedule
// Plants run with their defaults (`poltrack list`), created from the registry, so a plant
// added there gets its benchmark. Where a call's output can feed the next call (SOPs,
// plant state), it does: the time is the latency of a dependent chain, as in a loop.
// Each call counts allocations (allocs_per_call, or allocs_per_period for the plants)
// and its share of the paper's 1 us loop (loop_budget).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <random>

#include "app/registrations.hpp"
#include "bench/alloc_counter.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/rotation.hpp"
#include "framework/hardware/device.hpp"
#include "framework/hardware/device_model.hpp"
#include "framework/hardware/polarimeter.hpp"
#include "strategies/device_fit.hpp"
#include "strategies/rotation_step.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

constexpr std::size_t kTable = 256;  // inputs cycled through, so no call sees constant inputs

struct Inputs {
  std::vector<Voltages> v;              // electrode voltages in [-20, 20] V
  std::vector<Stokes> from, to;         // random unit SOPs
  std::vector<EquatorialRotation> rot;  // rotations from[i] -> to[i]
};

Inputs inputs(int stages) {
  std::mt19937_64 g(17);
  std::uniform_real_distribution<double> volt(-20.0, 20.0);
  std::normal_distribution<double> n;
  Inputs in;
  for (std::size_t i = 0; i < kTable; ++i) {
    Voltages v = Voltages::zeros(stages);
    for (int k = 0; k < v.count; ++k) v[k] = volt(g);
    in.v.push_back(v);
    in.from.push_back(Stokes(n(g), n(g), n(g)).normalized());
    in.to.push_back(Stokes(n(g), n(g), n(g)).normalized());
    in.rot.push_back(equatorial_rotation(in.from.back(), in.to.back()));
  }
  return in;
}

Device device(int stages) {
  std::vector<StageParams> p(static_cast<std::size_t>(stages));
  for (int k = 0; k < stages; ++k) p[static_cast<std::size_t>(k)].v_pi -= 0.3 * k;  // stages differ
  return Device(std::move(p), 70.0);
}

// Runs `call(i)` per iteration after a warm-up, counting allocations in the timed loop.
template <class Call>
void per_call(benchmark::State& state, Call&& call, bool per_period = false) {
  for (std::size_t i = 0; i < 1000; ++i) call(i);
  std::size_t i = 0;
  const long long before = bench::allocations();
  for (auto _ : state) call(i++);
  const long long allocs = bench::allocations() - before;
  const double n = static_cast<double>(state.iterations());
  per_period ? bench::report_period(state, allocs, n) : bench::report_call(state, allocs, n);
}

// A chain of `op` (Device::apply or Device::invert) over the table's voltages.
void device_chain(benchmark::State& state, Stokes (Device::*op)(const Voltages&, const Stokes&) const) {
  const int stages = static_cast<int>(state.range(0));
  const Device dev = device(stages);
  const Inputs in = inputs(stages);
  Stokes s = in.from[0];
  per_call(state, [&](std::size_t i) {
    s = (dev.*op)(in.v[i % kTable], s);
    benchmark::DoNotOptimize(s);
  });
}
void BM_DeviceForward(benchmark::State& state) { device_chain(state, &Device::apply); }
void BM_DeviceInvert(benchmark::State& state) { device_chain(state, &Device::invert); }
BENCHMARK(BM_DeviceForward)->Arg(1)->Arg(2)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_DeviceInvert)->Arg(1)->Arg(2)->Unit(benchmark::kNanosecond);

void BM_DeviceInverse(benchmark::State& state) {
  const int stages = static_cast<int>(state.range(0));
  const Device dev = device(stages);
  const Inputs in = inputs(stages);
  Voltages v = Voltages::zeros(stages);
  per_call(state, [&](std::size_t i) {
    v = rotation_step(dev, in.v[i % kTable], in.from[i % kTable], in.to[i % kTable]);
    benchmark::DoNotOptimize(v);
  });
}
BENCHMARK(BM_DeviceInverse)->Arg(1)->Arg(2)->Unit(benchmark::kNanosecond);

void BM_DeviceDrive(benchmark::State& state) {
  const int stages = static_cast<int>(state.range(0));
  const Device dev = device(stages);
  const Inputs in = inputs(stages);
  Voltages v = Voltages::zeros(stages);
  per_call(state, [&](std::size_t i) {
    const EquatorialRotation& r = in.rot[i % kTable];
    for (int k = 0; k < stages; ++k) dev.drive(k, r.alpha(), r.delta(), v);
    benchmark::DoNotOptimize(v);
  });
}
BENCHMARK(BM_DeviceDrive)->Arg(1)->Arg(2)->Unit(benchmark::kNanosecond);

void polarimeter(benchmark::State& state, double noise) {
  const Polarimeter p(PolarimeterOptions{noise});
  RandomStream rng(StreamKey{1, 0, 0, Purpose::polarimeter});
  Stokes s(0.6, 0.0, 0.8);
  per_call(state, [&](std::size_t) {
    s = p.read(s, rng);
    benchmark::DoNotOptimize(s);
  });
}
void BM_PolarimeterIdeal(benchmark::State& state) { polarimeter(state, 0.0); }
void BM_PolarimeterNoisy(benchmark::State& state) { polarimeter(state, 0.25 * 3.14159265358979323846 / 180.0); }
BENCHMARK(BM_PolarimeterIdeal)->Name("BM_Polarimeter/ideal")->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PolarimeterNoisy)->Name("BM_Polarimeter/noisy_0.25deg")->Unit(benchmark::kNanosecond);

void device_model(benchmark::State& state, const std::string& params) {
  const int stages = static_cast<int>(state.range(0));
  DeviceOptions o;
  const Device d = device(stages);
  o.stages.clear();
  for (int k = 0; k < stages; ++k) o.stages.push_back(d.stage(k));
  DeviceModelContext ctx;
  ctx.rng = RandomStream(StreamKey{1, 0, 0, Purpose::device});
  ctx.stages = draw_stages(o, ctx.rng);
  ctx.initial = Voltages::zeros(stages);
  const auto model =
      registry().devices.build("linbo3", parse_yaml(params, "bench"), Where{"bench", "device"}).make(ctx);
  DeviceModel& m = *model;
  const Inputs in = inputs(stages);
  Stokes s = in.from[0];
  per_call(state, [&](std::size_t i) {
    bool clipped = false;
    if (m.pure()) {  // as the environment drives it
      m.take_clamped(in.v[i % kTable], clipped);
    } else {
      const Voltages dac = m.command(in.v[i % kTable], clipped);
      m.advance(dac);
    }
    s = m.output(s);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(clipped);
  });
  state.counters["s_per_stage"] =
      benchmark::Counter(stages, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
// The same period as the pure function the loop ran before device models: clamp to
// the range (counting a clip), then Device::apply — the bar for `ideal`.
void BM_DevicePure(benchmark::State& state) {
  const int stages = static_cast<int>(state.range(0));
  const Device dev = device(stages);
  const Inputs in = inputs(stages);
  Stokes s = in.from[0];
  per_call(state, [&](std::size_t i) {
    const Voltages& v = in.v[i % kTable];
    const Voltages held = dev.saturate(v);
    bool clipped = false;
    for (int k = 0; k < v.count; ++k) clipped = clipped || held[k] != v[k];
    s = dev.apply(held, s);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(clipped);
  });
  state.counters["s_per_stage"] =
      benchmark::Counter(stages, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DevicePure)->Name("BM_DeviceModel/pure")->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kNanosecond);
void BM_DeviceModelIdeal(benchmark::State& state) { device_model(state, "{}"); }
void BM_DeviceModelFlaws(benchmark::State& state) {
  device_model(state, "{dac_bits: 14, tau: 0.3e-6, bias_drift: 1.0}");
}
// Each flaw alone, for where the time of `flaws` goes.
void BM_DeviceModelDac(benchmark::State& state) { device_model(state, "{dac_bits: 14}"); }
void BM_DeviceModelLag(benchmark::State& state) { device_model(state, "{tau: 0.3e-6}"); }
void BM_DeviceModelDrift(benchmark::State& state) { device_model(state, "{bias_drift: 1.0}"); }
BENCHMARK(BM_DeviceModelIdeal)->Name("BM_DeviceModel/ideal")->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_DeviceModelFlaws)->Name("BM_DeviceModel/flaws")->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_DeviceModelDac)->Name("BM_DeviceModel/dac")->Arg(4)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_DeviceModelLag)->Name("BM_DeviceModel/lag")->Arg(4)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_DeviceModelDrift)->Name("BM_DeviceModel/drift")->Arg(4)->Unit(benchmark::kNanosecond);

void BM_PolarimeterMeasureFlaws(benchmark::State& state) {
  PolarimeterOptions o;
  o.latency = 3;
  o.misalignment = 0.5 * 3.14159265358979323846 / 180.0;
  o.misalignment_axis = Stokes(1, 1, 1).normalized();
  o.noise = 0.25 * 3.14159265358979323846 / 180.0;
  o.dop = 0.95;
  o.adc_bits = 14;
  o.loss = 0.01;
  Polarimeter p(o);
  p.start(Stokes(0, 0, 1));
  RandomStream rng(StreamKey{1, 0, 0, Purpose::polarimeter});
  const Inputs in = inputs(1);
  std::int64_t k = 0;
  per_call(state, [&](std::size_t i) {
    Stokes out;
    const bool valid = p.measure(++k, in.from[i % kTable], rng, out);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(valid);
  });
}
BENCHMARK(BM_PolarimeterMeasureFlaws)->Name("BM_PolarimeterMeasure/flaws")->Unit(benchmark::kNanosecond);

void BM_CalibrationFit(benchmark::State& state) {
  const auto K = static_cast<std::size_t>(state.range(0));
  const std::vector<StageParams> nominal{StageParams{}};
  const Device truth({StageParams{-10.9, 9.2, -0.1, 0.8}}, 70.0);
  const Polarimeter pol(PolarimeterOptions{0.25 * 3.14159265358979323846 / 180.0});
  RandomStream rng(StreamKey{1, 0, 0, Purpose::polarimeter});
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> volt(-10.0, 10.0);
  const Stokes s_in = Stokes(0.3, -0.5, 0.8).normalized();
  std::vector<Probe> probes;
  for (std::size_t i = 0; i < K; ++i) {
    Voltages v = Voltages::zeros(1);
    v[0] = volt(g);
    v[1] = volt(g);
    probes.push_back({v, pol.read(truth.apply(v, s_in), rng).normalized()});
  }
  double evaluations = 0.0;
  for (auto _ : state) {
    const FitResult f = fit_device(probes, nominal, 70.0, 4);
    evaluations = static_cast<double>(f.evaluations);
    benchmark::DoNotOptimize(f.stages.data());
  }
  state.counters["evaluations"] = evaluations;
  state.counters["periods"] = static_cast<double>(K);
}
BENCHMARK(BM_CalibrationFit)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);

// A plant from the registry with its defaults — but for a plant that has none for a
// required option: `replay` plays the shipped recording at the rate of the plants
// experiment, looping (experiments/plants.yaml).
template <class Product>
std::unique_ptr<Product> make_plant(const Plugin<Product>& plugin, Purpose purpose) {
  TrialContext ctx;
  ctx.rng = RandomStream(StreamKey{1, 0, 0, purpose});
  const Where w{"bench", "plant"};
  if (plugin.name == "replay") {
    const Tree params = parse_yaml(
        "{file: '" POLTRACK_SOURCE_DIR "/experiments/data/fiber_drift.csv', time_scale: 1.0e4, loop: true}", "bench");
    return plugin.build(entries_of(params, w), w, params.mark()).make(ctx);
  }
  return plugin.build({}, w, Mark{}).make(ctx);
}

void drift_advance(benchmark::State& state, const Plugin<Drift>& plugin) {
  std::unique_ptr<Drift> drift;
  try {
    drift = make_plant(plugin, Purpose::drift);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());  // a plant without usable defaults
    return;
  }
  std::int64_t k = 0;
  per_call(
      state,
      [&](std::size_t) {
        Stokes s = drift->advance(++k);
        benchmark::DoNotOptimize(s);
      },
      true);
}

void target_advance(benchmark::State& state, const Plugin<TargetSchedule>& plugin) {
  std::unique_ptr<TargetSchedule> targets;
  try {
    targets = make_plant(plugin, Purpose::targets);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::int64_t k = 0;
  per_call(
      state,
      [&](std::size_t) {
        Stokes t = targets->advance(++k);
        benchmark::DoNotOptimize(t);
      },
      true);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const auto& [name, plugin] : registry().drifts.all())
    benchmark::RegisterBenchmark(fmt::format("BM_DriftAdvance/{}", name).c_str(), [&plugin](benchmark::State& s) {
      drift_advance(s, plugin);
    })->Unit(benchmark::kNanosecond);
  for (const auto& [name, plugin] : registry().targets.all())
    benchmark::RegisterBenchmark(fmt::format("BM_TargetAdvance/{}", name).c_str(), [&plugin](benchmark::State& s) {
      target_advance(s, plugin);
    })->Unit(benchmark::kNanosecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
