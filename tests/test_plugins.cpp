// Plugin libraries (app/plugins.cpp, cmake/PoltrackPlugin.cmake) end to end, through
// the real binary: `poltrack list --plugin`, `poltrack run` with a configuration's
// `plugins:` list or --plugin, the example plugin's physics (examples/plugin, built
// in-tree here), and every refusal — a missing file, a file that is not a plugin,
// a plugin of another version, a name that is already registered — each one line,
// exit status 2, and no output folder.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "framework/core/version.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::Run;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

const fs::path kExample = POLTRACK_TEST_PLUGIN_EXAMPLE;             // examples/plugin, built in-tree
const fs::path kClash = POLTRACK_TEST_PLUGIN_CLASH;                 // registers `hold`
const fs::path kOtherVersion = POLTRACK_TEST_PLUGIN_OTHER_VERSION;  // built as version 0.0.1+abi0
const fs::path kNotAPlugin = POLTRACK_TEST_PLUGIN_NOT_A_PLUGIN;     // a shared library without entry points

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// A small experiment whose strategies and drift are the example plugin's.
std::string plugin_config(const std::string& plugins_line, int trials = 4, int periods = 300) {
  std::ostringstream s;
  s << "experiment: plugins\n"
       "seed: 11\n"
       "trials: "
    << trials
    << "\n"
       "periods: "
    << periods
    << "\n"
       "period: 1.0e-6\n"
    << plugins_line
    << "traces: [0]\n"
       "scenario:\n"
       "  start_sop: [0, 0, 1]\n"
       "  drift: {plant: example_precession, speed: 3000, axis: [0.6, 0.8, 0]}\n"
       "  targets: {plant: fixed, state: [1, 0, 0]}\n"
       "  polarimeter: {noise_deg: 0.25}\n"
       "strategies:\n"
       "  - {strategy: hold}\n"
       "  - {strategy: example_dither}\n";
  return s.str();
}

// The run was refused: exit 2, one line on stderr containing every `part`, nothing on
// stdout, no output folder.
void expect_refused(const Run& r, const fs::path& out, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.status, 2) << r.err << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.err.starts_with("poltrack: ")) << r.err;
  for (const auto& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << "no '" << p << "' in: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(out)) << out << " was created";
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

// Rows of a CSV file as name -> column index plus the rows.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column " << name;
    return static_cast<std::size_t>(it - header.begin());
  }
};

Csv read_csv(const fs::path& p) {
  Csv c;
  std::istringstream in(read_text(p));
  std::string line;
  if (std::getline(in, line)) c.header = split(line, ',');
  while (std::getline(in, line)) c.rows.push_back(split(line, ','));
  return c;
}

TEST(Plugins, ListShowsThePluginsStrategiesAndPlants) {
  TempDir dir;
  const auto r = run_poltrack("list --plugin " + quoted(kExample), dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("  example_dither: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  example_precession: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  hold: "), std::string::npos) << r.out;  // the built-ins stay
  EXPECT_NE(r.out.find("rad/s"), std::string::npos);
  const auto plain = run_poltrack("list", dir.path());
  EXPECT_EQ(plain.out.find("example_dither"), std::string::npos);
}

