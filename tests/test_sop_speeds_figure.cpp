// The input SOP's per-period speed distribution (render/sop_speeds.cpp): the speed of
// one period and the quantiles on their own, the collection from hand-written traces
// (the first label's traces only, each trial once, held SOPs counted at rest), and the
// figure end to end from a real run of two variants (paper_arcs and static drift)
// through the poltrack binary, read back as a PNG.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "render/figures.hpp"
#include "render/image.hpp"
#include "render/plplot_figure.hpp"
#include "render/sop_speeds.hpp"
#include "tests/image_support.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::render;
using poltrack::Stokes;
using poltrack::test::count_color;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;
using poltrack::test::write_text;
namespace fs = std::filesystem;

namespace {

// The pixel row of fraction y in the plot, and the pixel column at fraction fx of the
// plot's width.
int plot_row(const Image& img, double y) {
  const double f = (y - kSopSpeedYRange[0]) / (kSopSpeedYRange[1] - kSopSpeedYRange[0]);
  return static_cast<int>(
      std::lround((1.0 - (kSopSpeedViewport[2] + f * (kSopSpeedViewport[3] - kSopSpeedViewport[2]))) * img.height));
}
int plot_column(const Image& img, double fx) {
  return static_cast<int>(
      std::lround((kSopSpeedViewport[0] + fx * (kSopSpeedViewport[1] - kSopSpeedViewport[0])) * img.width));
}

// A trace of the SOPs `s_in` (everything else constant), as poltrack writes them.
std::string trace_csv(const std::vector<Stokes>& s_in) {
  std::string text =
      "period,t_s,s_in1,s_in2,s_in3,s_out1,s_out2,s_out3,meas1,meas2,meas3,target1,target2,target3,chord,angle,"
      "phase\n";
  for (std::size_t k = 0; k < s_in.size(); ++k)
    text += fmt::format("{},{},{},{},{},0,0,1,0,0,1,0,0,1,0,0,hold\n", k + 1, (k + 1) * 1e-6, s_in[k].x(), s_in[k].y(),
                        s_in[k].z());
  return text;
}

// An SOP on the equator at longitude `phi` (rad).
Stokes equator(double phi) { return Stokes(std::cos(phi), std::sin(phi), 0.0); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// A hand-written manifest, read as render reads one (its list of files left out).
poltrack::Manifest manifest_of(nlohmann::json j) {
  j["files"] = nlohmann::json::array();
  return poltrack::manifest_from_json(j, "manifest.json");
}

// One real run shared by the end-to-end tests: the reference drift and no drift, two
// strategies, trials 0 and 1 traced.
struct TwoVariantRun {
  TempDir dir;
  fs::path out;
  poltrack::Manifest manifest;
  poltrack::test::Run run;
  static std::string config(const std::string& extra) {
    return poltrack::test::small_config(2, 150) +
           "variants:\n"
           "  - name: arcs\n"
           "  - name: still\n"
           "    scenario: {drift: {plant: static}}\n" +
           extra;
  }
  TwoVariantRun() {
    write_text(dir / "c.yaml", config(""));
    run = run_poltrack("run c.yaml --out out --quiet", dir.path());
    out = dir / "out";
    if (run.status == 0) manifest = poltrack::parse_manifest(read_text(out / "manifest.json"), "manifest.json");
  }
};

const TwoVariantRun& two_variant_run() {
  static const auto r = std::make_unique<TwoVariantRun>();
  return *r;
}

}  // namespace

TEST(SopSpeedsFigure, SpeedIsTheGreatCircleAngleOverThePeriod) {
  const double T = 1e-6;
  EXPECT_DOUBLE_EQ(sop_speed(Stokes(1, 0, 0), Stokes(0, 1, 0), T), std::numbers::pi / 2 / T);
  EXPECT_DOUBLE_EQ(sop_speed(Stokes(0, 0, 1), Stokes(0, 0, -1), T), std::numbers::pi / T);
  EXPECT_NEAR(sop_speed(equator(0.3), equator(0.3 + 1e-9), T), 1e-9 / T, 1e-6 * 1e-9 / T);  // small angles exact
  EXPECT_EQ(sop_speed(equator(0.3), equator(0.3), T), 0.0);
  EXPECT_EQ(sop_speed(equator(0.0), equator(1e-14), 1e-9), 0.0);  // rounding of a held SOP: at rest
  EXPECT_DOUBLE_EQ(sop_speed(equator(0.0), equator(0.01), 2e-6), 5000.0);
}

TEST(SopSpeedsFigure, QuantilesCountTheRestAsZero) {
  PointSpeeds p;
  EXPECT_EQ(p.quantile(0.5), 0.0);  // no periods
  p.at_rest = 8;
  p.moving = {1.0, 2.0};
  EXPECT_EQ(p.periods(), 10);
  EXPECT_EQ(p.quantile(0.5), 0.0);
  EXPECT_EQ(p.quantile(0.8), 0.0);
  EXPECT_EQ(p.quantile(0.9), 1.0);
  EXPECT_EQ(p.quantile(0.99), 2.0);
  EXPECT_EQ(p.quantile(1.0), 2.0);
  p.at_rest = 0;
  p.moving.assign(100, 0.0);
  for (int i = 0; i < 100; ++i) p.moving[static_cast<std::size_t>(i)] = i + 1;
  EXPECT_EQ(p.quantile(0.99), 99.0);  // nearest rank 99 of 100, not 100
  EXPECT_EQ(p.quantile(0.5), 50.0);
}

// Point 0: label "a" in trials 0 and 1 (listed twice), label "b" moving differently
// (must not count); point 1: a held SOP, at twice the period.
TEST(SopSpeedsFigure, CollectsTheFirstLabelsTracesOfEachPointOnce) {
  TempDir dir;
  const poltrack::Manifest manifest =
      manifest_of({{"config", {{"points", {{{"period_s", 1e-6}}, {{"period_s", 2e-6}}}}}}});
  write_text(dir / "traces/0-arcs/a/trial_0.csv", trace_csv({equator(0), equator(0.01), equator(0.01), equator(0.03)}));
  write_text(dir / "traces/0-arcs/a/trial_1.csv", trace_csv({equator(1), equator(1)}));
  write_text(dir / "traces/0-arcs/b/trial_0.csv", trace_csv({equator(0), equator(2), equator(0)}));
  write_text(dir / "traces/1-still/a/trial_0.csv", trace_csv({equator(0.5), equator(0.5), equator(0.5)}));
  const std::vector<std::pair<std::string, std::string>> traces{{"traces/1-still/a/trial_0.csv", "1-still"},
                                                                {"traces/0-arcs/a/trial_0.csv", "0-arcs"},
                                                                {"traces/0-arcs/b/trial_0.csv", "0-arcs"},
                                                                {"traces/0-arcs/a/trial_1.csv", "0-arcs"},
                                                                {"traces/0-arcs/a/trial_0.csv", "0-arcs"}};
  const std::vector<PointSpeeds> points = collect_sop_speeds(dir.path(), manifest, traces);
  ASSERT_EQ(points.size(), 2u);
  const PointSpeeds& arcs = points[0];
  EXPECT_EQ(arcs.point, 0);
  EXPECT_EQ(arcs.variant, "arcs");
  EXPECT_EQ(arcs.label, "a");
  EXPECT_EQ(arcs.trials, 2);
  EXPECT_EQ(arcs.period_s, 1e-6);
  EXPECT_EQ(arcs.at_rest, 2);  // one held period in each trace
  ASSERT_EQ(arcs.moving.size(), 2u);
  EXPECT_NEAR(arcs.moving[0], 1e4, 1e-6);  // ascending
  EXPECT_NEAR(arcs.moving[1], 2e4, 1e-6);
  EXPECT_EQ(points[1].variant, "still");
  EXPECT_EQ(points[1].period_s, 2e-6);
  EXPECT_EQ(points[1].at_rest, 2);
  EXPECT_TRUE(points[1].moving.empty());

  // The figure: both points drawn, the held one too, at the asked size.
  const auto files = render_sop_speeds(dir.path(), manifest, traces, SopSpeedOptions{640, 480}, dir / "figs");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], dir / "figs" / "sop-speeds.png");
  const Image img = read_png(files[0]);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 480);
  EXPECT_GT(count_color(img, palette_color(0), 12), 200);
  EXPECT_GT(count_color(img, palette_color(1), 12), 200);
  EXPECT_TRUE(render_sop_speeds(dir.path(), manifest, {}, SopSpeedOptions{}, dir / "none").empty());
}

