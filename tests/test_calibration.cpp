// The calibration stage (framework/loop/calibration.hpp, strategies/calibrations.cpp,
// strategies/device_fit.cpp): what the fit recovers, how its error shrinks with the
// probe count, refits, the calibration's periods apart from tracking, configuration.
#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"
#include "strategies/device_fit.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;
namespace test = poltrack::test;

namespace {

constexpr const char* kDevice = "  device: {spread: {v_pi: 1, v0: 1, va_bias: 1, vc_bias: 1}}\n";

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

ExperimentConfig config(const std::string& scenario_extra, const std::string& strategies, int periods = 600,
                        int trials = 1) {
  return parse_experiment("experiment: cal\nseed: 9\ntrials: " + std::to_string(trials) +
                              "\nperiods: " + std::to_string(periods) +
                              "\nscenario:\n  drift: {plant: static, sop: random}\n  targets: {plant: fixed}\n" +
                              (scenario_extra.find("device:") == std::string::npos ? kDevice : "") + scenario_extra +
                              "strategies:\n" + strategies,
                          "cal.yaml", registry());
}

double property(const TrialResult& r, const std::string& name) {
  for (const auto& [n, v] : r.properties)
    if (n == name) return v;
  return std::nan("");
}

constexpr const char* kParams[] = {"v_pi", "v0", "va_bias", "vc_bias"};

// rms over trials of each parameter's error, stage 1.
std::array<double, 4> rms_errors(const ExperimentConfig& cfg, int strategy, int trials) {
  std::array<double, 4> sum{};
  for (int t = 0; t < trials; ++t) {
    const TrialResult r = run_trial(cfg, TrialKey{0, strategy, t}, false);
    for (int j = 0; j < 4; ++j)
      sum[j] += std::pow(property(r, std::string("calibration_") + kParams[j] + "_err_s1"), 2);
  }
  for (double& s : sum) s = std::sqrt(s / trials);
  return sum;
}

}  // namespace

// A noise-free polarimeter and a static input: every parameter to 0.1% of its value
// (of 0.1 V for a bias that small), with either design, for modules of 1 and 2 stages.
TEST(Calibration, FitRecoversTheTrueParametersNoiseFree) {
  for (const char* stages : {"",
                             "  device: {stages: [{}, {v_pi: -8, v0: 11, va_bias: 0.3, vc_bias: -0.2}], spread: "
                             "{v_pi: 1, v0: 1, va_bias: 1, vc_bias: 1}}\n"}) {
    ExperimentConfig cfg =
        config(stages,
               "  - {strategy: hybrid, calibration: {method: fit, probes: 64}}\n"
               "  - {strategy: hybrid, label: r, calibration: {method: fit, probes: 64, design: random}}\n");
    const int n = static_cast<int>(cfg.points[0].scenario.device.stages.size());
    for (int s = 0; s < 2; ++s)
      for (int t = 0; t < 5; ++t) {
        const TrialResult r = run_trial(cfg, TrialKey{0, s, t}, false);
        EXPECT_EQ(r.metrics[Metric::calibration_periods], 64.0);
        for (int k = 1; k <= n; ++k)
          for (const char* p : kParams) {
            const double err = property(r, fmt::format("calibration_{}_err_s{}", p, k));
            const double truth = property(r, fmt::format("device_{}_s{}", p, k));
            EXPECT_LE(std::abs(err), 1e-3 * std::max(std::abs(truth), 0.1))
                << n << " stages, strategy " << s << ", trial " << t << ", " << p << " of stage " << k;
          }
      }
  }
}

// With 0.25 deg of noise the rms error over 20 trials is a few mV at K = 64 and shrinks
// as the probes grow: K = 256 at most 0.7 of K = 16 for every parameter.
TEST(Calibration, NoisyFitErrorShrinksWithTheProbeCount) {
  const ExperimentConfig cfg = config("  polarimeter: {noise_deg: 0.25}\n",
                                      "  - {strategy: hold, label: k16, calibration: {method: fit, probes: 16}}\n"
                                      "  - {strategy: hold, label: k64, calibration: {method: fit, probes: 64}}\n"
                                      "  - {strategy: hold, label: k256, calibration: {method: fit, probes: 256}}\n",
                                      300);
  const auto e16 = rms_errors(cfg, 0, 20), e64 = rms_errors(cfg, 1, 20), e256 = rms_errors(cfg, 2, 20);
  for (int j = 0; j < 4; ++j) {
    EXPECT_LT(e64[j], 0.01) << kParams[j] << ": K = 64 to better than 10 mV";
    EXPECT_LT(e256[j], 0.7 * e16[j]) << kParams[j];
    EXPECT_GT(e16[j], 1e-4) << kParams[j] << ": the noise does show";
  }
}

