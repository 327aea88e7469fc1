// Bad input, end to end: every case runs the real `poltrack run` on a config in a
// temporary folder and checks the contract of docs/design.md §4/§7 and framework/config/input_error.hpp:
// exit status 2, exactly one line on stderr naming the file, the line and the dotted
// key path, a message that says what is wrong (did-you-mean, valid names, the range),
// nothing on stdout, and no results folder created (neither --out nor results/<name>).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::Run;
using poltrack::test::run_poltrack;
using poltrack::test::small_config;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

// `text` with the single occurrence of `from` replaced by `to`; fails loudly when
// `from` is missing or ambiguous, so an edit can never silently not happen.
std::string edit(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("edit: '" + from + "' not in the config");
  if (text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("edit: '" + from + "' occurs more than once");
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

// 1-based number of the first line of `text` that contains `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) throw std::logic_error("line_of: '" + needle + "' not in the config");
  int line = 1;
  for (std::size_t i = 0; i < at; ++i) line += text[i] == '\n';
  return line;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A rejected run: the message (stderr without its newline) and the config's path.
struct Rejection {
  std::string message;
  std::string file;
};

// Runs poltrack with `args` (which may use {config} and {out}) in a fresh folder
// holding `config_text` (nothing is written when `config_text` is null), and checks
// everything every rejection must satisfy.
Rejection run_rejected(const std::string* config_text, const std::string& args = "run '{config}' --out '{out}'",
                       const std::string& file_name = "config.yaml") {
  TempDir dir;
  const fs::path config = dir / file_name;
  const fs::path out = dir / "out";
  if (config_text) write_text(config, *config_text);
  std::string a = args;
  for (auto [key, value] : {std::pair<std::string, std::string>{"{config}", config.string()},
                            std::pair<std::string, std::string>{"{out}", out.string()}})
    for (auto at = a.find(key); at != std::string::npos; at = a.find(key)) a.replace(at, key.size(), value);

  const auto r = run_poltrack(a, dir.path());
  EXPECT_EQ(r.status, 2) << "args: " << a << "\nstderr: " << r.err << "\nstdout: " << r.out;
  if (r.status == 2) {
    EXPECT_EQ(r.out, "") << "a rejected run prints nothing on stdout";
  }
  // One message, one line.
  EXPECT_FALSE(r.err.empty()) << "no message on stderr";
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr must be one line, got:\n" << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
  EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << r.err;
  // Nothing written: neither the --out folder nor the default results/<experiment>.
  EXPECT_FALSE(fs::exists(out)) << "the --out folder was created for a rejected run";
  EXPECT_FALSE(fs::exists(dir / "results")) << "results/ was created for a rejected run";
  std::string msg = r.err;
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
  return {msg, config.string()};
}

Rejection reject(const std::string& config_text, const std::string& extra_args = "") {
  return run_rejected(&config_text, "run '{config}' --out '{out}'" + extra_args);
}

// The line number after "<file>:" in the message, or -1.
int message_line(const Rejection& r) {
  const std::string prefix = r.file + ":";
  const auto at = r.message.find(prefix);
  if (at == std::string::npos) return -1;
  std::size_t i = at + prefix.size(), j = i;
  while (j < r.message.size() && std::isdigit(static_cast<unsigned char>(r.message[j]))) ++j;
  if (j == i || j >= r.message.size() || r.message[j] != ':') return -1;
  return std::stoi(r.message.substr(i, j - i));
}

// The message names the file with a line in [lo, hi] and the dotted key path.
void expect_located(const Rejection& r, int lo, int hi, const std::string& key) {
  EXPECT_TRUE(contains(r.message, r.file)) << "message does not name the file " << r.file << ":\n" << r.message;
  const int line = message_line(r);
  EXPECT_GE(line, lo) << "expected '" << r.file << ":LINE:' with LINE in [" << lo << ", " << hi << "]:\n" << r.message;
  EXPECT_LE(line, hi) << r.message;
  if (!key.empty()) {
    EXPECT_TRUE(contains(r.message, ": " + key + ": ")) << "message does not name the key path '" << key << "':\n"
                                                        << r.message;
  }
}
void expect_located(const Rejection& r, int line, const std::string& key) { expect_located(r, line, line, key); }

void expect_says(const Rejection& r, const std::vector<std::string>& parts) {
  for (const auto& p : parts) EXPECT_TRUE(contains(r.message, p)) << "expected '" << p << "' in:\n" << r.message;
}

// Every valid name is listed, e.g. after "valid: ".
void expect_lists(const Rejection& r, const std::vector<std::string>& names) {
  ASSERT_FALSE(names.empty());
  for (const auto& n : names)
    EXPECT_TRUE(contains(r.message, n)) << "valid name '" << n << "' not listed:\n" << r.message;
}

const poltrack::Registry& registry() {
  static const poltrack::Registry r = poltrack::make_registry();
  return r;
}

// The small config with its variants/strategies tail; see test_support.cpp.
const std::string kBase = small_config(2, 50);
const std::string kOracleEntry = "  - {strategy: hybrid, gradient: oracle, eps: 0.1}";
const std::string kMeasuredEntry = "  - {strategy: hybrid, label: hybrid-measured, gradient: measured}";

}  // namespace

// ---------------------------------------------------------------- unknown keys

TEST(ConfigErrorsUnknownKey, TopLevelSuggestsTheNearestKey) {
  const std::string cfg = edit(kBase, "periods: 50", "perods: 50");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "perods"), "perods");
  expect_says(r, {"unknown key", "did you mean 'periods'"});
}