TEST(SopSpeedsFigure, BadInputIsAClearError) {
  TempDir dir;
  const poltrack::Manifest manifest = manifest_of({{"config", {{"points", {{{"period_s", 1e-6}}}}}}});
  write_text(dir / "traces/0-v/a/trial_0.csv", trace_csv({equator(0), equator(0.1)}));
  const std::vector<std::pair<std::string, std::string>> ok{{"traces/0-v/a/trial_0.csv", "0-v"}};
  // No period for point 0, or a foreign manifest: the manifest is named.
  for (const nlohmann::json& m : {nlohmann::json::object(), nlohmann::json{{"config", 3}},
                                  nlohmann::json{{"config", {{"points", {{{"period_s", -1}}}}}}}})
    EXPECT_NE(error_of([&] {
                collect_sop_speeds(dir.path(), manifest_of(m), ok);
              }).find("manifest.json: no loop period of point 0"),
              std::string::npos)
        << m.dump();
  EXPECT_NE(error_of([&] {
              collect_sop_speeds(dir.path(), manifest, {{"traces/x/a/trial_0.csv", "x"}});
            }).find("'x' is not <point>-<variant>"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              collect_sop_speeds(dir.path(), manifest, {{"traces/0-v/a/trial_9.csv", "0-v"}});
            }).find("trial_9.csv"),
            std::string::npos);
  write_text(dir / "traces/0-v/b/trial_0.csv", trace_csv({equator(0), Stokes(2, 0, 0)}));
  EXPECT_NE(error_of([&] {
              collect_sop_speeds(dir.path(), manifest, {{"traces/0-v/b/trial_0.csv", "0-v"}});
            }).find("trial_0.csv:3:"),
            std::string::npos);
  EXPECT_THROW(render_sop_speeds(dir.path(), manifest, ok, SopSpeedOptions{100, 650}, dir / "figs"), poltrack::Error);
  EXPECT_FALSE(fs::exists(dir / "figs" / "sop-speeds.png"));
}

