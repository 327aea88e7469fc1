// The hand-fused loop of the reference scenario (bench/fused_reference_loop.hpp), the
// baseline of the closed-loop benchmarks, must run the same physics as the framework:
// over the reproduction's 200 trials x 1000 periods its statistics agree with the
// framework's (and with the published mean chord 0.0813 +- 0.0007 of
// results/paper/summary.csv) within the sampling error. Its random streams are laid
// out as the framework's, so it also reproduces the framework's trials one by one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/registrations.hpp"
#include "bench/fused_reference_loop.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"

using namespace poltrack;

namespace {

struct Sample {
  double mean = 0, se = 0;
};
Sample sample(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}

}  // namespace

TEST(FusedBaseline, SameStatisticsAsTheFramework) {
  const Registry reg = make_registry();
  ExperimentConfig cfg = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", reg);
  cfg.points.resize(1);  // reproduction: hybrid with oracle gradient, noise-free
  ASSERT_EQ(cfg.trials, 200);
  ASSERT_EQ(cfg.points[0].clock.periods, 1000);

  struct Compared {
    const char* name;
    Metric metric;
    double (*fused)(const fused::Stats&);
    std::vector<double> fw, fu;
  };
  std::vector<Compared> rows = {
      {"chord_mean", Metric::chord_mean, [](const fused::Stats& s) { return s.chord_mean; }, {}, {}},
      {"chord_p50", Metric::chord_p50, [](const fused::Stats& s) { return s.chord_p50; }, {}, {}},
      {"track_chord_p99", Metric::track_chord_p99, [](const fused::Stats& s) { return s.track_chord_p99; }, {}, {}},
      {"angle_mean", Metric::angle_mean, [](const fused::Stats& s) { return s.angle_mean; }, {}, {}},
      {"penalty_db_mean", Metric::penalty_db_mean, [](const fused::Stats& s) { return s.penalty_db_mean; }, {}, {}},
      {"frac_chord_gt_0p1",
       Metric::frac_chord_gt_0p1,
       [](const fused::Stats& s) { return s.frac_chord_gt_0p1; },
       {},
       {}},
      {"target_changes",
       Metric::target_changes,
       [](const fused::Stats& s) { return static_cast<double>(s.target_changes); },
       {},
       {}},
      {"recover_0p1_mean", Metric::recover1_mean, [](const fused::Stats& s) { return s.recover_0p1_mean; }, {}, {}},
      {"rotation_periods",
       Metric::rotation_periods,
       [](const fused::Stats& s) { return static_cast<double>(s.rotation_periods); },
       {},
       {}},
      {"sgd_periods",
       Metric::sgd_periods,
       [](const fused::Stats& s) { return static_cast<double>(s.sgd_periods); },
       {},
       {}},
      {"v_max", Metric::v_max, [](const fused::Stats& s) { return s.v_max; }, {}, {}},
      {"jump_periods",
       Metric::jump_periods,
       [](const fused::Stats& s) { return static_cast<double>(s.jump_periods); },
       {},
       {}},
      {"clipped_periods",
       Metric::clipped_periods,
       [](const fused::Stats& s) { return static_cast<double>(s.clipped_periods); },
       {},
       {}},
  };
  int same_trials = 0;
  for (std::int64_t t = 0; t < cfg.trials; ++t) {
    const TrialResult r = run_trial(cfg, TrialKey{0, 0, t});
    const fused::Stats s = fused::run_trial(cfg.seed, static_cast<std::uint32_t>(t), 1000);
    for (Compared& c : rows) {
      c.fw.push_back(r.metrics[c.metric]);
      c.fu.push_back(c.fused(s));
    }
    if (std::abs(r.metrics[Metric::chord_mean] - s.chord_mean) < 1e-9 &&
        r.metrics[Metric::rotation_periods] == static_cast<double>(s.rotation_periods) &&
        r.histograms.chord.counts() == s.chord_hist && r.histograms.after_change[0].counts() == s.recover_0p1_hist)
      ++same_trials;
  }
  for (const Compared& c : rows) {
    const Sample fw = sample(c.fw), fu = sample(c.fu);
    EXPECT_LE(std::abs(fu.mean - fw.mean), 4.0 * std::hypot(fu.se, fw.se) + 1e-12)
        << c.name << ": fused " << fu.mean << " +- " << fu.se << ", framework " << fw.mean << " +- " << fw.se;
  }
  // The published reproduction: 0.08126 with a 95% CI half-width of 0.00074 (200 trials).
  const Sample fu = sample(rows[0].fu);
  EXPECT_LE(std::abs(fu.mean - 0.08126), 4.0 * std::hypot(fu.se, 0.00074 / 1.972)) << fu.mean;
  // Same streams, same physics: the trials themselves agree (all 200 when written; a
  // change of the framework's arithmetic may flip a threshold decision in a few).
  EXPECT_GE(same_trials, 190) << same_trials << " of 200 trials identical";
}