// `none` is the scenario's true + error model, with or without the section.
TEST(Calibration, NoneIsTheScenariosErrorModel) {
  const ExperimentConfig cfg = config("  calibration: {error_mean: 0.25, error_sd: 0}\n",
                                      "  - {strategy: hybrid}\n  - {strategy: hybrid, label: n, calibration: {method: "
                                      "none}}\n");
  const TrialResult a = run_trial(cfg, TrialKey{0, 0, 0}, false), b = run_trial(cfg, TrialKey{0, 1, 0}, false);
  for (std::size_t m = 0; m < kMetricCount; ++m)  // bit for bit: NaN (no transient) equals NaN
    EXPECT_EQ(std::memcmp(&a.metrics.values[m], &b.metrics.values[m], sizeof(double)), 0) << "metric " << m;
  EXPECT_DOUBLE_EQ(a.estimated[0].v0, property(a, "device_v0_s1") + 0.25);
  EXPECT_EQ(a.metrics[Metric::calibration_periods], 0.0);
}

// The calibration's periods are not tracking periods: track_chord_mean is the mean over
// the trace's other periods (the target's own first period also excluded).
TEST(Calibration, ItsPeriodsAreReportedApartFromTracking) {
  ExperimentConfig cfg = config("", "  - {strategy: hybrid, calibration: {method: fit, probes: 40}}\n", 300);
  cfg.traces = {0};
  const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
  double sum = 0.0;
  int n = 0, cal = 0;
  for (const TraceRow& row : r.trace) {
    if (row.phase == Phase::calibration) {
      ++cal;
      continue;
    }
    if (row.period == 1) continue;
    sum += row.chord;
    ++n;
  }
  EXPECT_EQ(cal, 40);
  EXPECT_NEAR(r.metrics[Metric::track_chord_mean], sum / n, 1e-12);
  EXPECT_GT(r.metrics[Metric::chord_mean], r.metrics[Metric::track_chord_mean]) << "probes cost error";
}

// `refit` on a schedule, and when the measured chord stays high: `hold` never corrects
// a static error, so every `after` periods it is due again.
TEST(Calibration, RefitRunsOnItsScheduleAndOnAHighError) {
  const ExperimentConfig cfg =
      config("",
             "  - {strategy: hybrid, calibration: {method: refit, probes: 16, every: 200}}\n"
             "  - {strategy: hold, label: h, calibration: {method: refit, probes: 16, above: 0.05, after: 30}}\n",
             1000);
  const TrialResult every = run_trial(cfg, TrialKey{0, 0, 0}, false);
  // 16 probes + 200 strategy periods, then 16 probes + 1 back to its voltages + 200 per
  // refit: the fifth fit's probes are periods 868 to 883.
  EXPECT_EQ(property(every, "calibration_fits"), 5.0);
  EXPECT_EQ(every.metrics[Metric::calibration_periods], 80.0);
  const TrialResult high = run_trial(cfg, TrialKey{0, 1, 0}, false);
  const double fits = property(high, "calibration_fits");
  EXPECT_GE(fits, 2.0);
  EXPECT_LE(high.metrics[Metric::calibration_periods], 16.0 * fits);
  EXPECT_GT(high.metrics[Metric::calibration_periods], 16.0 * (fits - 1)) << "the last one may be cut by the end";
}

namespace {

// The calibration blocks of a trace: (first period, last period) of each run of
// calibration-phase rows.
std::vector<std::pair<std::int64_t, std::int64_t>> calibration_blocks(const TrialResult& r) {
  std::vector<std::pair<std::int64_t, std::int64_t>> blocks;
  for (std::size_t i = 0; i < r.trace.size(); ++i) {
    if (r.trace[i].phase != Phase::calibration) continue;
    if (i == 0 || r.trace[i - 1].phase != Phase::calibration)
      blocks.emplace_back(r.trace[i].period, r.trace[i].period);
    else
      blocks.back().second = r.trace[i].period;
  }
  return blocks;
}

}  // namespace

