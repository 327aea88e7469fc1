// The 2D figures from a results folder (render/comparison.cpp, render/ecdf.cpp): a
// metric against a sweep axis with CI bands, from the summary.csv of a real small sweep
// run; recovery ECDFs from hand-written recovery.csv files. Rendered with PLplot's
// pngcairo device and read back.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "framework/core/error.hpp"
#include "render/comparison.hpp"
#include "render/ecdf.hpp"
#include "render/image.hpp"
#include "render/plplot_figure.hpp"
#include "render/strategy_style.hpp"
#include "tests/image_support.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::render;
using poltrack::test::count_color;
using poltrack::test::read_text;
using poltrack::test::TempDir;
using poltrack::test::write_text;
namespace fs = std::filesystem;

namespace {

bool is_white(const Image& img, int x, int y) {
  const auto* p = img.at(x, y);
  return p[0] == 255 && p[1] == 255 && p[2] == 255;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// A hand-written manifest, read as render reads one (its list of files may be left out).
poltrack::Manifest manifest_of(nlohmann::json j) {
  if (!j.contains("files")) j["files"] = nlohmann::json::array();
  return poltrack::manifest_from_json(j, "manifest.json");
}

// One real run, shared by the comparison tests: drift speed swept over three values,
// two strategies (hybrid with the oracle gradient, hybrid with the measured one).
struct SweepRun {
  TempDir dir;
  fs::path out;
  poltrack::Manifest manifest;
  SweepRun() {
    std::string cfg = poltrack::test::small_config(10, 150);  // enough trials for an interval
    cfg.replace(cfg.find("traces: [0, 1]\n"), 15, "");
    const std::string speed = "speed: 6283.185307179586";
    cfg.replace(cfg.find(speed), speed.size(), "speed: [1000, 10000, 100000]");
    write_text(dir / "c.yaml", cfg);
    const auto run = poltrack::test::run_poltrack("run c.yaml --out out --quiet", dir.path());
    if (run.status != 0) throw std::runtime_error("poltrack run failed: " + run.err);
    out = dir / "out";
    manifest = poltrack::parse_manifest(read_text(out / "manifest.json"), "manifest.json");
  }
};

const SweepRun& sweep_run() {
  static const auto run = std::make_unique<SweepRun>();
  return *run;
}

}  // namespace

TEST(ComparisonFigure, OneLineAndBandPerStrategyAtTheAskedSize) {
  const SweepRun& run = sweep_run();
  TempDir figs;
  ComparisonOptions opt;
  opt.metrics = {"chord_mean"};
  const auto files = render_comparisons(run.out, run.manifest, opt, figs.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], figs / "comparison-default-drift.speed-chord_mean.png");
  for (const auto& e : fs::directory_iterator(figs.path()))
    EXPECT_EQ(e.path().filename(), files[0].filename()) << "left behind: " << e.path();

  const Image img = read_png(files[0]);
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 650);
  EXPECT_TRUE(is_white(img, 0, 0));
  EXPECT_TRUE(is_white(img, img.width - 1, img.height - 1));
  // Each strategy's line (beyond its legend sample) and its translucent band, in the
  // strategy's own colour.
  int strategies = 0;
  for (const auto& s : run.manifest.strategies) {
    if (s.point != 0) continue;
    ++strategies;
    const PlColor c = strategy_style(s.label, s.oracle).color;
    EXPECT_GT(count_color(img, c, 12), 400) << "line " << s.label;
    EXPECT_GT(count_color(img, blend_on_white(c, kComparisonBandAlpha), 3), 150) << "band " << s.label;
  }
  EXPECT_EQ(strategies, 2);
  EXPECT_LT(count_color(img, palette_color(2), 12), 5);  // no colour of another strategy

  // The default metrics, another size.
  opt = ComparisonOptions{};
  opt.width = 640;
  opt.height = 480;
  const auto both = render_comparisons(run.out, run.manifest, opt, figs.path());
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[1].filename(), "comparison-default-drift.speed-track_chord_p99.png");
  EXPECT_EQ(read_png(both[1]).width, 640);
  EXPECT_EQ(read_png(both[1]).height, 480);
}