TEST(ConfigErrorsUnknownKey, InScenarioSuggestsTheNearestKey) {
  const std::string cfg = edit(kBase, "  start_sop:", "  start_sops:");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "start_sops"), "scenario.start_sops");
  expect_says(r, {"did you mean 'start_sop'"});
}

TEST(ConfigErrorsUnknownKey, InStrategyNearMissSuggestsEps) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "ep: 0.1}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "ep: 0.1"), "strategies[0].ep");
  expect_says(r, {"did you mean 'eps'", "eps", "dd", "gain", "offset", "gradient"});
}

// A user writing the long form of a parameter name expects the short one offered.
TEST(ConfigErrorsUnknownKey, InStrategyLongFormSuggestsEps) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "epsilon: 0.1}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "epsilon"), "strategies[0].epsilon");
  expect_says(r, {"unknown key", "did you mean 'eps'"});
}

TEST(ConfigErrorsUnknownKey, InSecondStrategyNamesItsIndex) {
  const std::string cfg = edit(kBase, "gradient: measured}", "gradient: measured, gian: 3}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "gian"), "strategies[1].gian");
  expect_says(r, {"did you mean 'gain'"});
}

TEST(ConfigErrorsUnknownKey, InDriftSuggestsTheNearestKey) {
  const std::string cfg = edit(kBase, "speed: 6283", "sped: 6283");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "sped"), "scenario.drift.sped");
  expect_says(r, {"did you mean 'speed'", "every"});
}

TEST(ConfigErrorsUnknownKey, InTargetsSuggestsTheNearestKey) {
  const std::string cfg = edit(kBase, "every: 20,", "evry: 20,");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "evry"), "scenario.targets.evry");
  expect_says(r, {"did you mean 'every'"});
}

TEST(ConfigErrorsUnknownKey, InDeviceStage) {
  const std::string cfg = edit(kBase, "v0: 9.5", "v_0: 9.5");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "v_0"), "scenario.device.stages[0].v_0");
  expect_says(r, {"did you mean 'v0'"});
}

// A plugin without parameters: the message must not end in an empty list of keys.
TEST(ConfigErrorsUnknownKey, InParameterlessPlantSaysItTakesNone) {
  const std::string cfg =
      edit(kBase, "drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}", "drift: {plant: static, speed: 1}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "speed: 1"), "scenario.drift.speed");
  expect_says(r, {"unknown key", "static"});
  std::string tail = r.message;
  while (!tail.empty() && tail.back() == ' ') tail.pop_back();
  EXPECT_FALSE(tail.ends_with("valid keys:")) << "an empty list of valid keys:\n" << r.message;
}

// ---------------------------------------------------------------- wrong types

TEST(ConfigErrorsType, TextWhereAnIntegerIsExpected) {
  const std::string cfg = edit(kBase, "trials: 2", "trials: \"many\"");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "trials:"), "trials");
  expect_says(r, {"integer", "many"});
}

TEST(ConfigErrorsType, MappingWhereANumberIsExpected) {
  // A list or a {from, to, steps} range is a sweep; any other mapping is an error.
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: {value: 1}}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "eps: {value: 1}"), "strategies[0].eps");
  expect_says(r, {"expected a number"});
}

