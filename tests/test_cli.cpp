// The CLI end to end (docs/design.md §4, §6, §7): `poltrack run` on a small config, its
// summary table and output files, and — the key check — that every traced period
// is physically consistent: s_out = R(V; true parameters) s_in, with the chord, the
// unit norms and the phases as the contract says. Also overrides, determinism,
// `poltrack list` and bad command lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "framework/format/file_names.hpp"
#include "framework/hardware/device.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::Run;
using poltrack::test::run_poltrack;
using poltrack::test::small_config;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

constexpr int kTrials = 3;
constexpr int kPeriods = 200;
const std::string kOracleLabel = "hybrid[oracle]";
const std::string kMeasuredLabel = "hybrid-measured";

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A CSV file without quoted fields: header and rows, every row as wide as the header.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column '" << name << "'";
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  const std::string& at(std::size_t row, const std::string& name) const {
    static const std::string none;
    const int c = col(name);
    return c < 0 ? none : rows[row][static_cast<std::size_t>(c)];
  }
  double num(std::size_t row, const std::string& name) const { return std::stod(at(row, name)); }
};

Csv read_csv(const fs::path& p) {
  Csv c;
  const std::string text = read_text(p);
  EXPECT_TRUE(!text.empty() && text.back() == '\n') << p << " does not end with a newline";
  const auto lines = lines_of(text);
  EXPECT_FALSE(lines.empty()) << p << " is empty";
  if (lines.empty()) return c;
  c.header = split(lines[0], ',');
  for (std::size_t i = 1; i < lines.size(); ++i) {
    c.rows.push_back(split(lines[i], ','));
    EXPECT_EQ(c.rows.back().size(), c.header.size()) << p << " line " << i + 1 << ": " << lines[i];
    if (c.rows.back().size() != c.header.size()) c.rows.back().resize(c.header.size());
  }
  return c;
}

// All regular files below `dir`, as paths relative to it.
std::set<std::string> files_below(const fs::path& dir) {
  std::set<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

// One run of the small config in its own folder.
struct CliRun {
  TempDir dir;
  fs::path out;
  Run run;
  std::string config_text;

  explicit CliRun(const std::string& extra_args = "", const std::string& text = small_config(kTrials, kPeriods)) {
    config_text = text;
    write_text(dir / "config.yaml", text);
    out = dir / "out";
    run = run_poltrack("run config.yaml --out '" + out.string() + "'" + extra_args, dir.path());
  }
};

// The one shared run of the default small config (3 trials, 200 periods, traces 0 and 1).
const CliRun& default_run() {
  static const CliRun r;  // its folder goes when the test program ends
  return r;
}

std::string trace_rel(const std::string& label, int trial) {
  return "traces/0-default/" + poltrack::file_safe(label) + "/trial_" + std::to_string(trial) + ".csv";
}

Eigen::Vector3d vec(const Csv& c, std::size_t row, const std::string& prefix) {
  return {c.num(row, prefix + "1"), c.num(row, prefix + "2"), c.num(row, prefix + "3")};
}

}  // namespace

// ---------------------------------------------------------------- the run and its files

TEST(CliRun, ExitsZeroAndPrintsTheSummaryTable) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  EXPECT_EQ(r.run.err, "");
  // One table row per strategy, the oracle-gradient one marked as an oracle.
  bool oracle_row = false, measured_row = false;
  for (const std::string& l : lines_of(r.run.out)) {
    std::istringstream in(l);
    std::string first;
    in >> first;
    if (!first.empty() && first.find_first_not_of("0123456789") == std::string::npos) in >> first;  // the rank column
    if (first == kOracleLabel) oracle_row = true;
    if (first == kMeasuredLabel) {
      measured_row = true;
      EXPECT_EQ(l.find("oracle"), std::string::npos) << "the measured strategy is not an oracle: " << l;
    }
  }
  EXPECT_TRUE(oracle_row) << "no table row for " << kOracleLabel << ":\n" << r.run.out;
  EXPECT_TRUE(measured_row) << "no table row for " << kMeasuredLabel << ":\n" << r.run.out;
  EXPECT_NE(r.run.out.find("small"), std::string::npos) << "the table names the experiment";
}