TEST(ComparisonFigure, UnknownMetricNamesTheValidOnes) {
  const SweepRun& run = sweep_run();
  TempDir figs;
  ComparisonOptions opt;
  opt.metrics = {"chord_mean", "chord_men"};
  try {
    render_comparisons(run.out, run.manifest, opt, figs.path());
    FAIL() << "expected poltrack::Error";
  } catch (const poltrack::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("chord_men"), std::string::npos) << what;
    EXPECT_NE(what.find("chord_mean, "), std::string::npos) << what;
    EXPECT_NE(what.find("track_chord_p99"), std::string::npos) << what;
  }
  EXPECT_TRUE(fs::is_empty(figs.path()));
}

TEST(ComparisonFigure, MissingOrBrokenSummaryNamesFileAndLine) {
  const SweepRun& run = sweep_run();
  TempDir copy, figs;
  const ComparisonOptions opt;
  fs::copy_file(run.out / "manifest.json", copy / "manifest.json");
  std::string what = error_of([&] { render_comparisons(copy.path(), run.manifest, opt, figs.path()); });
  EXPECT_NE(what.find((copy / "summary.csv").string()), std::string::npos) << what;
  // The intervals' trials.csv, which the manifest lists, missing: named too.
  fs::copy_file(run.out / "summary.csv", copy / "summary.csv");
  what = error_of([&] { render_comparisons(copy.path(), run.manifest, opt, figs.path()); });
  EXPECT_NE(what.find((copy / "trials.csv").string()), std::string::npos) << what;
  fs::copy_file(run.out / "trials.csv", copy / "trials.csv");

  // Line 3 (the second data row) with a field missing, then with a non-number.
  std::istringstream in(read_text(run.out / "summary.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GE(lines.size(), 7u);  // header + 3 speeds × 2 strategies
  auto write_with_line3 = [&](const std::string& l3) {
    std::string text;
    for (std::size_t i = 0; i < lines.size(); ++i) text += (i == 2 ? l3 : lines[i]) + "\n";
    write_text(copy / "summary.csv", text);
  };
  write_with_line3(lines[2].substr(0, lines[2].rfind(',')));
  what = error_of([&] { render_comparisons(copy.path(), run.manifest, opt, figs.path()); });
  EXPECT_NE(what.find((copy / "summary.csv").string() + ":3: "), std::string::npos) << what;

  std::string bad = lines[2];
  std::size_t col = 0;  // of chord_mean_mean
  {
    std::istringstream header(lines[0]);
    std::string name;
    while (std::getline(header, name, ',') && name != "chord_mean_mean") ++col;
    ASSERT_EQ(name, "chord_mean_mean");
  }
  std::size_t pos = 0;
  for (std::size_t i = 0; i < col; ++i) pos = bad.find(',', pos) + 1;
  bad.replace(pos, bad.find(',', pos) - pos, "0.1x");
  write_with_line3(bad);
  what = error_of([&] { render_comparisons(copy.path(), run.manifest, opt, figs.path()); });
  EXPECT_NE(what.find("summary.csv:3: column 'chord_mean_mean': '0.1x' is not a number"), std::string::npos) << what;
  EXPECT_TRUE(fs::is_empty(figs.path()));

  // Only the first speed: no axis with two values, no figure.
  write_text(copy / "summary.csv", lines[0] + "\n" + lines[1] + "\n" + lines[2] + "\n");
  EXPECT_TRUE(render_comparisons(copy.path(), run.manifest, opt, figs.path()).empty());
}

TEST(ComparisonFigure, StrategyAxesAndOtherAxesMakeTheLines) {
  // Two axes: drift.speed (a scenario axis) and h.eps (a parameter of strategy h).
  TempDir dir;
  std::string csv =
      "variant,point,drift.speed,h.eps,strategy,strategy_name,oracle,trials,chord_mean_mean,chord_mean_sd,"
      "chord_mean_ci95_lo,chord_mean_ci95_hi,chord_mean_n\n";
  int point = 0;
  for (double speed : {3000.0, 30000.0}) {
    const double s = speed / 3000.0;
    csv += fmt::format("default,{},{},,hybrid[oracle],hybrid,1,10,{},0.01,{},{},10\n", point, speed, 0.05 * s,
                       0.045 * s, 0.055 * s);
    for (double eps : {0.05, 0.2})
      csv += fmt::format("default,{},{},{},h[eps={}],hybrid,0,10,{},0.01,{},{},10\n", point, speed, eps, eps,
                         (0.1 + eps) * s, (0.09 + eps) * s, (0.11 + eps) * s);
    ++point;
  }
  write_text(dir / "summary.csv", csv);
  // The manifest says which labels a strategy's own sweep made (not their spelling).
  nlohmann::json strategies = nlohmann::json::array();
  for (int p : {0, 1})
    for (const char* eps : {"0.05", "0.2"})
      strategies.push_back({{"point", p},
                            {"strategy", fmt::format("h[eps={}]", eps)},
                            {"base", "h"},
                            {"sweep", {{{"axis", "h.eps"}, {"param", "eps"}, {"value", eps}}}}});
  const poltrack::Manifest manifest =
      manifest_of({{"config", {{"axes", {"drift.speed", "h.eps"}}}},
                   {"axis_units", {{"drift.speed", "rad/s"}}},
                   {"metrics", {{"chord_mean", {{"unit", "1"}, {"definition", "mean chord error"}}}}},
                   {"strategies", strategies}});
  ComparisonOptions opt;
  opt.metrics = {"chord_mean"};
  const auto files = render_comparisons(dir.path(), manifest, opt, dir / "figs");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "comparison-default-drift.speed-chord_mean.png");
  EXPECT_EQ(files[1].filename(), "comparison-default-h.eps-chord_mean.png");
  // Against speed: hybrid[oracle], h[eps=0.05], h[eps=0.2]; against eps: h at each speed.
  const Image by_speed = read_png(files[0]), by_eps = read_png(files[1]);
  for (const auto& [label, oracle] : {std::pair{"hybrid[oracle]", true}, {"h[eps=0.05]", false}, {"h[eps=0.2]", false}})
    EXPECT_GT(count_color(by_speed, strategy_style(label, oracle).color, 12), 300) << label;
  // Against eps, one line of h per speed: h's colour.
  EXPECT_GT(count_color(by_eps, strategy_style("h", false).color, 12), 600);

  opt.axes = {"h.eps"};
  EXPECT_EQ(render_comparisons(dir.path(), manifest, opt, dir / "figs").size(), 1u);
  opt.axes = {"drift.sped"};
  EXPECT_NE(error_of([&] { render_comparisons(dir.path(), manifest, opt, dir / "figs"); }).find("drift.speed, h.eps"),
            std::string::npos);
}

TEST(ComparisonFigure, ForcedLogScalesNeedPositiveValues) {
  TempDir dir;
  write_text(dir / "summary.csv",
             "variant,point,polarimeter.noise,strategy,strategy_name,oracle,trials,frac_mean,frac_sd,frac_ci95_lo,"
             "frac_ci95_hi,frac_n\n"
             "default,0,0,a,hybrid,0,5,0,0,0,0,5\n"
             "default,1,0.01,a,hybrid,0,5,0.2,0.1,0.1,0.3,5\n");
  const poltrack::Manifest manifest =
      manifest_of({{"config", {{"axes", {"polarimeter.noise"}}}},
                   {"metrics", {{"frac", {{"unit", "1"}, {"definition", "a fraction"}}}}}});
  ComparisonOptions opt;
  opt.metrics = {"frac"};
  EXPECT_EQ(render_comparisons(dir.path(), manifest, opt, dir / "figs").size(), 1u);  // automatic: linear
  opt.x_scale = AxisScale::log;
  EXPECT_NE(error_of([&] {
              render_comparisons(dir.path(), manifest, opt, dir / "figs");
            }).find("log x scale needs positive values of polarimeter.noise"),
            std::string::npos);
  opt.x_scale = AxisScale::linear;
  opt.y_scale = AxisScale::log;
  EXPECT_NE(error_of([&] {
              render_comparisons(dir.path(), manifest, opt, dir / "figs");
            }).find("log y scale needs positive means of frac"),
            std::string::npos);
}

namespace {

const char* kRecoveryHeader =
    "variant,point,drift.speed,strategy,strategy_name,oracle,threshold,periods,recovered,events\n";

// Point 0: "fast" recovers every change within 1 period, "slow" only after 5..200
// periods and 5 changes never, the oracle 38 of 40 at once. Point 1: no target changes.
std::string recovery_fixture() {
  return std::string(kRecoveryHeader) +
         "default,0,1000,fast,hybrid,0,0.1,0,10,40\n"
         "default,0,1000,fast,hybrid,0,0.1,1,40,40\n"
         "default,0,1000,slow,sgd,0,0.1,5,10,40\n"
         "default,0,1000,slow,sgd,0,0.1,50,30,40\n"
         "default,0,1000,slow,sgd,0,0.1,200,35,40\n"
         "default,0,1000,oracle,oracle,1,0.1,1,38,40\n"
         "default,0,1000,fast,hybrid,0,0.01,1,20,40\n"
         "default,0,1000,fast,hybrid,0,0.01,3,40,40\n"
         "default,0,1000,slow,sgd,0,0.01,,0,40\n"
         "default,0,1000,oracle,oracle,1,0.01,1,40,40\n"
         "default,1,100000,fast,hybrid,0,0.1,,0,0\n"
         "default,1,100000,slow,sgd,0,0.1,,0,0\n"
         "default,1,100000,oracle,oracle,1,0.1,,0,0\n"
         "default,1,100000,fast,hybrid,0,0.01,,0,0\n";
}

const poltrack::Manifest kMinimalManifest = manifest_of({{"axis_units", {{"drift.speed", "rad/s"}}}});

// Pixel of (n periods, fraction y) in an ECDF figure whose largest n is nmax.
std::pair<int, int> ecdf_pixel(const Image& img, double n, double y, double nmax) {
  const double wx1 = (1.0 + kEcdfXMargin) * std::log10(std::max(nmax, 10.0));
  const double fx = kEcdfViewport[0] + std::log10(n) / wx1 * (kEcdfViewport[1] - kEcdfViewport[0]);
  const double fy = kEcdfViewport[2] +
                    (y - kEcdfYRange[0]) / (kEcdfYRange[1] - kEcdfYRange[0]) * (kEcdfViewport[3] - kEcdfViewport[2]);
  return {static_cast<int>(std::lround(fx * img.width)), static_cast<int>(std::lround((1.0 - fy) * img.height))};
}

}  // namespace

TEST(EcdfFigure, StaircasesPerStrategyWithTheOracleDashedInBlack) {
  TempDir dir;
  write_text(dir / "recovery.csv", recovery_fixture());
  const auto files = render_ecdfs(dir.path(), kMinimalManifest, EcdfOptions{}, dir / "figs");
  ASSERT_EQ(files.size(), 1u);  // point 1 has no target changes
  EXPECT_EQ(files[0], dir / "figs" / "ecdf-0-default-speed=1000-recover0p1.png");
  const Image img = read_png(files[0]);
  ASSERT_EQ(img.width, 900);
  ASSERT_EQ(img.height, 650);
  EXPECT_TRUE(is_white(img, 0, 0));
  const PlColor fast = strategy_style("fast", false).color, slow = strategy_style("slow", false).color;
  EXPECT_GT(count_color(img, fast, 12), 400);
  EXPECT_GT(count_color(img, slow, 12), 400);

  // Top left of the plot (n in [1, 1.8], fraction 1): the fast strategy, not the slow one.
  {
    const auto [x0, y0] = ecdf_pixel(img, 1.0, 1.0, 200);
    const auto [x1, y1] = ecdf_pixel(img, 1.8, 1.0, 200);
    EXPECT_GT(count_color(img, fast, 12, x0 + 3, y0 - 4, x1, y1 + 5), 60);
    EXPECT_EQ(count_color(img, slow, 12, x0 + 3, y0 - 4, x1, y1 + 5), 0);
  }
  // Bottom left (n in [1, 4], fraction 0): the slow one, not the fast one.
  {
    const auto [x0, y0] = ecdf_pixel(img, 1.0, 0.0, 200);
    const auto [x1, y1] = ecdf_pixel(img, 4.0, 0.0, 200);
    EXPECT_GT(count_color(img, slow, 12, x0 + 3, y0 - 4, x1, y1 + 5), 60);
    EXPECT_EQ(count_color(img, fast, 12, x0 + 3, y0 - 4, x1, y1 + 5), 0);
  }
  // The slow strategy between 50 and 200 periods at 30/40, and not at 35/40 there.
  {
    const auto [x0, y0] = ecdf_pixel(img, 60.0, 0.75, 200);
    const auto [x1, y1] = ecdf_pixel(img, 180.0, 0.75, 200);
    EXPECT_GT(count_color(img, slow, 12, x0, y0 - 3, x1, y1 + 4), 60);
    const auto [u0, v0] = ecdf_pixel(img, 60.0, 0.875, 200);
    EXPECT_EQ(count_color(img, slow, 12, u0, v0 - 2, x1, v0 + 3), 0);
  }
  // The oracle at 38/40 = 0.95 all along: black dashes (black columns interrupted by gaps).
  {
    const auto [x0, y] = ecdf_pixel(img, 1.3, 0.95, 200);
    const auto [x1, y_] = ecdf_pixel(img, 150.0, 0.95, 200);
    int black_columns = 0, runs = 0;
    bool prev = false;
    for (int x = x0; x < x1; ++x) {
      bool black = false;
      for (int yy = y - 3; yy <= y + 3; ++yy) {
        const auto* p = img.at(x, yy);
        black = black || (p[0] < 50 && p[1] < 50 && p[2] < 50);
      }
      black_columns += black;
      runs += black && !prev;
      prev = black;
    }
    EXPECT_GT(black_columns, (x1 - x0) / 3);
    EXPECT_LT(black_columns, (x1 - x0) * 9 / 10);
    EXPECT_GE(runs, 8);
  }
}

TEST(EcdfFigure, ThresholdsAreSelectableAndUnknownOnesListTheOthers) {
  TempDir dir;
  write_text(dir / "recovery.csv", recovery_fixture());
  EcdfOptions opt;
  opt.thresholds = {0.1, 0.01};
  opt.width = 500;
  opt.height = 400;
  const auto files = render_ecdfs(dir.path(), kMinimalManifest, opt, dir / "figs");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[1].filename(), "ecdf-0-default-speed=1000-recover0p01.png");
  EXPECT_EQ(read_png(files[1]).width, 500);
  EXPECT_EQ(read_png(files[1]).height, 400);

  opt.thresholds = {0.05};
  try {
    render_ecdfs(dir.path(), kMinimalManifest, opt, dir / "figs");
    FAIL() << "expected poltrack::Error";
  } catch (const poltrack::Error& e) {
    EXPECT_NE(std::string(e.what()).find("0.05"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.1, 0.01"), std::string::npos) << e.what();
  }
}

TEST(EcdfFigure, NoFigureWithoutTargetChangesAndNoReferenceWithoutOracle) {
  TempDir dir;
  write_text(dir / "recovery.csv", std::string(kRecoveryHeader) + "default,0,1000,fast,hybrid,0,0.1,,0,0\n");
  EXPECT_TRUE(render_ecdfs(dir.path(), kMinimalManifest, EcdfOptions{}, dir / "figs").empty());
  EXPECT_FALSE(fs::exists(dir / "figs" / "ecdf-0-default-speed=1000-recover0p1.png"));

  write_text(dir / "recovery.csv", std::string(kRecoveryHeader) +
                                       "default,0,1000,fast,hybrid,0,0.1,1,4,5\n"
                                       "default,0,1000,stuck,hold,0,0.1,,0,5\n");
  const auto files = render_ecdfs(dir.path(), kMinimalManifest, EcdfOptions{}, dir / "figs");
  ASSERT_EQ(files.size(), 1u);
  const Image img = read_png(files[0]);
  const PlColor fast = strategy_style("fast", false).color, stuck = strategy_style("stuck", false).color;
  EXPECT_GT(count_color(img, fast, 12), 300);
  EXPECT_GT(count_color(img, stuck, 12), 300);  // along 0
  // Without a reference there are no black dashes at the fast strategy's 4/5.
  const auto [x0, y] = ecdf_pixel(img, 1.3, 0.8, 10);
  const auto [x1, y_] = ecdf_pixel(img, 8.0, 0.8, 10);
  EXPECT_GT(count_color(img, fast, 12, x0, y - 3, x1, y + 4), 100);
  EXPECT_LT(count_color(img, PlColor{0, 0, 0}, 50, x0, y - 3, x1, y + 4), 5);
}

TEST(EcdfFigure, MalformedRowsNameFileAndLine) {
  TempDir dir;
  const std::string file = (dir / "recovery.csv").string();
  const std::string h = kRecoveryHeader;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {h + "default,0,1000,a,hybrid,0,0.1,1,3,5\ndefault,0,1000,a,hybrid,0,0.1,2,6,5\n", ":3: recovered 6 > events 5"},
      {h + "default,0,1000,a,hybrid,0,0.1,1,3,5\ndefault,0,1000,a,hybrid,0,0.1,2,2,5\n",
       ":3: the cumulative count decreases from 3 to 2"},
      {h + "default,0,1000,a,hybrid,0,0.1,2.5,3,5\n", ":2: column 'periods': '2.5' is not an integer"},
      {h + "default,0,1000,a,hybrid,0,0.1,4,3,5\ndefault,0,1000,a,hybrid,0,0.1,2,4,5\n", ":3: periods 2 not after 4"},
      {h + "default,0,1000,a,hybrid,0,0.1,-1,3,5\n", ":2: column 'periods': -1 is negative"},
      {h + "default,0,1000,a,hybrid,0,0.1,1,3,5\ndefault,0,1000,a,hybrid,0,0.1,2,4,6\n", ":3: events 6 differ"},
      {h + "default,0,1000,a,hybrid,0,0.1,1,3\n", ":2: 9 fields, the header has 10"},
      {"variant,point,strategy\n", ":1: the recovery table has no column 'strategy_name'"},
  };
  for (const auto& [text, expected] : cases) {
    write_text(dir / "recovery.csv", text);
    const std::string what = error_of([&] { render_ecdfs(dir.path(), kMinimalManifest, EcdfOptions{}, dir / "figs"); });
    EXPECT_NE(what.find(file + expected), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "figs"));
  fs::remove(dir / "recovery.csv");
  EXPECT_NE(error_of([&] { render_ecdfs(dir.path(), kMinimalManifest, EcdfOptions{}, dir / "figs"); }).find(file),
            std::string::npos);
}