TEST(ConfigErrorsType, BadValueInsideASweepIsLocated) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: [0.1, 0.2, -1]}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "eps: [0.1, 0.2, -1]"), "strategies[0].eps");
  expect_says(r, {"must be >= 0", "-1"});
}

TEST(ConfigErrorsType, BadRangeIsLocated) {
  const std::string cfg = edit(kBase, "speed: 6283.185307179586", "speed: {from: 0, to: 1e5, steps: 3, scale: log}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "scale: log}"), "scenario.drift.speed.scale");
  expect_says(r, {"log range needs from > 0"});
}

TEST(ConfigErrorsType, SeedCannotBeSwept) {
  const std::string cfg = edit(kBase, "seed: 7", "seed: [1, 2]");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "seed: [1, 2]"), "seed");
  expect_says(r, {"cannot be swept"});
}

TEST(ConfigErrorsType, FractionWhereAnIntegerIsExpected) {
  const std::string cfg = edit(kBase, "periods: 50", "periods: 1.5");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "periods:"), "periods");
  expect_says(r, {"integer", "1.5"});
}

TEST(ConfigErrorsType, NumberWhereAChoiceIsExpected) {
  const std::string cfg = edit(kBase, "order: random", "order: 3");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "order: 3"), "scenario.targets.order");
  expect_says(r, {"unknown value '3'", "random", "sequence"});
}

TEST(ConfigErrorsType, ChoiceNearMissSuggests) {
  const std::string cfg = edit(kBase, "gradient: oracle", "gradient: orcale");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "orcale"), "strategies[0].gradient");
  expect_says(r, {"unknown value 'orcale'", "did you mean 'oracle'", "measured"});
}

TEST(ConfigErrorsType, ScalarWhereAMappingIsExpected) {
  const std::string cfg = edit(kBase, "  polarimeter: {noise: 0}", "  polarimeter: 0.1");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "polarimeter: 0.1"), "scenario.polarimeter");
  expect_says(r, {"mapping"});
}

TEST(ConfigErrorsType, MappingWhereTheStrategyListIsExpected) {
  const std::string cfg = edit(edit(kBase, kOracleEntry + "\n", ""), kMeasuredEntry, "  strategy: hybrid");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "strategies:"), line_of(cfg, "strategy: hybrid"), "strategies");
  expect_says(r, {"list"});
}

// ---------------------------------------------------------------- missing keys

TEST(ConfigErrorsMissing, Experiment) {
  const std::string cfg = edit(kBase, "experiment: small\n", "");
  const Rejection r = reject(cfg);
  expect_located(r, 1, "experiment");
  expect_says(r, {"missing"});
}

TEST(ConfigErrorsMissing, Strategies) {
  const std::string cfg =
      edit(edit(edit(kBase, "strategies:\n", ""), kOracleEntry + "\n", ""), kMeasuredEntry + "\n", "");
  const Rejection r = reject(cfg);
  expect_located(r, 1, 20, "strategies");
  expect_says(r, {"missing"});
}

TEST(ConfigErrorsMissing, ScenarioDrift) {
  const std::string cfg = edit(kBase, "  drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}\n", "");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "scenario:"), line_of(cfg, "start_sop"), "scenario.drift");
  expect_says(r, {"missing", "plant"});
}

TEST(ConfigErrorsMissing, WholeScenarioNamesTheDrift) {
  std::string cfg = kBase;
  const auto from = cfg.find("scenario:\n"), to = cfg.find("strategies:\n");
  cfg.erase(from, to - from);
  const Rejection r = reject(cfg);
  expect_located(r, 1, 20, "scenario.drift");
  expect_says(r, {"missing"});
}

TEST(ConfigErrorsMissing, DriftPlantListsThePlants) {
  const std::string cfg = edit(kBase, "{plant: paper_arcs, speed", "{speed");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "drift:"), "scenario.drift.plant");
  expect_says(r, {"missing"});
  expect_lists(r, registry().drifts.names());
}

TEST(ConfigErrorsMissing, StrategyNameInAnEntry) {
  const std::string cfg = edit(kBase, "{strategy: hybrid, label: hybrid-measured", "{label: hybrid-measured");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "label: hybrid-measured"), "strategies[1].strategy");
  expect_says(r, {"missing"});
  expect_lists(r, registry().strategies.names());
}