// A custom label of an oracle-gradient strategy does not hide that it is an oracle.
TEST(CliRun, OracleIsMarkedEvenWithACustomLabel) {
  std::string cfg = small_config(1, 50);
  const std::string from = "gradient: oracle, eps: 0.1}";
  cfg.replace(cfg.find(from), from.size(), "gradient: oracle, eps: 0.1, label: reference}");
  const CliRun r("", cfg);
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  bool found = false;
  for (const std::string& l : lines_of(r.run.out)) {
    std::istringstream in(l);
    std::string rank, label;
    in >> rank >> label;
    if (label != "reference") continue;  // the table row (rank, label, ...), not the footnote naming the baseline
    found = true;
    EXPECT_NE(l.find("oracle"), std::string::npos) << "the table must mark the oracle: " << l;
  }
  EXPECT_TRUE(found) << r.run.out;
  const auto m = nlohmann::json::parse(read_text(r.out / "manifest.json"));
  ASSERT_EQ(m["strategies"].size(), 2u);
  EXPECT_EQ(m["strategies"][0]["strategy"], "reference");
  EXPECT_EQ(m["strategies"][0]["oracle"], true);
  const Csv trials = read_csv(r.out / "trials.csv");
  ASSERT_EQ(trials.rows.size(), 2u);
  for (std::size_t i = 0; i < trials.rows.size(); ++i)
    EXPECT_EQ(trials.at(i, "oracle"), trials.at(i, "strategy") == "reference" ? "1" : "0");
}

TEST(CliRun, WritesExactlyTheExpectedFiles) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  std::set<std::string> expected{"summary.csv", "comparison.csv",         "trials.csv",   "recovery.csv",
                                 "ert.csv",     "transient_recovery.csv", "manifest.json"};
  for (const auto& label : {kOracleLabel, kMeasuredLabel})
    for (int k : {0, 1}) expected.insert(trace_rel(label, k));  // traces: [0, 1]; trial 2 untraced
  std::set<std::string> got = files_below(r.out);
  got.erase("results.sqlite");  // the store (§7) may or may not be there yet; not this test's concern
  EXPECT_EQ(got, expected);
  EXPECT_FALSE(fs::exists(r.dir / "results")) << "--out given: nothing goes to results/";
}

TEST(CliRun, SummaryCsvHasOneRowPerStrategy) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Csv s = read_csv(r.out / "summary.csv");
  ASSERT_GE(s.header.size(), 3u);
  EXPECT_EQ(s.header[0], "variant");
  EXPECT_EQ(s.header[1], "point");
  EXPECT_EQ(s.header[2], "strategy");
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.at(0, "strategy"), kOracleLabel);
  EXPECT_EQ(s.at(1, "strategy"), kMeasuredLabel);
  EXPECT_EQ(s.at(0, "oracle"), "1");
  EXPECT_EQ(s.at(1, "oracle"), "0");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s.at(i, "variant"), "default");
    EXPECT_EQ(s.at(i, "trials"), std::to_string(kTrials));
    const double mean = s.num(i, "chord_mean_mean");
    EXPECT_TRUE(std::isfinite(mean) && mean >= 0.0 && mean <= 2.0) << mean;
    EXPECT_LE(s.num(i, "chord_mean_ci95_lo"), mean);
    EXPECT_GE(s.num(i, "chord_mean_ci95_hi"), mean);
  }
}