// The honest variant (measured gradient, 0.25 deg noise): the same statistics as the
// framework's point 1 of experiments/paper.yaml, and its published 0.1215 +- 0.0007.
TEST(FusedBaseline, HonestVariantSameStatisticsAsTheFramework) {
  const Registry reg = make_registry();
  const ExperimentConfig cfg = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", reg);
  ASSERT_EQ(cfg.points.size(), 2u);
  ASSERT_EQ(cfg.points[1].variant, "honest");
  std::vector<double> fw_chord, fu_chord, fw_probe, fu_probe, fw_rot, fu_rot, fw_frac, fu_frac;
  int same_trials = 0;
  for (std::int64_t t = 0; t < cfg.trials; ++t) {
    const TrialResult r = run_trial(cfg, TrialKey{1, 0, t});
    const fused::Stats s = fused::run_trial(cfg.seed, static_cast<std::uint32_t>(t), 1000, fused::Variant::honest);
    fw_chord.push_back(r.metrics[Metric::chord_mean]);
    fu_chord.push_back(s.chord_mean);
    fw_probe.push_back(r.metrics[Metric::probe_periods]);
    fu_probe.push_back(static_cast<double>(s.probe_periods));
    fw_rot.push_back(r.metrics[Metric::rotation_periods]);
    fu_rot.push_back(static_cast<double>(s.rotation_periods));
    fw_frac.push_back(r.metrics[Metric::frac_chord_gt_0p1]);
    fu_frac.push_back(s.frac_chord_gt_0p1);
    if (std::abs(r.metrics[Metric::chord_mean] - s.chord_mean) < 1e-9 &&
        r.metrics[Metric::probe_periods] == static_cast<double>(s.probe_periods))
      ++same_trials;
  }
  const std::pair<const char*, std::pair<std::vector<double>*, std::vector<double>*>> rows[] = {
      {"chord_mean", {&fw_chord, &fu_chord}},
      {"probe_periods", {&fw_probe, &fu_probe}},
      {"rotation_periods", {&fw_rot, &fu_rot}},
      {"frac_chord_gt_0p1", {&fw_frac, &fu_frac}}};
  for (const auto& [name, v] : rows) {
    const Sample fw = sample(*v.first), fu = sample(*v.second);
    EXPECT_LE(std::abs(fu.mean - fw.mean), 4.0 * std::hypot(fu.se, fw.se) + 1e-12)
        << name << ": fused " << fu.mean << " +- " << fu.se << ", framework " << fw.mean << " +- " << fw.se;
  }
  const Sample fu = sample(fu_chord);
  EXPECT_LE(std::abs(fu.mean - 0.12154), 4.0 * std::hypot(fu.se, 0.00069 / 1.972)) << fu.mean;
  // The same streams: most trials come out identical (the rotation step's arithmetic
  // differs in its last bits, which may flip a threshold decision in a few).
  EXPECT_GE(same_trials, 190) << same_trials << " of 200 trials identical";
}