TEST(SopSpeedsFigure, OneCurvePerVariantFromARealRun) {
  const TwoVariantRun& r = two_variant_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const fs::path png = r.out / "figures" / "sop-speeds.png";
  TempDir here;
  const auto run = run_poltrack(fmt::format("render '{}' --out '{}' --no-sphere --no-timeseries --no-ecdf "
                                            "--no-comparison --no-distributions --no-timelines --no-report",
                                            r.out.string(), (here / "figs").string()),
                                here.path());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("1 figure(s)"), std::string::npos) << run.out;
  const Image img = read_png(here / "figs" / "sop-speeds.png");
  ASSERT_EQ(img.width, 900);  // the default size
  ASSERT_EQ(img.height, 650);

  // Each trial once, of one strategy: 2 traced trials of 150 periods per point.
  const std::vector<std::pair<std::string, std::string>> traces{
      {"traces/0-arcs/hybrid-oracle/trial_0.csv", "0-arcs"},
      {"traces/0-arcs/hybrid-measured/trial_0.csv", "0-arcs"},
      {"traces/0-arcs/hybrid-oracle/trial_1.csv", "0-arcs"},
      {"traces/1-still/hybrid-oracle/trial_0.csv", "1-still"},
      {"traces/1-still/hybrid-oracle/trial_1.csv", "1-still"}};
  const auto points = collect_sop_speeds(r.out, r.manifest, traces);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].periods(), 2 * 149);
  EXPECT_EQ(points[1].periods(), 2 * 149);
  EXPECT_EQ(points[1].at_rest, points[1].periods());  // static drift: never moves
  // paper_arcs steps every 5 periods: 4 of 5 periods at rest.
  const double rest0 = static_cast<double>(points[0].at_rest) / static_cast<double>(points[0].periods());
  EXPECT_NEAR(rest0, 0.8, 0.02);
  for (double v : points[0].moving) EXPECT_LT(v, 2 * 6283.185307179586 * 5) << v;  // at most a 5-period step

  // Point 0's color along its rest fraction and point 1's along 1 at the left of the
  // plot, each not where the other is.
  const PlColor arcs = palette_color(0), still = palette_color(1);
  const int x0 = plot_column(img, 0.01), x1 = plot_column(img, 0.2);
  const int at_rest = plot_row(img, rest0), at_one = plot_row(img, 1.0);
  EXPECT_GT(count_color(img, arcs, 12, x0, at_rest - 4, x1, at_rest + 5), 100);
  EXPECT_EQ(count_color(img, still, 12, x0, at_rest - 4, x1, at_rest + 5), 0);
  EXPECT_GT(count_color(img, still, 12, x0, at_one - 4, x1, at_one + 5), 100);
  EXPECT_EQ(count_color(img, arcs, 12, x0, at_one - 4, x1, at_one + 5), 0);
  EXPECT_LT(count_color(img, palette_color(2), 12), 5);  // two points, two colors
}