TEST(Plugins, ConfigurationNamesPluginsRelativeToItsFolder) {
  TempDir dir;
  fs::create_directories(dir / "exp/lib");
  fs::copy_file(kExample, dir / "exp/lib/example.so");
  write_text(dir / "exp/x.yaml", plugin_config("plugins: [lib/example.so]\n"));
  const auto r = run_poltrack("run exp/x.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const Csv trials = read_csv(dir / "out/trials.csv");
  int dither = 0;
  for (const auto& row : trials.rows) dither += row[trials.col("strategy_name")] == "example_dither";
  EXPECT_EQ(dither, 4);
  const std::string manifest = read_text(dir / "out/manifest.json");
  EXPECT_NE(manifest.find("\"plugins\""), std::string::npos);
  EXPECT_NE(manifest.find("lib/example.so"), std::string::npos);
  EXPECT_NE(manifest.find("example_precession"), std::string::npos);
}

TEST(Plugins, CommandLinePluginAndTheSameFileTwiceLoadOnce) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config(""));
  // Without the plugin, its names are unknown.
  const auto missing = run_poltrack("run x.yaml --out out --quiet", dir.path());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("unknown strategy 'example_dither'"), std::string::npos) << missing.err;
  // --plugin before the positional argument and after it.
  const auto r = run_poltrack("run --plugin " + quoted(kExample) + " x.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/trials.csv"));
  // The configuration and the command line name the same library: loaded once.
  write_text(dir / "y.yaml", plugin_config("plugins: [" + kExample.string() + "]\n"));
  const auto twice = run_poltrack("run y.yaml --out out2 --quiet --plugin " + quoted(kExample), dir.path());
  ASSERT_EQ(twice.status, 0) << twice.err;
}

// The drift plant follows its closed form s0 cos θ + (a × s0) sin θ + a (a·s0)(1 − cos θ),
// θ = ω k T, and the hill climber does better than holding the initial voltages.
TEST(Plugins, ExamplePrecessionFollowsItsClosedFormAndDitherTracks) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config("plugins: ['" + kExample.string() + "']\n", 4, 2000));
  const auto r = run_poltrack("run x.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const Csv tr = read_csv(dir / "out/traces/0-default/example_dither/trial_0.csv");
  ASSERT_EQ(tr.rows.size(), 2000u);
  const double omega = 3000.0, period = 1e-6;
  const Eigen::Vector3d a(0.6, 0.8, 0.0), s0(0, 0, 1);
  double worst = 0.0;
  for (const auto& row : tr.rows) {
    const double k = std::stod(row[tr.col("period")]);
    const double th = omega * k * period;
    const Eigen::Vector3d want = s0 * std::cos(th) + a.cross(s0) * std::sin(th) + a * a.dot(s0) * (1 - std::cos(th));
    const Eigen::Vector3d got(std::stod(row[tr.col("s_in1")]), std::stod(row[tr.col("s_in2")]),
                              std::stod(row[tr.col("s_in3")]));
    worst = std::max(worst, (got - want).norm());
    for (const char* v : {"va_1", "vc_1"}) EXPECT_TRUE(std::isfinite(std::stod(row[tr.col(v)])));
  }
  EXPECT_LT(worst, 1e-9);
  const Csv trials = read_csv(dir / "out/trials.csv");
  double hold = 0.0, dither = 0.0;
  for (const auto& row : trials.rows) {
    const double c = std::stod(row[trials.col("chord_mean")]);
    (row[trials.col("strategy_name")] == "hold" ? hold : dither) += c;
  }
  EXPECT_LT(dither, 0.5 * hold) << "dither " << dither / 4 << ", hold " << hold / 4;
}

TEST(Plugins, MissingFileIsRefused) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config("plugins:\n  - build/nothing.so\n"));
  expect_refused(
      run_poltrack("run x.yaml --out out --quiet", dir.path()), dir / "out",
      {"x.yaml:7:5: plugins[0]: no such plugin file 'build/nothing.so'", (dir / "build/nothing.so").string()});
  write_text(dir / "y.yaml", plugin_config(""));
  expect_refused(run_poltrack("run y.yaml --plugin gone.so --out out --quiet", dir.path()), dir / "out",
                 {"poltrack: command line: --plugin: no such plugin file 'gone.so'"});
  const auto list = run_poltrack("list --plugin gone.so", dir.path());
  EXPECT_EQ(list.status, 2);
  EXPECT_NE(list.err.find("poltrack: command line: --plugin: no such plugin file 'gone.so'"), std::string::npos)
      << list.err;
}

