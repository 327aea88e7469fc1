// Units where users write them (framework/config/units.hpp): every dimension's
// every accepted unit against values worked out by hand, a wrong unit, a bare
// number, units in sweeps; and the plausibility warnings of each documented range,
// on the console, in the manifest, and as errors under --strict.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "framework/config/schema.hpp"
#include "framework/config/units.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::InputError;
using poltrack::Tree;
using poltrack::Where;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::small_config;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double in(const std::string& text, const std::string& unit) {
  return poltrack::parse_quantity(Tree::text(text), Where{"t.yaml", "x"}, poltrack::any_finite(), unit);
}

std::string error_of(const std::string& text, const std::string& unit) {
  try {
    in(text, unit);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// small_config with one line replaced.
std::string with(const std::string& from, const std::string& to) {
  std::string c = small_config(2, 100);
  const auto at = c.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return c.replace(at, from.size(), to);
}

}  // namespace

TEST(Units, EveryAcceptedUnitOfEveryDimension) {
  struct Case {
    const char* text;
    const char* unit;
    double value;
  };
  const Case cases[] = {{"2 s", "s", 2.0},
                        {"2 ms", "s", 2e-3},
                        {"1 us", "s", 1e-6},
                        {"1 µs", "s", 1e-6},
                        {"3 ns", "s", 3e-9},
                        {"4 ps", "s", 4e-12},
                        {"2 rad", "rad", 2.0},
                        {"5 mrad", "rad", 5e-3},
                        {"7 urad", "rad", 7e-6},
                        {"7 µrad", "rad", 7e-6},
                        {"0.25 deg", "rad", 0.25 * kDeg},
                        {"90 °", "rad", std::numbers::pi / 2},
                        {"1 rad", "deg", 180.0 / std::numbers::pi},
                        {"3 deg", "deg", 3.0},
                        {"1000 mrad", "deg", 180.0 / std::numbers::pi},
                        {"6 rad/s", "rad/s", 6.0},
                        {"100 krad/s", "rad/s", 1e5},
                        {"2 Mrad/s", "rad/s", 2e6},
                        {"1 Grad/s", "rad/s", 1e9},
                        {"180 deg/s", "rad/s", std::numbers::pi},
                        {"71.6 Hz", "Hz", 71.6},
                        {"2 kHz", "Hz", 2e3},
                        {"3 MHz", "Hz", 3e6},
                        {"1 GHz", "Hz", 1e9},
                        {"5 1/s", "Hz", 5.0},
                        {"30 Hz", "1/s", 30.0},
                        {"10 mV", "V", 0.01},
                        {"2 V", "V", 2.0},
                        {"3 uV", "V", 3e-6},
                        {"3 µV", "V", 3e-6},
                        {"1 kV", "V", 1e3},
                        {"2 GiB", "MiB", 2048.0},
                        {"512 KiB", "MiB", 0.5},
                        {"1 TiB", "MiB", 1048576.0},
                        {"3 dB", "dB", 3.0},
                        {"-3 dB", "dB", -3.0},
                        {"1us", "s", 1e-6},
                        {"  2.5e3   Hz ", "Hz", 2500.0},
                        {"+4 V", "V", 4.0}};
  for (const Case& c : cases) EXPECT_NEAR(in(c.text, c.unit), c.value, 1e-12 * std::abs(c.value)) << c.text;
}

TEST(Units, ABareNumberIsInTheOptionsOwnUnit) {
  EXPECT_EQ(in("1e-6", "s"), 1e-6);
  EXPECT_EQ(in("0.25", "deg"), 0.25);
  EXPECT_EQ(in("7", ""), 7.0);
}

TEST(Units, AWrongUnitNamesTheAcceptedOnes) {
  EXPECT_NE(
      error_of("1 usec", "s").find("t.yaml: x: unknown unit 'usec' for a value in s; accepted: s, ms, us, µs, ns, ps"),
      std::string::npos)
      << error_of("1 usec", "s");
  EXPECT_NE(error_of("1 V", "rad/s").find("accepted: rad/s, krad/s, Mrad/s, Grad/s, deg/s"), std::string::npos);
  EXPECT_NE(error_of("1 us", "").find("expected a number, got '1 us'"), std::string::npos) << error_of("1 us", "");
  EXPECT_NE(error_of("fast", "s").find("expected a number, plain (in s) or with a unit (s, ms"), std::string::npos);
  EXPECT_NE(error_of("inf s", "s"), "");
}

TEST(Units, AnOptionWithoutATableTakesItsOwnUnitOnly) {
  const Where w{"t.yaml", "periods"};
  EXPECT_EQ(poltrack::parse_integer_quantity(Tree::text("5 periods"), w, poltrack::any_finite(), "periods"), 5);
  EXPECT_THROW(poltrack::parse_integer_quantity(Tree::text("5 s"), w, poltrack::any_finite(), "periods"), InputError);
  EXPECT_THROW(poltrack::parse_integer_quantity(Tree::text("1 ms"), w, poltrack::any_finite(), "s"), InputError)
      << "an integer option: 1 ms is not a whole number of seconds";
}

TEST(Units, ValuesWrittenWithUnitsRunAsTheirSiNumbers) {
  TempDir dir;
  write_text(dir / "si.yaml", small_config(2, 100));
  std::string u = with("period: 1.0e-6", "period: 1 us");
  u.replace(u.find("speed: 6283.185307179586"), 24, "speed: 6.283185307179586 krad/s");
  u.replace(u.find("noise: 0}"), 9, "noise: 0 deg}");
  write_text(dir / "u.yaml", u);
  ASSERT_EQ(run_poltrack("run si.yaml --quiet --out si", dir.path()).status, 0);
  const auto r = run_poltrack("run u.yaml --quiet --out u", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(dir / "u/trials.csv"), read_text(dir / "si/trials.csv"));
  const auto a = nlohmann::json::parse(read_text(dir / "u/manifest.json"));
  const auto b = nlohmann::json::parse(read_text(dir / "si/manifest.json"));
  EXPECT_EQ(a["config_identity"], b["config_identity"]);
}

TEST(Units, SweepValuesWithUnitsAreWrittenInTheOptionsUnit) {
  TempDir dir;
  write_text(dir / "list.yaml", with("speed: 6283.185307179586", "speed: [1 krad/s, 10 krad/s]"));
  write_text(dir / "range.yaml", with("speed: 6283.185307179586", "speed: {from: 1 krad/s, to: 10 krad/s, steps: 2}"));
  for (const char* f : {"list", "range"}) {
    const auto r = run_poltrack(std::string("run ") + f + ".yaml --quiet --out " + f, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(poltrack::test::csv_column(dir / f / "summary.csv", "drift.speed"),
              (std::vector<std::string>{"1000", "1000", "10000", "10000"}))
        << f;
  }
  write_text(dir / "mixed.yaml", with("speed: 6283.185307179586", "speed: {from: 1 krad/s, to: 10000, steps: 2}"));
  const auto mixed = run_poltrack("run mixed.yaml --quiet --out mixed", dir.path());
  EXPECT_EQ(mixed.status, 2);
  EXPECT_NE(mixed.err.find("speed.to: give from and to in one unit (from is in 'krad/s')"), std::string::npos)
      << mixed.err;
}

// Each documented plausible range: the warning, located, with its likely mistake.
TEST(Units, ImplausibleValuesAreWarnedOfWithTheLikelyMistake) {
  struct Case {
    const char* from;
    const char* to;
    const char* warning;
  };
  const Case cases[] = {
      {"noise: 0}", "noise: 1}",
       "scenario.polarimeter.noise: 1 rad is outside the plausible range <= 0.174533 rad; "
       "did you mean 1 deg?"},
      {"noise: 0}", "noise_deg: 20}",
       "scenario.polarimeter.noise_deg: 20 deg is outside the plausible range <= 10 deg"},
      {"period: 1.0e-6", "period: 1",
       "period: 1 s is outside the plausible range 1e-09 to 0.001 s; did you mean 1 us?"},
      {"period: 1.0e-6", "period: 0.1 ns", "period: 1e-10 s is outside the plausible range 1e-09 to 0.001 s"},
      {"v_limit: 70", "v_limit: 500", "scenario.device.v_limit: 500 V is outside the plausible range 1 to 200 V"},
      {"error_sd: 0.1}", "error_sd: 100}",
       "scenario.calibration.error_sd: 100 V is outside the plausible range <= 5 V; did you mean 100 mV?"},
      {"speed: 6283.185307179586", "speed: 2 Mrad/s",
       "scenario.drift.speed: 2e+06 rad/s turns the SOP by 2 rad in a loop period of 1e-06 s: above pi/2 per period "
       "its sampled metrics alias"}};
  for (const Case& c : cases) {
    TempDir dir;
    write_text(dir / "x.yaml", with(c.from, c.to));
    const auto r = run_poltrack("run x.yaml --quiet --trials 1 --out out", dir.path());
    ASSERT_EQ(r.status, 0) << c.to << ": " << r.err;
    EXPECT_NE(r.err.find(std::string("poltrack: warning: x.yaml:")), std::string::npos) << c.to << ": " << r.err;
    EXPECT_NE(r.err.find(c.warning), std::string::npos) << c.to << ": " << r.err;
    const auto m = nlohmann::json::parse(read_text(dir / "out/manifest.json"));
    ASSERT_TRUE(m.contains("warnings")) << c.to;
    EXPECT_NE(m["warnings"].dump().find(c.warning), std::string::npos) << c.to << ": " << m["warnings"].dump();
    // --strict: the warning is an error, and nothing is written.
    const auto strict = run_poltrack("run x.yaml --quiet --strict --out strict", dir.path());
    EXPECT_EQ(strict.status, 2) << c.to;
    EXPECT_NE(strict.err.find(c.warning), std::string::npos) << strict.err;
    EXPECT_NE(strict.err.find("--strict: the warnings above are errors"), std::string::npos) << strict.err;
    EXPECT_FALSE(fs::exists(dir / "strict")) << c.to;
  }
}

TEST(Units, APlausibleConfigurationHasNoWarnings) {
  TempDir dir;
  write_text(dir / "x.yaml", small_config(2, 100));
  const auto r = run_poltrack("run x.yaml --quiet --strict --out out", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(read_text(dir / "out/manifest.json")).contains("warnings"));
}

TEST(Units, ListShowsEachPlausibleRange) {
  TempDir dir;
  const auto r = run_poltrack("list", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* p : {"plausible <= 0.174533 rad]", "plausible <= 10 deg]", "plausible 1e-09 to 0.001 s]",
                        "plausible 1 to 200 V]", "plausible <= 5 V]"})
    EXPECT_NE(r.out.find(p), std::string::npos) << p;
}