TEST(CliRun, TrialsCsvHasOneRowPerTrialAndStrategy) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Csv t = read_csv(r.out / "trials.csv");
  ASSERT_GE(t.header.size(), 3u);
  EXPECT_EQ(t.header[0], "variant");
  EXPECT_EQ(t.header[1], "point");
  EXPECT_EQ(t.header[2], "strategy");
  ASSERT_GE(t.col("trial"), 0);
  ASSERT_GE(t.col("seed"), 0);
  ASSERT_EQ(t.rows.size(), static_cast<std::size_t>(kTrials * 2));
  std::map<std::string, std::set<int>> trials_of;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.at(i, "variant"), "default");
    EXPECT_EQ(t.at(i, "seed"), "7");
    trials_of[t.at(i, "strategy")].insert(std::stoi(t.at(i, "trial")));
    const double chord = t.num(i, "chord_mean");
    EXPECT_TRUE(std::isfinite(chord) && chord >= 0.0 && chord <= 2.0) << chord;
  }
  const std::set<int> all{0, 1, 2};
  EXPECT_EQ(trials_of[kOracleLabel], all);
  EXPECT_EQ(trials_of[kMeasuredLabel], all);
  EXPECT_EQ(trials_of.size(), 2u);
}

TEST(CliRun, ManifestRecordsTheRun) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const auto m = nlohmann::json::parse(read_text(r.out / "manifest.json"));
  for (const char* key :
       {"config_hash", "config", "seed", "git_revision", "compiler", "host", "start_utc", "end_utc", "strategies"})
    EXPECT_TRUE(m.contains(key)) << "manifest lacks " << key;
  ASSERT_TRUE(m["config_hash"].is_string());
  EXPECT_TRUE(std::regex_match(m["config_hash"].get<std::string>(), std::regex("[0-9a-f]{8,}"))) << m["config_hash"];
  ASSERT_TRUE(m["config"].is_object());
  EXPECT_EQ(m["config"]["experiment"], "small");
  EXPECT_EQ(m["config"]["trials"], kTrials);
  EXPECT_EQ(m["seed"], 7);
  EXPECT_FALSE(m["git_revision"].get<std::string>().empty());
  EXPECT_FALSE(m["compiler"].get<std::string>().empty());
  EXPECT_FALSE(m["host"].get<std::string>().empty());
  const std::regex utc("\\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\dZ");
  const std::string start = m["start_utc"], end = m["end_utc"];
  EXPECT_TRUE(std::regex_match(start, utc)) << start;
  EXPECT_TRUE(std::regex_match(end, utc)) << end;
  EXPECT_LE(start, end);
  // One process of oneTBB threads on this host, the whole work list.
  ASSERT_TRUE(m.contains("execution"));
  EXPECT_EQ(m["execution"]["kind"], "threads");
  EXPECT_EQ(m["execution"]["processes"], 1);
  ASSERT_EQ(m["execution"]["threads_per_process"].size(), 1u);
  EXPECT_EQ(m["execution"]["threads_per_process"][0], m["threads"]);
  EXPECT_GE(m["execution"]["threads_per_process"][0].get<int>(), 1);
  ASSERT_EQ(m["execution"]["hosts"].size(), 1u);
  EXPECT_EQ(m["execution"]["hosts"][0], m["host"]);
  EXPECT_EQ(m["shard"], (nlohmann::json{{"index", 1}, {"count", 1}}));

  ASSERT_TRUE(m["strategies"].is_array());
  ASSERT_EQ(m["strategies"].size(), 2u);
  std::map<std::string, bool> oracle;
  for (const auto& s : m["strategies"]) {
    ASSERT_TRUE(s["oracle"].is_boolean()) << s;
    oracle[s["strategy"].get<std::string>()] = s["oracle"].get<bool>();
  }
  ASSERT_EQ(oracle.count(kOracleLabel), 1u);
  ASSERT_EQ(oracle.count(kMeasuredLabel), 1u);
  EXPECT_TRUE(oracle[kOracleLabel]);
  EXPECT_FALSE(oracle[kMeasuredLabel]);

  // The normalized config records the oracle option too (§4: in every output it affects).
  const auto& strategies = m["config"]["points"][0]["strategies"];
  ASSERT_EQ(strategies.size(), 2u);
  EXPECT_EQ(strategies[0]["gradient"], "oracle");
  EXPECT_EQ(strategies[1]["gradient"], "measured");

  // The files it lists are the files there.
  if (m.contains("files")) {
    std::set<std::string> listed;
    for (const auto& f : m["files"]) listed.insert(f.get<std::string>());
    std::set<std::string> present = files_below(r.out);
    present.erase("results.sqlite");
    listed.erase("results.sqlite");
    EXPECT_EQ(listed, present);
  }
}