// The fit's reported residual is sqrt(sum |reading - model|^2 / K) over its probes, as
// computed here directly from the probes and the fitted stages and input SOP: noisy
// readings of 1 and 2 stage modules, with random probes.
TEST(Calibration, FitResidualIsTheRmsOverItsProbes) {
  std::mt19937_64 gen(17);
  std::normal_distribution<double> n01;
  for (int stages = 1; stages <= 2; ++stages)
    for (int rep = 0; rep < 4; ++rep) {
      std::vector<StageParams> truth, nominal;
      for (int k = 0; k < stages; ++k) {
        truth.push_back({9.0 + n01(gen), 12.0 + n01(gen), 0.5 * n01(gen), 0.5 * n01(gen)});
        nominal.push_back({9.0, 12.0, 0.0, 0.0});
      }
      const Device dev(truth, 70.0);
      const Stokes s_in = Eigen::Vector3d(n01(gen), n01(gen), n01(gen)).normalized();
      std::vector<Probe> probes;
      for (int i = 0; i < 40; ++i) {
        Voltages v = Voltages::zeros(stages);
        for (int e = 0; e < v.count; ++e) v[e] = 10.0 * std::uniform_real_distribution<double>(-1, 1)(gen);
        const Stokes m = dev.apply(v, s_in) + 0.01 * Eigen::Vector3d(n01(gen), n01(gen), n01(gen));
        probes.push_back({v, m.normalized()});
      }
      const FitResult f = fit_device(probes, nominal, 70.0, 2);
      ASSERT_TRUE(f.ok);
      const Device fitted(f.stages, 70.0);
      double sum = 0.0;
      for (const Probe& p : probes) sum += (p.reading - fitted.apply(p.applied, f.s_in)).squaredNorm();
      const double direct = std::sqrt(sum / static_cast<double>(probes.size()));
      EXPECT_NEAR(f.rms, direct, 1e-12 * direct) << stages << " stages, case " << rep;
      EXPECT_GT(direct, 0.003) << "the noise shows in the residual";
    }
}

// The grid design's probes, from the trace: every electrode on the m levels
// range (2 d / (m - 1) - 1), d = 0..m-1, m the smallest with m^(2N) >= K; no probe
// repeated; successive probes one level apart on one electrode (Gray order).
TEST(Calibration, GridProbesAreOnTheirLevelsInGrayOrder) {
  struct Case {
    int stages, probes, levels;
    double range;
  };
  for (const Case c :
       {Case{1, 64, 8, 10.0}, Case{1, 50, 8, 6.0}, Case{2, 64, 3, 10.0}, Case{2, 20, 3, 10.0}, Case{1, 1, 1, 10.0}}) {
    const std::string device =
        c.stages == 1 ? std::string(kDevice)
                      : "  device: {stages: [{}, {v_pi: -8, v0: 11}], spread: {v_pi: 1, v0: 1, va_bias: 1, "
                        "vc_bias: 1}}\n";
    ExperimentConfig cfg = config(device,
                                  fmt::format("  - {{strategy: hold, calibration: {{method: fit, probes: {}, "
                                              "range: {}}}}}\n",
                                              c.probes, c.range),
                                  100);
    cfg.traces = {0};
    const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
    std::vector<Voltages> probes;
    for (const TraceRow& row : r.trace)
      if (row.phase == Phase::calibration) probes.push_back(row.applied);
    ASSERT_EQ(probes.size(), static_cast<std::size_t>(c.probes));
    const double step = c.levels == 1 ? 0.0 : 2.0 * c.range / (c.levels - 1);
    std::set<std::vector<int>> seen;
    std::vector<int> before;
    for (const Voltages& v : probes) {
      ASSERT_EQ(v.count, 2 * c.stages);
      std::vector<int> level(static_cast<std::size_t>(v.count));
      for (int e = 0; e < v.count; ++e) {
        const double d = c.levels == 1 ? 0.0 : (v[e] + c.range) / step;
        level[static_cast<std::size_t>(e)] = static_cast<int>(std::lround(d));
        EXPECT_NEAR(d, std::round(d), 1e-9) << "electrode " << e << " at " << v[e] << " V is off the grid";
        EXPECT_GE(std::lround(d), 0);
        EXPECT_LT(std::lround(d), c.levels);
        if (c.levels == 1) {
          EXPECT_EQ(v[e], 0.0);
        }
      }
      EXPECT_TRUE(seen.insert(level).second) << "a probe repeated";
      if (!before.empty()) {
        int changed = 0, by = 0;
        for (std::size_t e = 0; e < level.size(); ++e)
          if (level[e] != before[e]) {
            ++changed;
            by = std::abs(level[e] - before[e]);
          }
        EXPECT_EQ(changed, 1);
        EXPECT_EQ(by, 1);
      }
      before = level;
    }
    // m is the smallest that holds K: (m - 1)^(2N) < K, and every level is used once K fills the grid.
    EXPECT_LT(std::pow(c.levels - 1, 2 * c.stages), c.probes);
    if (std::pow(c.levels, 2 * c.stages) == c.probes)
      for (int e = 0; e < 2 * c.stages; ++e) {
        std::set<int> used;
        for (const auto& l : seen) used.insert(l[static_cast<std::size_t>(e)]);
        EXPECT_EQ(used.size(), static_cast<std::size_t>(c.levels)) << "electrode " << e;
      }
  }
}