TEST(Plugins, AFileThatIsNoPluginIsRefused) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config(""));
  write_text(dir / "notes.txt", "not a library\n");
  expect_refused(
      run_poltrack("run x.yaml --plugin notes.txt --out out --quiet", dir.path()), dir / "out",
      {"--plugin: 'notes.txt' (" + (dir / "notes.txt").string() + ") is not a poltrack plugin: ", "notes.txt: "});
  expect_refused(run_poltrack("run x.yaml --plugin " + quoted(kNotAPlugin) + " --out out --quiet", dir.path()),
                 dir / "out", {"is not a poltrack plugin: ", "undefined symbol: poltrack_plugin_version"});
  expect_refused(run_poltrack("run x.yaml --plugin " + quoted(dir.path()) + " --out out --quiet", dir.path()),
                 dir / "out", {"is a directory, not a plugin library"});
}

TEST(Plugins, AnotherVersionIsRefusedWithBothVersions) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config("plugins: ['" + kOtherVersion.string() + "']\n"));
  expect_refused(run_poltrack("run x.yaml --out out --quiet", dir.path()), dir / "out",
                 {"plugins[0]: plugin '" + kOtherVersion.string() + "' was built for poltrack 0.0.1+abi0",
                  std::string("this is poltrack ") + POLTRACK_PLUGIN_VERSION, "rebuild it"});
}

TEST(Plugins, ANameThatExistsIsRefusedWithBothSources) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config(""));
  expect_refused(run_poltrack("run x.yaml --plugin " + quoted(kClash) + " --out out --quiet", dir.path()), dir / "out",
                 {"plugin '" + kClash.string() + "' registers the strategy 'hold'",
                  "which is already a built-in strategy: rename it"});
  // Two copies of one plugin: the second clashes with the first.
  fs::copy_file(kExample, dir / "a.so");
  fs::copy_file(kExample, dir / "b.so");
  expect_refused(run_poltrack("run x.yaml --plugin a.so --plugin b.so --out out --quiet", dir.path()), dir / "out",
                 {"'b.so' (" + (dir / "b.so").string() + ") registers the strategy 'example_dither'",
                  "which plugin " + fs::canonical(dir / "a.so").string() + " already registered"});
}

TEST(Plugins, PluginsKeyIsValidated) {
  TempDir dir;
  write_text(dir / "x.yaml", plugin_config("plugins: lib.so\n"));
  expect_refused(run_poltrack("run x.yaml --out out --quiet", dir.path()), dir / "out",
                 {"x.yaml:6:10: plugins: expected a list of plugin library files"});
  write_text(dir / "y.yaml", plugin_config("plugins: [[a.so]]\n"));
  expect_refused(run_poltrack("run y.yaml --out out --quiet", dir.path()), dir / "out", {"y.yaml:6:11: plugins[0]: "});
}

}  // namespace

// A FIFO, an empty path, and a registration that throws what is not a std::exception:
// each one message naming the plugin, exit status 2, nothing written — never a hang
// (dlopen waits on a FIFO) or an abort.
TEST(Plugins, AFifoAnEmptyPathAndAForeignExceptionAreRefused) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "p.so").c_str(), 0644), 0);
  write_text(dir / "x.yaml", plugin_config(""));
  expect_refused(run_poltrack("run x.yaml --plugin p.so --out out --quiet", dir.path(), 30), dir / "out",
                 {"poltrack: command line: --plugin: plugin 'p.so'", "is not a regular file"});
  write_text(dir / "y.yaml", plugin_config("plugins: [p.so]\n"));
  expect_refused(run_poltrack("run y.yaml --out out --quiet", dir.path(), 30), dir / "out",
                 {"y.yaml:", "plugins[0]: plugin 'p.so'", "is not a regular file"});
  expect_refused(run_poltrack("run x.yaml --plugin '' --out out --quiet", dir.path(), 30), dir / "out",
                 {"poltrack: command line: --plugin: an empty path: give a plugin library file"});
  expect_refused(
      run_poltrack(std::string("run x.yaml --plugin '") + POLTRACK_TEST_PLUGIN_THROW_INT + "' --out out --quiet",
                   dir.path(), 30),
      dir / "out", {"failed to register its plugins: it threw something that is not a std::exception"});
}