TEST(CliRun, ConfigHashFollowsTheConfigNotItsSpelling) {
  auto hash_of = [](const std::string& text, const std::string& args = "") {
    const CliRun r(args, text);
    EXPECT_EQ(r.run.status, 0) << r.run.err;
    return nlohmann::json::parse(read_text(r.out / "manifest.json"))["config_hash"].get<std::string>();
  };
  const std::string base = small_config(1, 20);
  const std::string h = hash_of(base);
  EXPECT_EQ(hash_of("# a comment\n" + base), h) << "a comment does not change the configuration";
  std::string other = base;
  other.replace(other.find("eps: 0.1}"), 9, "eps: 0.2}");
  EXPECT_NE(hash_of(other), h) << "a different eps is a different configuration";
}

// ---------------------------------------------------------------- the traces

// Every traced period: s_out = R(V; true device) s_in, chord = |s_out - target|,
// unit SOPs, a known phase, probes only where the gradient is measured.
TEST(CliTrace, EveryPeriodIsConsistentWithTheTrueDevice) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  // The true parameters of the config (one stage).
  const poltrack::Device truth({poltrack::StageParams{-10.5, 9.5, -0.5, 0.5}}, 70.0);
  const std::set<std::string> phases{"hold", "rotation", "sgd", "probe", "calibration"};
  const std::set<std::vector<double>> targets{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};

  for (const auto& label : {kOracleLabel, kMeasuredLabel}) {
    for (int trial : {0, 1}) {
      SCOPED_TRACE(label + " trial " + std::to_string(trial));
      const fs::path p = r.out / trace_rel(label, trial);
      ASSERT_TRUE(fs::exists(p)) << p;
      const Csv c = read_csv(p);
      for (const char* col : {"period", "t_s", "s_in1", "s_in2", "s_in3", "va_1", "vc_1", "s_out1", "s_out2", "s_out3",
                              "meas1", "meas2", "meas3", "target1", "target2", "target3", "chord", "angle", "phase"})
        ASSERT_GE(c.col(col), 0);
      ASSERT_EQ(c.rows.size(), static_cast<std::size_t>(kPeriods));

      std::map<std::string, int> phase_count;
      int s_in_moves = 0;
      const auto failures = [] {
        return ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
      };
      const int failures_before = failures();
      for (std::size_t i = 0; i < c.rows.size(); ++i) {
        if (failures() > failures_before + 12) {
          ADD_FAILURE() << "too many failures; the rest of this trace is not checked";
          break;
        }
        SCOPED_TRACE("row " + std::to_string(i + 1));
        EXPECT_EQ(c.at(i, "period"), std::to_string(i + 1));
        EXPECT_NEAR(c.num(i, "t_s"), static_cast<double>(i + 1) * 1e-6, 1e-15);

        const Eigen::Vector3d s_in = vec(c, i, "s_in"), s_out = vec(c, i, "s_out");
        const Eigen::Vector3d meas = vec(c, i, "meas"), target = vec(c, i, "target");
        poltrack::Voltages v = poltrack::Voltages::zeros(1);
        v[0] = c.num(i, "va_1");
        v[1] = c.num(i, "vc_1");
        EXPECT_LE(std::abs(v[0]), 70.0);
        EXPECT_LE(std::abs(v[1]), 70.0);

        const Eigen::Vector3d expect = truth.apply(v, s_in);
        EXPECT_LT((s_out - expect).norm(), 1e-9)
            << "s_out " << s_out.transpose() << " but R(V) s_in = " << expect.transpose();
        EXPECT_NEAR(s_in.norm(), 1.0, 1e-12);
        EXPECT_NEAR(s_out.norm(), 1.0, 1e-12);
        const double chord = c.num(i, "chord");
        EXPECT_NEAR(chord, (s_out - target).norm(), 1e-12);
        EXPECT_NEAR(c.num(i, "angle"), 2.0 * std::asin(std::min(1.0, chord / 2.0)), 1e-12);
        // Noise-free polarimeter: the reading is the true output.
        EXPECT_LT((meas - s_out).norm(), 1e-12);
        EXPECT_EQ(targets.count({target.x(), target.y(), target.z()}), 1u) << target.transpose();

        const std::string phase = c.at(i, "phase");
        EXPECT_EQ(phases.count(phase), 1u) << "unknown phase '" << phase << "'";
        ++phase_count[phase];

        // §5: s_in moves only at periods 1, 6, 11, ...; the target only at 1, 21, 41, ...
        if (i > 0) {
          const std::int64_t k = static_cast<std::int64_t>(i) + 1;
          const bool moved = (s_in - vec(c, i - 1, "s_in")).norm() > 0.0;
          s_in_moves += moved;
          if ((k - 1) % 5 != 0) {
            EXPECT_FALSE(moved) << "s_in drifted between drift steps";
          }
          if ((k - 1) % 20 != 0) {
            EXPECT_EQ(target, vec(c, i - 1, "target")) << "target moved between draws";
          }
        }
      }
      EXPECT_GT(s_in_moves, 10) << "the input SOP should drift in this scenario";
      EXPECT_GT(phase_count["rotation"], 0);
      EXPECT_GT(phase_count["sgd"], 0);
      if (label == kMeasuredLabel) {
        EXPECT_GT(phase_count["probe"], 0) << "a measured gradient pays its probes in periods";
      } else {
        EXPECT_EQ(phase_count["probe"], 0) << "an oracle gradient probes at no time cost";
      }
    }
  }
}