TEST(ConfigErrorsMissing, VariantName) {
  const std::string cfg = kBase + "variants:\n  - description: no name\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "description: no name"), "variants[0].name");
  expect_says(r, {"missing"});
}

// ---------------------------------------------------------------- non-finite numbers

TEST(ConfigErrorsNonFinite, NanEps) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: .nan}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, ".nan"), "strategies[0].eps");
  expect_says(r, {"finite"});
}

TEST(ConfigErrorsNonFinite, InfPeriod) {
  const std::string cfg = edit(kBase, "period: 1.0e-6", "period: .inf");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, ".inf"), "period");
  expect_says(r, {"finite"});
}

TEST(ConfigErrorsNonFinite, MinusInfEps) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: -.inf}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "-.inf"), "strategies[0].eps");
  expect_says(r, {"finite"});
}

TEST(ConfigErrorsNonFinite, NanDriftSpeed) {
  const std::string cfg = edit(kBase, "speed: 6283.185307179586", "speed: .NaN");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, ".NaN"), "scenario.drift.speed");
  expect_says(r, {"finite"});
}

TEST(ConfigErrorsNonFinite, NanStageParameter) {
  const std::string cfg = edit(kBase, "v_pi: -10.5", "v_pi: .nan");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, ".nan"), "scenario.device.stages[0].v_pi");
  expect_says(r, {"finite"});
}

// ---------------------------------------------------------------- out of range

struct RangeCase {
  const char* name;
  const char* from;
  const char* to;
  const char* needle;  // locates the line of the bad value
  const char* key;
  const char* says;
};

void PrintTo(const RangeCase& c, std::ostream* os) { *os << c.name; }

class ConfigErrorsRange : public ::testing::TestWithParam<RangeCase> {};

TEST_P(ConfigErrorsRange, IsRejectedWithTheRange) {
  const RangeCase& c = GetParam();
  const std::string cfg = edit(kBase, c.from, c.to);
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, c.needle), c.key);
  expect_says(r, {c.says});
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConfigErrorsRange,
    ::testing::Values(
        RangeCase{"period_zero", "period: 1.0e-6", "period: 0", "period: 0", "period", "> 0"},
        RangeCase{"period_negative", "period: 1.0e-6", "period: -1e-6", "period: -1e-6", "period", "> 0"},
        RangeCase{"eps_negative", "eps: 0.1}", "eps: -0.1}", "eps: -0.1", "strategies[0].eps", ">= 0"},
        RangeCase{"trials_zero", "trials: 2", "trials: 0", "trials: 0", "trials", ">= 1"},
        RangeCase{"periods_zero", "periods: 50", "periods: 0", "periods: 0", "periods", ">= 1"},
        RangeCase{"dd_zero", "eps: 0.1}", "eps: 0.1, dd: 0}", "dd: 0", "strategies[0].dd", "> 0"},
        RangeCase{"m_zero", "eps: 0.1}", "eps: 0.1, m: 0}", "m: 0", "strategies[0].m", ">= 1"},
        RangeCase{"noise_negative", "noise: 0}", "noise: -1}", "noise: -1", "scenario.polarimeter.noise", ">= 0"},
        RangeCase{"drift_every_zero", "every: 5}", "every: 0}", "every: 0}", "scenario.drift.every", ">= 1"},
        RangeCase{"targets_every_zero", "every: 20,", "every: 0,", "every: 0,", "scenario.targets.every", ">= 1"},
        RangeCase{"speed_negative", "speed: 6283.185307179586", "speed: -1", "speed: -1", "scenario.drift.speed",
                  ">= 0"},
        RangeCase{"v_limit_zero", "v_limit: 70", "v_limit: 0", "v_limit: 0", "scenario.device.v_limit", "> 0"},
        RangeCase{"seed_negative", "seed: 7", "seed: -1", "seed: -1", "seed", ">= 0"},
        RangeCase{"trace_index_negative", "traces: [0, 1]", "traces: [0, -1]", "traces:", "traces[1]", ">= 0"},
        RangeCase{"calibration_sd_negative", "error_sd: 0.1", "error_sd: -0.1", "error_sd",
                  "scenario.calibration.error_sd", ">= 0"},
        RangeCase{"noise_beyond_pi", "noise: 0}", "noise: 3.2}", "noise: 3.2", "scenario.polarimeter.noise",
                  "<= 3.14159"},
        RangeCase{"window_beyond_the_period", "noise: 0}", "window: 1.5}", "window: 1.5", "scenario.polarimeter.window",
                  "<= 1"},
        RangeCase{"noise_deg_beyond_180", "noise: 0}", "noise_deg: 181}", "noise_deg: 181",
                  "scenario.polarimeter.noise_deg", "<= 180"},
        RangeCase{"calibration_zeroes_v_pi", "error_mean: -0.05, error_sd: 0.1", "error_mean: 10.5, error_sd: 0",
                  "error_mean: 10.5", "scenario.calibration.error_mean", "estimated v_pi"}),
    [](const ::testing::TestParamInfo<RangeCase>& i) { return std::string(i.param.name); });

