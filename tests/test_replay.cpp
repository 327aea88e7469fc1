// The `replay` drift and target schedule (docs/design.md §9): playback of a measured
// SOP series by slerp at the control instants, its time scale, offset, loop and
// random start, the path resolution and content hash at configuration, and the
// shipped recordings of experiments/data/.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "plants/sop_playback.hpp"
#include "plants/sop_speed.hpp"
#include "tests/plant_support.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;

namespace {

const Registry& registry() { return test::builtin_registry(); }

TrialContext context(std::uint32_t trial, std::int64_t periods, double period_s) {
  return test::drift_context(44, trial, periods, period_s);
}

std::string csv_of(const SopSeries& s) {
  std::string out = "t,s1,s2,s3\n";
  for (std::size_t i = 0; i < s.t.size(); ++i)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t[i], s.s[i].x(), s.s[i].y(), s.s[i].z());
  return out;
}

// n random unit SOPs at increasing random times from t0.
SopSeries random_series(std::mt19937_64& g, int n, double t0 = 0.0) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> gap(0.1, 1.0);
  SopSeries s;
  double t = t0;
  for (int i = 0; i < n; ++i) {
    const double x = normal(g), y = normal(g), z = normal(g);
    s.t.push_back(t);
    s.s.push_back(Stokes(x, y, z).normalized());
    t += gap(g);
  }
  s.format = "csv";
  return s;
}

std::shared_ptr<const SopTrack> track_of(const SopSeries& s) { return std::make_shared<const SopTrack>(s); }

}  // namespace

// At every sample time the playback is the sample; between two it moves along their
// great circle at constant angular speed (slerp), and stays a unit vector — on random
// series, with consecutive samples also equal and antipodal.
TEST(Replay, SlerpPassesThroughTheSamplesAtConstantSpeed) {
  std::mt19937_64 g(3);
  for (int rep = 0; rep < 20; ++rep) {
    SopSeries s = random_series(g, 30, 5.0);
    s.s[7] = s.s[6];     // no move
    s.s[12] = -s.s[11];  // half a turn
    const auto track = track_of(s);
    SopPlayback p(track, PlaybackOptions{}, 0.0);
    for (std::size_t i = 0; i + 1 < s.t.size(); ++i) {
      const double t = s.t[i] - s.t[0];
      const double dt = s.t[i + 1] - s.t[i];
      EXPECT_LT((p.at(t) - s.s[i]).norm(), 1e-12) << "sample " << i;
      const Stokes q1 = p.at(t + 0.25 * dt), q2 = p.at(t + 0.5 * dt), q3 = p.at(t + 0.75 * dt);
      const double omega = SopSpeed::angle_between(s.s[i], s.s[i + 1]);
      for (const Stokes& q : {q1, q2, q3}) ASSERT_NEAR(q.norm(), 1.0, 1e-15);
      EXPECT_NEAR(SopSpeed::angle_between(s.s[i], q1), 0.25 * omega, 1e-9) << "segment " << i;
      EXPECT_NEAR(SopSpeed::angle_between(q1, q2), 0.25 * omega, 1e-9) << "segment " << i;
      EXPECT_NEAR(SopSpeed::angle_between(q3, s.s[i + 1]), 0.25 * omega, 1e-9) << "segment " << i;
    }
  }
}

// u = t_0 + offset + time_scale t; without a loop the last sample is held (and the
// held calls counted), with one the series starts again after one round — its span
// plus the mean interval, the closing segment carrying the last sample to the first.
TEST(Replay, TimeScaleOffsetLoopAndHold) {
  std::mt19937_64 g(4);
  const SopSeries s = random_series(g, 11);
  const auto track = track_of(s);
  SopPlayback scaled(track, PlaybackOptions{1000.0, s.t[2] - s.t[0], false}, 0.0);
  EXPECT_LT((scaled.at((s.t[5] - s.t[2]) / 1000.0) - s.s[5]).norm(), 1e-12);
  EXPECT_LT((scaled.at(1.0) - s.s.back()).norm(), 1e-15);
  EXPECT_EQ(scaled.held(), 1);
  const double span = s.t.back() - s.t.front();
  const double round = span + span / 10.0;
  EXPECT_DOUBLE_EQ(track->duration(), round);
  SopPlayback looped(track, PlaybackOptions{1.0, 0.0, true}, 0.0);
  EXPECT_LT((looped.at(s.t[3] - s.t[0]) - s.s[3]).norm(), 1e-12);
  EXPECT_LT((looped.at(span + 0.5 * span / 10.0) - track->at(10, 0.5)).norm(), 1e-12);  // closing
  EXPECT_LT((looped.at(2 * round + s.t[4] - s.t[0]) - s.s[4]).norm(), 1e-9);
  EXPECT_EQ(looped.held(), 0);
}