// The traced trials' rows in trials.csv agree with the traces (the metrics come from
// the same true output the trace records).
TEST(CliTrace, TraceAgreesWithTrialMetrics) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Csv t = read_csv(r.out / "trials.csv");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string label = t.at(i, "strategy");
    const int trial = std::stoi(t.at(i, "trial"));
    if (trial > 1) continue;
    const Csv c = read_csv(r.out / trace_rel(label, trial));
    double sum = 0.0, mx = 0.0;
    for (std::size_t k = 0; k < c.rows.size(); ++k) {
      sum += c.num(k, "chord");
      mx = std::max(mx, c.num(k, "chord"));
    }
    EXPECT_NEAR(t.num(i, "chord_mean"), sum / static_cast<double>(c.rows.size()), 1e-9) << label << " " << trial;
    EXPECT_NEAR(t.num(i, "chord_max"), mx, 1e-12) << label << " " << trial;
  }
}

// ---------------------------------------------------------------- overrides and determinism

TEST(CliOverride, TrialsAndSeedFromTheCommandLine) {
  const CliRun r(" --trials 2 --seed 123");
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Csv t = read_csv(r.out / "trials.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.at(i, "seed"), "123");
    EXPECT_LT(std::stoi(t.at(i, "trial")), 2);
  }
  const auto m = nlohmann::json::parse(read_text(r.out / "manifest.json"));
  EXPECT_EQ(m["seed"], 123);
  EXPECT_EQ(m["config"]["trials"], 2);
  EXPECT_EQ(read_csv(r.out / "summary.csv").at(0, "trials"), "2");
}

TEST(CliOverride, TracesOnlyForTrialsThatRun) {
  const CliRun r(" --trials 1");
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  EXPECT_EQ(read_csv(r.out / "trials.csv").rows.size(), 2u);
  EXPECT_TRUE(fs::exists(r.out / trace_rel(kOracleLabel, 0)));
  EXPECT_TRUE(fs::exists(r.out / trace_rel(kMeasuredLabel, 0)));
  EXPECT_FALSE(fs::exists(r.out / trace_rel(kOracleLabel, 1)));
  EXPECT_FALSE(fs::exists(r.out / trace_rel(kMeasuredLabel, 1)));
}