// An integrating polarimeter reads the output's path through the period, which only
// the continuous-time metrics' sub-intervals give.
TEST(ConfigErrorsRangeRelation, AWindowNeedsHoldIntervals) {
  const std::string cfg =
      edit(edit(kBase, "noise: 0}", "window: 0.5}"), "periods: 50", "periods: 50\nhold_intervals: 0");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "window: 0.5"), "scenario.polarimeter.window");
  expect_says(r, {"hold_intervals > 0"});
}

TEST(ConfigErrorsRangeRelation, ZeroVPiIsRejected) {
  const std::string cfg = edit(kBase, "v_pi: -10.5", "v_pi: 0");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "v_pi: 0"), "scenario.device.stages[0]");
  expect_says(r, {"v_pi", "between 1e-3 and 1e4 V"});
}

TEST(ConfigErrorsRangeRelation, InitialVoltageBeyondTheLimit) {
  const std::string cfg = edit(kBase, "    v_limit: 70\n", "    v_limit: 70\n    initial: [0, 80]\n");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "initial:"), "scenario.device.initial");
  expect_says(r, {"80", "70"});
}

TEST(ConfigErrorsRangeRelation, SameValueTwiceInTwoUnits) {
  const std::string cfg = edit(kBase, "noise: 0}", "noise: 0, noise_deg: 1}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "noise_deg"), "scenario.polarimeter.noise_deg");
  expect_says(r, {"noise"});
}

// ---------------------------------------------------------------- command-line values

TEST(ConfigErrorsCommandLine, TrialsZero) {
  const Rejection r = reject(kBase, " --trials 0");
  expect_says(r, {"--trials"});
  EXPECT_TRUE(contains(r.message, ">= 1") || contains(r.message, "at least 1") || contains(r.message, "positive") ||
              contains(r.message, "range 1 to"))
      << "the message must state the valid range:\n"
      << r.message;
}

TEST(ConfigErrorsCommandLine, TrialsNotANumber) {
  const Rejection r = reject(kBase, " --trials many");
  expect_says(r, {"--trials", "many"});
}

TEST(ConfigErrorsCommandLine, NegativeSeed) {
  const Rejection r = reject(kBase, " --seed -1");
  expect_says(r, {"--seed"});
}

TEST(ConfigErrorsCommandLine, SeedBeyondRange) {
  const Rejection r = reject(kBase, " --seed 99999999999999999999");
  expect_says(r, {"--seed"});
}

// ---------------------------------------------------------------- unknown names

TEST(ConfigErrorsName, UnknownStrategyNearMiss) {
  const std::string cfg = edit(kBase, "{strategy: hybrid, gradient", "{strategy: hybird, gradient");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "hybird"), "strategies[0].strategy");
  expect_says(r, {"unknown strategy 'hybird'", "did you mean 'hybrid'"});
  expect_lists(r, registry().strategies.names());
}

TEST(ConfigErrorsName, UnknownStrategyFarOffListsAll) {
  const std::string cfg = edit(kBase, "{strategy: hybrid, gradient", "{strategy: qqqqzzzz, gradient");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "qqqqzzzz"), "strategies[0].strategy");
  expect_says(r, {"unknown strategy 'qqqqzzzz'"});
  EXPECT_FALSE(contains(r.message, "did you mean")) << r.message;
  expect_lists(r, registry().strategies.names());
}

TEST(ConfigErrorsName, UnknownDriftPlant) {
  const std::string cfg = edit(kBase, "plant: paper_arcs", "plant: paper_arc");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "paper_arc,"), "scenario.drift.plant");
  expect_says(r, {"'paper_arc'", "did you mean 'paper_arcs'"});
  expect_lists(r, registry().drifts.names());
}