// Through the registry: period k plays file time t_0 + time_scale k T; `start: random`
// gives each trial its own offset, the same on every replay of the trial; the drift
// reports its held periods. The target schedule plays the same way.
TEST(Replay, DriftAndTargetsPlayTheFileAtTheControlInstants) {
  test::TempDir dir;
  std::mt19937_64 g(5);
  const SopSeries s = random_series(g, 50);
  test::write_text(dir / "sops.csv", csv_of(s));
  const std::string file = (dir / "sops.csv").string();
  auto drift = registry().drifts.build("replay", parse_yaml(fmt::format("{{file: '{}', time_scale: 1e5}}", file), "t"),
                                       Where{"t", "drift"});
  auto d = drift.make(context(0, 100, 1e-6));
  for (std::int64_t k = 1; k <= 40; ++k) {
    const double u = 1e5 * static_cast<double>(k) * 1e-6;
    const auto i = static_cast<std::size_t>(std::upper_bound(s.t.begin(), s.t.end(), u) - s.t.begin()) - 1;
    const Stokes got = d->advance(k);
    const double f = (u - s.t[i]) / (s.t[i + 1] - s.t[i]);
    const double omega = SopSpeed::angle_between(s.s[i], s.s[i + 1]);
    EXPECT_NEAR(SopSpeed::angle_between(s.s[i], got), f * omega, 1e-9) << k;
  }
  auto targets =
      registry().targets.build("replay", parse_yaml(fmt::format("{{file: '{}'}}", file), "t"), Where{"t", "targets"});
  EXPECT_LT((targets.make(context(0, 10, 1e-6))->advance(1) - s.s[0]).norm(), 1e-5);  // 1 us into a ~0.5 s gap

  auto random = registry().drifts.build("replay", parse_yaml(fmt::format("{{file: '{}', start: random}}", file), "t"),
                                        Where{"t", "drift"});
  const Stokes a = random.make(context(1, 10, 1e-6))->advance(1);
  const Stokes b = random.make(context(2, 10, 1e-6))->advance(1);
  EXPECT_GT((a - b).norm(), 1e-6);
  EXPECT_EQ(random.make(context(1, 10, 1e-6))->advance(1), a);

  auto held = drift.make(context(0, 10, 1.0));  // 1 s periods at 1e5: past the end at once
  for (std::int64_t k = 1; k <= 10; ++k) held->advance(k);
  EXPECT_EQ(test::property(*held, "held_periods"), 10.0);
}

// A relative path is the configuration file's neighbour; a changed file is a new
// configuration (its content hash is in the identity); a bad file is bad input
// located both in the configuration and in the data file.
TEST(Replay, PathIsRelativeToTheConfigAndTheContentIsInTheIdentity) {
  test::TempDir dir;
  std::mt19937_64 g(6);
  const std::string yaml = [] {  // the small experiment, its drift replaced
    const std::string c = test::small_config(2, 50);
    const auto at = c.find("drift:");
    const auto end = c.find('\n', at);
    return c.substr(0, at) + "drift: {plant: replay, file: data/sops.csv}" + c.substr(end);
  }();
  std::filesystem::create_directories(dir / "data");
  test::write_text(dir / "data/sops.csv", csv_of(random_series(g, 20)));
  const std::string cfg_file = (dir / "exp.yaml").string();
  const ExperimentConfig one = parse_experiment(yaml, cfg_file, registry());
  test::write_text(dir / "data/sops.csv", csv_of(random_series(g, 20)));
  const ExperimentConfig two = parse_experiment(yaml, cfg_file, registry());
  EXPECT_NE(one.identity, two.identity);
  test::write_text(dir / "data/sops.csv", "t,s1,s2,s3\n0,1,0,0\n1,0,1,0\nx,0,0,1\n");
  try {
    parse_experiment(yaml, cfg_file, registry());
    ADD_FAILURE() << "a malformed SOP file was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("exp.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find("drift.file"), std::string::npos) << what;
    EXPECT_NE(what.find("sops.csv:4"), std::string::npos) << what;
  }
}

// The shipped recordings: the PAX1000-layout file holds the first 5 s of the CSV's
// SOPs, rounded to 2 decimals per component.
TEST(Replay, ShippedRecordingsAgreeAcrossTheirFormats) {
  const SopSeries csv = read_sop_series(POLTRACK_SOURCE_DIR "/experiments/data/fiber_drift.csv");
  const SopSeries pax = read_sop_series(POLTRACK_SOURCE_DIR "/experiments/data/fiber_drift_pax.csv");
  EXPECT_EQ(csv.format, "csv");
  EXPECT_EQ(pax.format, "pax1000");
  ASSERT_GT(pax.t.size(), 300u);
  ASSERT_GT(csv.t.size(), pax.t.size());
  for (std::size_t i = 0; i < pax.t.size(); ++i) {
    EXPECT_NEAR(pax.t[i] - pax.t[0], csv.t[i] - csv.t[0], 1e-3) << i;  // ms resolution
    EXPECT_LT((pax.s[i] - csv.s[i]).norm(), 0.02) << i;                // 2 decimals, renormalized
  }
}