TEST(CliDeterminism, SameCommandSameTrials) {
  const CliRun a(" --trials 2"), b(" --trials 2");
  ASSERT_EQ(a.run.status, 0) << a.run.err;
  ASSERT_EQ(b.run.status, 0) << b.run.err;
  EXPECT_EQ(read_text(a.out / "trials.csv"), read_text(b.out / "trials.csv"));
  for (const auto& label : {kOracleLabel, kMeasuredLabel})
    EXPECT_EQ(read_text(a.out / trace_rel(label, 1)), read_text(b.out / trace_rel(label, 1))) << label;
  const auto ma = nlohmann::json::parse(read_text(a.out / "manifest.json"));
  const auto mb = nlohmann::json::parse(read_text(b.out / "manifest.json"));
  EXPECT_EQ(ma["config_hash"], mb["config_hash"]);
}

// A trial's numbers depend only on its keys: running 1 trial or 3 gives the same trial 0.
TEST(CliDeterminism, TrialDoesNotDependOnTheTrialCount) {
  const CliRun one(" --trials 1"), three(" --trials 3");
  ASSERT_EQ(one.run.status, 0) << one.run.err;
  ASSERT_EQ(three.run.status, 0) << three.run.err;
  const Csv a = read_csv(one.out / "trials.csv"), b = read_csv(three.out / "trials.csv");
  for (std::size_t i = 0; i < a.rows.size(); ++i)
    for (std::size_t j = 0; j < b.rows.size(); ++j)
      if (b.at(j, "strategy") == a.at(i, "strategy") && b.at(j, "trial") == a.at(i, "trial")) {
        EXPECT_EQ(b.rows[j], a.rows[i]) << a.at(i, "strategy") << " trial " << a.at(i, "trial");
      }
}

TEST(CliDeterminism, DifferentSeedDifferentMetrics) {
  const CliRun a(" --trials 2 --seed 7"), b(" --trials 2 --seed 8");
  ASSERT_EQ(a.run.status, 0) << a.run.err;
  ASSERT_EQ(b.run.status, 0) << b.run.err;
  const Csv x = read_csv(a.out / "trials.csv"), y = read_csv(b.out / "trials.csv");
  ASSERT_EQ(x.rows.size(), y.rows.size());
  for (std::size_t i = 0; i < x.rows.size(); ++i) {
    ASSERT_EQ(x.at(i, "strategy"), y.at(i, "strategy"));
    ASSERT_EQ(x.at(i, "trial"), y.at(i, "trial"));
    EXPECT_NE(x.at(i, "chord_mean"), y.at(i, "chord_mean")) << "row " << i;
    EXPECT_NE(x.at(i, "est_v_pi_s1"), y.at(i, "est_v_pi_s1")) << "row " << i;
  }
}

TEST(CliRun, DefaultFolderIsResultsSlashExperiment) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(1, 20));
  const auto r = run_poltrack("run config.yaml", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "results" / "small" / "summary.csv"));
  EXPECT_TRUE(fs::exists(dir / "results" / "small" / "trials.csv"));
  EXPECT_TRUE(fs::exists(dir / "results" / "small" / "manifest.json"));
}

// ---------------------------------------------------------------- list and bad command lines

TEST(CliList, NamesEveryPluginAndTheHybridParameters) {
  TempDir dir;
  const auto r = run_poltrack("list", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"hybrid", "paper_arcs", "switching", "fixed", "static"})
    EXPECT_NE(r.out.find(name), std::string::npos) << "list does not mention " << name << ":\n" << r.out;
  // The hybrid's parameters, each on its own line, in the hybrid's section.
  const auto start = r.out.find("hybrid");
  ASSERT_NE(start, std::string::npos);
  const std::string after = r.out.substr(start);
  for (const char* p : {"eps", "dd", "m", "gain", "offset", "gradient"})
    EXPECT_TRUE(std::regex_search(after, std::regex(std::string("(^|\\n)\\s+") + p + "\\s")))
        << "list does not show hybrid parameter '" << p << "':\n"
        << r.out;
  EXPECT_NE(after.find("oracle"), std::string::npos) << "the gradient's choices are listed";
  EXPECT_FALSE(fs::exists(dir / "results"));
}