TEST(ConfigErrorsName, UnknownTargetSchedule) {
  const std::string cfg = edit(kBase, "plant: switching", "plant: swiching");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "swiching"), "scenario.targets.plant");
  expect_says(r, {"'swiching'", "did you mean 'switching'"});
  expect_lists(r, registry().targets.names());
}

TEST(ConfigErrorsName, BadLabel) {
  const std::string cfg = edit(kBase, "label: hybrid-measured", "label: \"a/b\"");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "a/b"), "strategies[1].label");
}

// ---------------------------------------------------------------- SOPs

TEST(ConfigErrorsSop, NonUnitStateInTargets) {
  const std::string cfg = edit(kBase, "{plant: switching,", "{plant: switching, states: [[1, 0, 0], [0, 0.5, 0]],");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "states:"), "scenario.targets.states[1]");
  expect_says(r, {"unit", "0.5"});
}

TEST(ConfigErrorsSop, WrongLengthStateInTargets) {
  const std::string cfg = edit(kBase, "{plant: switching,", "{plant: switching, states: [[1, 0]],");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "states:"), "scenario.targets.states[0]");
  expect_says(r, {"SOP"});
}

TEST(ConfigErrorsSop, NonUnitStartSop) {
  const std::string cfg = edit(kBase, "start_sop: [0, 0, 1]", "start_sop: [0, 0, 2]");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "start_sop"), "scenario.start_sop");
  expect_says(r, {"unit"});
}

TEST(ConfigErrorsSop, NonUnitFixedTarget) {
  const std::string cfg =
      edit(kBase, "targets: {plant: switching, every: 20, order: random}", "targets: {plant: fixed, state: [1, 1, 0]}");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "state:"), "scenario.targets.state");
  expect_says(r, {"unit"});
}

// ---------------------------------------------------------------- duplicates

TEST(ConfigErrorsDuplicate, DefaultLabels) {
  const std::string cfg = edit(kBase, "label: hybrid-measured, gradient: measured", "gradient: oracle");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "  - {strategy: hybrid, gradient: oracle}"), "strategies[1].label");
  expect_says(r, {"hybrid[oracle]", "twice"});
}

TEST(ConfigErrorsDuplicate, ExplicitLabels) {
  const std::string cfg =
      edit(edit(kBase, "eps: 0.1}", "eps: 0.1, label: same}"), "label: hybrid-measured", "label: same");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "label: same, gradient"), "strategies[1].label");
  expect_says(r, {"'same'", "twice"});
}

TEST(ConfigErrorsDuplicate, KeyGivenTwice) {
  const std::string cfg = edit(kBase, "periods: 50\n", "periods: 50\nperiods: 40\n");
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "periods: 40"), "periods");
}

TEST(ConfigErrorsDuplicate, VariantNames) {
  const std::string cfg = kBase + "variants:\n  - name: a\n  - name: a\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "  - name: a\n  - name: a") + 1, "variants[1].name");
  expect_says(r, {"'a'"});
}

// ---------------------------------------------------------------- files

TEST(ConfigErrorsFile, Missing) {
  const Rejection r = run_rejected(nullptr);
  expect_says(r, {r.file});
  EXPECT_TRUE(contains(r.message, "cannot open") || contains(r.message, "No such file") ||
              contains(r.message, "not found") || contains(r.message, "does not exist"))
      << r.message;
}