// `refit` on its documented schedule, from the trace: every `every` periods of the
// strategy's own (the period back to its voltages after a refit is not one of them),
// and after `after` high readings in a row.
TEST(Calibration, RefitScheduleIsItsDocumentedPeriod) {
  ExperimentConfig cfg =
      config("",
             "  - {strategy: hybrid, calibration: {method: refit, probes: 16, every: 200}}\n"
             "  - {strategy: hold, label: h, calibration: {method: refit, probes: 16, above: 0.05, after: 30}}\n",
             1000);
  cfg.traces = {0};
  for (const auto& [strategy, spacing] : {std::pair{0, 200}, std::pair{1, 30}}) {
    const TrialResult r = run_trial(cfg, TrialKey{0, strategy, 0}, true);
    const auto blocks = calibration_blocks(r);
    ASSERT_GE(blocks.size(), 3u) << "strategy " << strategy;
    EXPECT_EQ(blocks[0].first, 1);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      if (b + 1 < blocks.size() || blocks[b].second < 1000) {
        EXPECT_EQ(blocks[b].second - blocks[b].first + 1, 16) << "block " << b << " of strategy " << strategy;
      }
      if (b == 0) continue;
      // After the first fit the strategy's periods follow at once; after a refit, one hold period first.
      const std::int64_t own = blocks[b].first - blocks[b - 1].second - 1 - (b > 1 ? 1 : 0);
      EXPECT_EQ(own, spacing) << "strategy periods before block " << b << " of strategy " << strategy;
      if (b > 1) {
        const TraceRow& back = r.trace[static_cast<std::size_t>(blocks[b - 1].second)];  // periods count from 1
        EXPECT_EQ(back.period, blocks[b - 1].second + 1);
        EXPECT_EQ(back.phase, Phase::hold);
      }
    }
    EXPECT_EQ(property(r, "calibration_fits"), static_cast<double>(blocks.size()));
  }
}

TEST(Calibration, ProbeCountsCanBeSweptAndBadValuesAreNamed) {
  const ExperimentConfig cfg = config("", "  - {strategy: hybrid, calibration: {method: fit, probes: [16, 64]}}\n");
  ASSERT_EQ(cfg.points[0].strategies.size(), 2u);
  EXPECT_EQ(cfg.points[0].strategies[1].label, "hybrid[calibration.probes=64]");
  auto error = [](const std::string& strategies) -> std::string {
    try {
      config("", strategies);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string unknown = error("  - {strategy: hybrid, calibration: {method: fitt}}\n");
  EXPECT_NE(unknown.find("strategies[0].calibration.method"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'fit'"), std::string::npos) << unknown;
  const std::string zero = error("  - {strategy: hybrid, calibration: {method: fit, probes: 0}}\n");
  EXPECT_NE(zero.find("strategies[0].calibration.probes"), std::string::npos) << zero;
  const std::string refit_key = error("  - {strategy: hybrid, calibration: {method: fit, every: 10}}\n");
  EXPECT_NE(refit_key.find("every"), std::string::npos) << refit_key;
  EXPECT_NE(error("  - {strategy: hybrid, calibration: {probes: 10}}\n").find("method"), std::string::npos);
}

// A comparison figure may show a property (summary.csv gives its mean and interval):
// strategies that do not declare it are left out of that figure; an unknown name is
// refused with the valid ones.
TEST(CalibrationCli, ComparisonFigureOfAPropertyAndAnUnknownName) {
  test::TempDir dir;
  const std::string cfg =
      "experiment: calfig\nseed: 2\ntrials: 3\nperiods: 100\n"
      "render: {comparison: true, ecdf: false, speeds: false, metrics: [calibration_error_rms, chord_mean]}\n"
      "scenario:\n  drift: {plant: static, sop: random}\n  targets: {plant: fixed}\n"
      "  device: {spread: {v_pi: 1}}\n  polarimeter: {noise_deg: 0.25}\nstrategies:\n  - {strategy: hold}\n"
      "  - {strategy: hold, label: f, calibration: {method: fit, probes: [8, 16]}}\n";
  test::write_text(dir / "c.yaml", cfg);
  const test::Run ok = test::run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(
      std::filesystem::exists(dir / "out/figures/comparison-default-f.calibration.probes-calibration_error_rms.png"))
      << ok.out;
  std::string bad = cfg;
  bad.replace(bad.find("calibration_error_rms"), 21, "calibration_eror_rms");
  test::write_text(dir / "bad.yaml", bad);
  const test::Run refused = test::run_poltrack("run bad.yaml --out out2 --quiet", dir.path());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("bad.yaml:5:"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("render.metrics"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));
}