TEST(CliBadCommandLine, UnknownSubcommand) {
  TempDir dir;
  const auto r = run_poltrack("frobnicate", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(r.err.empty());
}

TEST(CliBadCommandLine, RunWithoutConfig) {
  TempDir dir;
  const auto r = run_poltrack("run", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("CONFIG"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "results"));
}

TEST(CliBadCommandLine, NoSubcommand) {
  TempDir dir;
  const auto r = run_poltrack("", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(r.err.empty());
}

TEST(CliBadCommandLine, UnknownOption) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(1, 20));
  const auto r = run_poltrack("run config.yaml --bogus --out out", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliBadCommandLine, ExtraArgument) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(1, 20));
  const auto r = run_poltrack("run config.yaml extra --out out", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("extra"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliBadCommandLine, HelpExitsZero) {
  TempDir dir;
  const auto r = run_poltrack("run --help", dir.path());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("--trials"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--seed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
}

// recovery.csv is the ECDF of periods-to-recover over every target change of every
// trial: it must agree with the per-trial counts and means of trials.csv.
TEST(CliRun, RecoveryCsvIsTheDistributionOfEveryTargetChange) {
  const CliRun& r = default_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const Csv t = read_csv(r.out / "trials.csv");
  const Csv e = read_csv(r.out / "recovery.csv");
  for (const std::string& label : {kOracleLabel, kMeasuredLabel})
    for (const auto& [threshold, metric] : {std::pair{"0.1", "recover_0p1"}, {"0.01", "recover_0p01"}}) {
      double changes = 0, never = 0, time_sum = 0;
      for (std::size_t i = 0; i < t.rows.size(); ++i) {
        if (t.at(i, "strategy") != label) continue;
        const double c = t.num(i, "target_changes"), nv = t.num(i, std::string(metric) + "_never");
        changes += c;
        never += nv;
        if (c > nv) time_sum += t.num(i, std::string(metric) + "_mean") * (c - nv);
      }
      ASSERT_GT(changes, 0) << "the small config switches targets";
      std::vector<std::size_t> rows;
      for (std::size_t i = 0; i < e.rows.size(); ++i)
        if (e.at(i, "strategy") == label && e.at(i, "threshold") == threshold) rows.push_back(i);
      ASSERT_FALSE(rows.empty()) << label << " " << threshold;
      EXPECT_EQ(e.num(rows.front(), "periods"), 0) << "the first row is at 0 periods";
      double prev_n = -1, prev_rec = 0, ecdf_sum = 0;
      for (std::size_t i : rows) {
        EXPECT_EQ(e.num(i, "events"), changes) << label << " " << threshold;
        const double n = e.num(i, "periods"), rec = e.num(i, "recovered");
        EXPECT_GT(n, prev_n);
        EXPECT_GE(rec, prev_rec);
        EXPECT_LE(rec, changes);
        ASSERT_LT(n, 64) << "recovery times here are short, so every bin is exact";
        ecdf_sum += n * (rec - prev_rec);
        prev_n = n;
        prev_rec = rec;
      }
      EXPECT_EQ(prev_rec, changes - never) << label << " " << threshold;
      EXPECT_NEAR(ecdf_sum, time_sum, 1e-9 * std::max(1.0, time_sum)) << label << " " << threshold;
    }
  const auto m = nlohmann::json::parse(read_text(r.out / "manifest.json"));
  EXPECT_NE(std::find(m["files"].begin(), m["files"].end(), "recovery.csv"), m["files"].end());
}