TEST(ConfigErrorsFile, ADirectory) {
  TempDir dir;
  const fs::path sub = dir / "conf.d";
  fs::create_directories(sub);
  const auto r = run_poltrack("run '" + sub.string() + "' --out '" + (dir / "out").string() + "'", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(contains(r.err, sub.string())) << r.err;
  EXPECT_FALSE(contains(r.err, "empty")) << "a directory is not an empty file:\n" << r.err;
  EXPECT_TRUE(contains(r.err, "director") || contains(r.err, "not a regular file")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ConfigErrorsFile, UnbalancedFlowMapping) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: 0.1");
  const int line = line_of(cfg, "eps: 0.1");
  const Rejection r = reject(cfg);
  expect_located(r, line, line + 1, "");
  expect_says(r, {"YAML"});
}

TEST(ConfigErrorsFile, UnbalancedFlowSequence) {
  const std::string cfg = edit(kBase, "traces: [0, 1]", "traces: [0, 1");
  const int line = line_of(cfg, "traces:");
  const Rejection r = reject(cfg);
  expect_located(r, line, line + 1, "");
  expect_says(r, {"YAML"});
}

TEST(ConfigErrorsFile, BadIndentation) {
  const std::string cfg = edit(kBase, "seed: 7\n", "seed: 7\n  stray: 3\n");
  const int line = line_of(cfg, "stray");
  const Rejection r = reject(cfg);
  expect_located(r, line - 1, line, "");
  expect_says(r, {"YAML"});
}

TEST(ConfigErrorsFile, Empty) {
  const std::string empty;
  const Rejection r = reject(empty);
  expect_says(r, {r.file, "empty"});
}

TEST(ConfigErrorsFile, OnlyComments) {
  const Rejection r = reject("# nothing here\n# at all\n");
  expect_says(r, {r.file, "empty"});
}

TEST(ConfigErrorsFile, NotAMapping) {
  const Rejection r = reject("- experiment: small\n- trials: 3\n");
  expect_located(r, 1, "");
  expect_says(r, {"mapping"});
}

// Without --out the default results/<experiment>/ must not appear either.
TEST(ConfigErrorsFile, NoDefaultResultsFolder) {
  const std::string cfg = edit(kBase, "eps: 0.1}", "eps: -1}");
  const Rejection r = run_rejected(&cfg, "run '{config}'");
  expect_located(r, line_of(cfg, "eps: -1"), "strategies[0].eps");
}

// ---------------------------------------------------------------- variants

TEST(ConfigErrorsVariant, BadKeyInAVariantScenario) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: base\n"
                          "  - name: slow\n"
                          "    scenario:\n"
                          "      drift: {sped: 100}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "sped"), "variants[1].scenario.drift.sped");
  expect_says(r, {"did you mean 'speed'"});
}

TEST(ConfigErrorsVariant, BadValueInAVariantScenario) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: base\n"
                          "  - name: noisy\n"
                          "    scenario:\n"
                          "      polarimeter: {noise_deg: -0.25}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "noise_deg"), "variants[1].scenario.polarimeter.noise_deg");
  expect_says(r, {">= 0"});
}

TEST(ConfigErrorsVariant, BadKeyInAVariantScenarioSection) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: noisy\n"
                          "    scenario:\n"
                          "      polarimetre: {noise: 0.1}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "polarimetre"), "variants[0].scenario.polarimetre");
  expect_says(r, {"did you mean 'polarimeter'"});
}

TEST(ConfigErrorsVariant, BadKeyInAVariant) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: noisy\n"
                          "    scenaro: {polarimeter: {noise: 0.1}}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "scenaro"), "variants[0].scenaro");
  expect_says(r, {"did you mean 'scenario'"});
}

TEST(ConfigErrorsVariant, BadStrategyInAVariant) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: base\n"
                          "  - name: other\n"
                          "    strategies:\n"
                          "      - {strategy: hybrid, epps: 0.2}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "epps"), "variants[1].strategies[0].epps");
  expect_says(r, {"did you mean 'eps'"});
}

// A variant that switches plant starts from that plant's defaults: the base's
// paper_arcs parameters are not carried over, but its own bad ones are caught.
TEST(ConfigErrorsVariant, PlantSwitchValidatesAgainstTheNewPlant) {
  const std::string cfg = kBase +
                          "variants:\n"
                          "  - name: still\n"
                          "    scenario:\n"
                          "      targets: {plant: fixed, states: [[1, 0, 0]]}\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "states: [[1, 0, 0]]"), "variants[0].scenario.targets.states");
  expect_says(r, {"did you mean 'state'"});
}

// An error in the base scenario is reported at its own key path, even when the
// file has variants (it is not a key of variants[0]).
TEST(ConfigErrorsVariant, BaseErrorKeepsItsOwnKeyPath) {
  const std::string cfg = edit(kBase, "speed: 6283", "sped: 6283") +
                          "variants:\n"
                          "  - name: a\n"
                          "  - name: b\n";
  const Rejection r = reject(cfg);
  expect_located(r, line_of(cfg, "sped"), "scenario.drift.sped");
  EXPECT_FALSE(contains(r.message, "variants[")) << r.message;
}