TEST(SopSpeedsFigure, SwitchedOffByTheRenderSectionAndTheFlag) {
  TempDir dir;
  write_text(dir / "on.yaml", TwoVariantRun::config("render: {sphere: false, timeseries: false, comparison: false}\n"));
  write_text(dir / "off.yaml",
             TwoVariantRun::config("render: {sphere: false, timeseries: false, comparison: false, speeds: false}\n"));
  const auto on = run_poltrack("run on.yaml --out on --quiet", dir.path());
  ASSERT_EQ(on.status, 0) << on.err;
  EXPECT_TRUE(fs::exists(dir / "on" / "figures" / "sop-speeds.png")) << on.out;
  const auto off = run_poltrack("run off.yaml --out off --quiet", dir.path());
  ASSERT_EQ(off.status, 0) << off.err;
  EXPECT_TRUE(fs::exists(dir / "off" / "figures")) << off.out;  // the ECDFs
  EXPECT_FALSE(fs::exists(dir / "off" / "figures" / "sop-speeds.png")) << off.out;

  // render draws what the run drew (its render: section), and its flags change that.
  const auto again = run_poltrack("render on --out again", dir.path());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(fs::exists(dir / "again" / "sop-speeds.png"));
  EXPECT_FALSE(fs::exists(dir / "again" / "sphere-0-arcs-hybrid-oracle-trial0.png"));
  const auto flag = run_poltrack("render on --no-speeds --sphere --out flag", dir.path());
  ASSERT_EQ(flag.status, 0) << flag.err;
  EXPECT_TRUE(fs::exists(dir / "flag" / "sphere-0-arcs-hybrid-oracle-trial0.png"));
  EXPECT_FALSE(fs::exists(dir / "flag" / "sop-speeds.png"));
  // One trial's figures only: not the figure of every traced trial.
  const auto one = run_poltrack("render on --trial 1 --sphere --out one --size 64 --samples 1", dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_FALSE(fs::exists(dir / "one" / "sop-speeds.png"));
}

TEST(SopSpeedsFigure, ABadTraceIsAResultsErrorAndNothingIsDrawn) {
  const TwoVariantRun& r = two_variant_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir copy;
  fs::copy(r.out, copy / "out", fs::copy_options::recursive);
  for (const char* label : {"hybrid-measured", "hybrid-oracle"}) {  // whichever the figure reads
    const fs::path trace = copy / "out" / "traces" / "1-still" / label / "trial_1.csv";
    std::string text = read_text(trace);
    text.replace(text.find('\n') + 1, 1, "x");  // the first period's number
    write_text(trace, text);
  }
  RenderOptions opt;
  opt.figures.sphere = opt.figures.timeseries = opt.figures.comparison = opt.figures.ecdf = false;
  opt.out = copy / "figs";
  try {
    render_results(copy / "out", opt);
    ADD_FAILURE() << "no error";
  } catch (const ResultsError& e) {
    EXPECT_NE(std::string(e.what()).find("trial_1.csv:2:"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(copy / "figs" / "sop-speeds.png"));
}
