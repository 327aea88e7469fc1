// Every figure kind in every format: PNG, and SVG and PDF with text as text; the
// numbers and titles figures print; the sphere's caption.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "framework/core/error.hpp"
#include "framework/format/figure_options.hpp"
#include "render/animation.hpp"
#include "render/bootstrap.hpp"
#include "render/comparison.hpp"
#include "render/distribution.hpp"
#include "render/figure_format.hpp"
#include "render/heatmap.hpp"
#include "render/image.hpp"
#include "render/labels.hpp"
#include "render/plplot_figure.hpp"
#include "render/sphere_figure.hpp"
#include "render/strategy_style.hpp"
#include "render/text.hpp"
#include "tests/image_support.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::test;
using namespace poltrack::render;
namespace fs = std::filesystem;

namespace {

// A swept run (two drift speeds, so comparisons too) with traces and target changes.
struct SweptRun {
  TempDir dir;
  Run run;
  SweptRun() {
    std::string config = small_config(3, 150);
    const std::string speed = "speed: 6283.185307179586";
    config.replace(config.find(speed), speed.size(), "speed: [3000, 6283.185307179586]");
    write_text(dir / "c.yaml", config + "render: {formats: [png, svg, pdf]}\n");
    run = run_poltrack("run c.yaml --out out --quiet", dir.path());
  }
};

const SweptRun& swept_run() {
  static const auto r = std::make_unique<SweptRun>();
  return *r;
}

// The figure kinds of a folder's files: "sphere", "timeseries", "comparison", ...
std::map<std::string, std::set<std::string>> formats_by_kind(const fs::path& figures) {
  std::map<std::string, std::set<std::string>> out;
  for (const auto& e : fs::directory_iterator(figures)) {
    const std::string name = e.path().filename().string();
    out[name.substr(0, name.find('-'))].insert(e.path().extension().string());
  }
  return out;
}

// An SVG's text as a reader sees it: PLplot writes every character as a reference (&#x74;).
std::string svg_text(const std::string& svg) {
  std::string out;
  for (std::size_t i = 0; i < svg.size(); ++i) {
    if (svg.compare(i, 3, "&#x") == 0) {
      const std::size_t end = svg.find(';', i);
      const auto c = static_cast<char32_t>(std::stoul(svg.substr(i + 3, end - i - 3), nullptr, 16));
      if (c < 0x80) {
        out += static_cast<char>(c);
      } else if (c < 0x800) {
        out += static_cast<char>(0xC0 | (c >> 6));
        out += static_cast<char>(0x80 | (c & 0x3F));
      } else {
        out += static_cast<char>(0xE0 | (c >> 12));
        out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (c & 0x3F));
      }
      i = end;
    } else {
      out += svg[i];
    }
  }
  return out;
}

fs::path first_file(const fs::path& dir, const std::string& prefix, const std::string& ext) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && e.path().extension() == ext) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? dir / "none" : found.front();
}

}  // namespace

TEST(FigureFormats, EveryNameOfTheOptionsHasADeviceAndOthersAreRefused) {
  const auto formats = figure_formats_of(poltrack::figure_formats());
  ASSERT_EQ(formats.size(), poltrack::figure_formats().size());
  for (std::size_t i = 0; i < formats.size(); ++i) EXPECT_EQ(extension_of(formats[i]), poltrack::figure_formats()[i]);
  try {
    figure_formats_of({"png", "eps"});
    FAIL() << "expected a throw";
  } catch (const poltrack::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown figure format 'eps'; valid: png, svg, pdf"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(figure_formats_of({}), poltrack::Error);
}

TEST(FigureFormats, ARunsRenderSectionWritesEveryKindInEachFormat) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const auto kinds = formats_by_kind(r.dir / "out" / "figures");
  for (const char* kind : {"sphere", "timeseries", "comparison", "ecdf", "sop", "distribution", "timeline"}) {
    ASSERT_TRUE(kinds.count(kind)) << kind;
    EXPECT_EQ(kinds.at(kind), (std::set<std::string>{".png", ".svg", ".pdf"})) << kind;
  }
}

TEST(FigureFormats, AFolderWithVectorFiguresIsStillPoltracksOwn) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir copy;
  fs::copy(r.dir / "out", copy / "out", fs::copy_options::recursive);
  write_text(copy / "c.yaml", read_text(r.dir / "c.yaml"));
  const auto again = run_poltrack("run c.yaml --out out --force --quiet", copy.path());
  EXPECT_EQ(again.status, 0) << again.err;
}

TEST(FigureFormats, SvgKeepsTextAsTextAndPdfEmbedsItsFont) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  int svgs = 0, pdfs = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "out" / "figures")) {
    const std::string text = read_text(e.path());
    if (e.path().extension() == ".svg") {
      ++svgs;
      EXPECT_EQ(text.rfind("<?xml", 0), 0u) << e.path();
      EXPECT_NE(text.find("</svg>"), std::string::npos) << e.path();
      EXPECT_NE(text.find("<text"), std::string::npos) << e.path() << ": no <text>";
    } else if (e.path().extension() == ".pdf") {
      ++pdfs;
      EXPECT_EQ(text.rfind("%PDF-", 0), 0u) << e.path();
      EXPECT_NE(text.find("%%EOF"), std::string::npos) << e.path();
      EXPECT_NE(text.find("/FontFile"), std::string::npos) << e.path() << ": no embedded font";
    }
  }
  EXPECT_GE(svgs, 5);
  EXPECT_EQ(svgs, pdfs);
  // The sphere's caption is in its vector files as text a reader can find.
  const std::string sphere = svg_text(read_text(first_file(r.dir / "out" / "figures", "sphere-0-", ".svg")));
  for (const char* words : {"target", "trial 0", "small: hybrid"})
    EXPECT_NE(sphere.find(words), std::string::npos) << words;
}

TEST(FigureFormats, TheFlagsOfRenderChooseTheFormats) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir out;
  const auto svg = run_poltrack(
      fmt::format("render {} --format svg --no-report --out {}", (r.dir / "out").string(), out.path().string()),
      r.dir.path());
  ASSERT_EQ(svg.status, 0) << svg.err;
  for (const auto& [kind, exts] : formats_by_kind(out.path())) EXPECT_EQ(exts, std::set<std::string>{".svg"}) << kind;
  const auto twice =
      run_poltrack(fmt::format("render {} --format svg --format svg", (r.dir / "out").string()), r.dir.path());
  EXPECT_NE(twice.status, 0);
  EXPECT_NE(twice.err.find("'svg' is given twice"), std::string::npos) << twice.err;
  const auto unknown = run_poltrack(fmt::format("render {} --format eps", (r.dir / "out").string()), r.dir.path());
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.err.find("eps"), std::string::npos) << unknown.err;
}

TEST(FigureFormats, AConfigurationsBadFormatIsLocated) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(1, 50) + "render: {formats: [png, tiff]}\n");
  const auto run = run_poltrack("run c.yaml --out out --quiet", dir.path());
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.err.find("c.yaml"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("tiff"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.sqlite"));
}

TEST(FigureLabels, NumbersAreRoundedToTheirSignificance) {
  EXPECT_EQ(rounded(6283.185307179586), "6283");
  EXPECT_EQ(rounded(30000.0), "30000");
  EXPECT_EQ(rounded(0.0125), "0.0125");
  EXPECT_EQ(rounded(0.1), "0.1");
  EXPECT_EQ(rounded(9999.7), "10000");
  EXPECT_EQ(rounded(-2.5e-5), "-2.5e-05");
  EXPECT_EQ(rounded(1.23456e7), "1.235e+07");
  EXPECT_EQ(rounded(0.0), "0");
  EXPECT_EQ(rounded(std::nan("")), "nan");
  EXPECT_EQ(rounded(-INFINITY), "-inf");
  EXPECT_EQ(rounded_text("6283.185307179586"), "6283");
  EXPECT_EQ(rounded_text("random"), "random");
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> exponent(-12, 12), mantissa(-10, 10);
  for (int i = 0; i < 2000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    for (int sig : {1, 3, 4, 6}) {
      const std::string s = rounded(v, sig);
      const double back = std::stod(s);
      EXPECT_LE(std::abs(back - v), 0.5 * std::pow(10.0, 1 - sig) * std::abs(v) * 1.0000001) << v << " " << s;
    }
  }
}

TEST(FigureLabels, SweepValuesCarryTheirUnits) {
  const std::vector<poltrack::SweepValue> values{{"drift.rate", "6283.185307179586", ""},
                                                 {"drift.plant", "lightning", ""}};
  EXPECT_EQ(sweep_text(values, {{"drift.rate", "rad/s"}}), "drift.rate = 6283 rad/s, drift.plant = lightning");
  EXPECT_EQ(sweep_text({}, {}), "");
  EXPECT_EQ(quantity_label("chord_mean", "1"), "chord_mean");
  EXPECT_EQ(quantity_label("v_max", "V"), "v_max (V)");
}

TEST(FigureText, DrawsAnyUtf8AndMalformedBytesAsAReplacement) {
  Image img;
  img.width = 200;
  img.height = 40;
  img.rgba.assign(200 * 40 * 4, 255);
  draw_text(img, "t = 12 µs, ε", 5, 30, 16, TextAlign::left, {0, 0, 0});
  int dark = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) dark += img.at(x, y)[0] < 128;
  EXPECT_GT(dark, 60);
  EXPECT_GT(text_width("\xff\xfe broken", 16), text_width(" broken", 16));
  EXPECT_EQ(text_width("", 16), 0.0);
  // Off the image: clipped, not written outside it.
  draw_text(img, "far away", -500, -500, 16, TextAlign::right, {0, 0, 0});
}

TEST(SphereFigure, TheCaptionIsDrawnAndTheVectorFilesHoldItsWords) {
  TempDir dir;
  SphereView view;
  view.width = view.height = 400;
  view.samples = 1;
  const std::vector<PointSet> sets{
      {{poltrack::Stokes(0, 0, 1), poltrack::Stokes(1, 0, 0)}, {0, 160, 0}, true, 1.0, false},
      {{poltrack::Stokes(0, 1, 0)}, {0, 0, 0}, false, 4.0, true}};
  const SphereCaption caption{{"an experiment: a strategy", "point 0; trial 3"},
                              {{"input", {0, 160, 0}, false}, {"target", {0, 0, 0}, true}},
                              "t = 5 µs"};
  const auto files =
      write_sphere_figure(view, sets, caption, {FigureFormat::png, FigureFormat::svg, FigureFormat::pdf}, dir / "s");
  ASSERT_EQ(files.size(), 3u);
  const Image with = read_png(files[0]);
  const Image without = render_sphere(view, sets);
  // The caption's corners changed, the sphere's middle did not.
  long changed_top_left = 0, changed_middle = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 150; ++x) changed_top_left += with.at(x, y)[0] != without.at(x, y)[0];
  for (int y = 180; y < 220; ++y)
    for (int x = 180; x < 220; ++x) changed_middle += with.at(x, y)[0] != without.at(x, y)[0];
  EXPECT_GT(changed_top_left, 50);
  EXPECT_EQ(changed_middle, 0);
  const std::string svg = svg_text(read_text(files[1]));
  for (const char* words : {"an experiment: a strategy", "point 0; trial 3", "input", "target"})
    EXPECT_NE(svg.find(words), std::string::npos) << words;
  EXPECT_EQ(read_text(files[2]).rfind("%PDF-", 0), 0u);
}

TEST(StrategyStyle, OneLookPerLabelEverywhereAndOraclesApart) {
  // The same label, the same look, whatever else is drawn.
  const StrategyStyle a = strategy_style("hybrid", false), b = strategy_style("hybrid", false);
  EXPECT_EQ(a.marker, b.marker);
  EXPECT_EQ(a.line_style, 1);
  EXPECT_EQ(std::tie(a.color.r, a.color.g, a.color.b), std::tie(b.color.r, b.color.g, b.color.b));
  // poltrack's own strategies and algorithms: colours of their own.
  const std::vector<std::string> own{"hybrid", "sgd",    "spsa",   "cobyla", "predictive", "neldermead",
                                     "sbplx",  "praxis", "bobyqa", "hold",   "fit",        "refit"};
  std::set<std::tuple<int, int, int>> colours;
  for (const auto& l : own) {
    const PlColor c = strategy_style(l, false).color;
    colours.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(colours.size(), own.size());
  // A family's other labels: another shade, dashed, another marker.
  for (const char* l : {"hybrid-measured", "hybrid-rotation-only", "hybrid[eps=0.05]", "hybrid-spsa"}) {
    const StrategyStyle s = strategy_style(l, false);
    EXPECT_NE(std::tie(s.color.r, s.color.g, s.color.b), std::tie(a.color.r, a.color.g, a.color.b)) << l;
    EXPECT_GE(s.line_style, 2) << l;
    EXPECT_NE(s.marker, a.marker) << l;
  }
  // Oracles are greys and black, thick, never a family's colour.
  for (const char* l : {"oracle", "hybrid[oracle]", "zoh[oracle]", "oracle-clairvoyant"}) {
    const StrategyStyle s = strategy_style(l, true);
    EXPECT_EQ(s.color.r, s.color.g) << l;
    EXPECT_EQ(s.color.g, s.color.b) << l;
    EXPECT_GT(s.width, 1.0) << l;
    EXPECT_FALSE(colours.count({s.color.r, s.color.g, s.color.b})) << l;
  }
  EXPECT_EQ(strategy_legend("hybrid", true), "hybrid (oracle)");
  EXPECT_EQ(strategy_legend("zoh[oracle]", true), "zoh[oracle]");
  // Random labels (fixed seed): always a defined look.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 500; ++i) {
    std::string label;
    for (int k = 0; k < 1 + static_cast<int>(rng() % 12); ++k) label += "ab-[]=x1"[rng() % 8];
    const StrategyStyle s = strategy_style(label, rng() % 2 == 0);
    EXPECT_FALSE(s.marker.empty()) << label;
    EXPECT_GE(s.line_style, 1);
    EXPECT_LE(s.line_style, 8);
  }
}

TEST(Bootstrap, TheIntervalOfTheMeanStaysInsideTheValuesAndIsReproducible) {
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> skewed(1.0);
  for (int round = 0; round < 50; ++round) {
    std::vector<double> x(10 + rng() % 200);
    for (double& v : x) v = skewed(rng);
    const MeanInterval a = bootstrap_mean_interval(x, 42), b = bootstrap_mean_interval(x, 42);
    ASSERT_TRUE(a.defined());
    EXPECT_EQ(a.lo, b.lo);
    EXPECT_EQ(a.hi, b.hi);
    const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
    EXPECT_GE(a.lo, *mn);
    EXPECT_LE(a.hi, *mx);
    double mean = 0;
    for (double v : x) mean += v / static_cast<double>(x.size());
    EXPECT_LE(a.lo, mean);
    EXPECT_GE(a.hi, mean);
    EXPECT_EQ(a.n, x.size());
  }
  // Values all alike: the interval is the value. Too few: none, with their count.
  EXPECT_EQ(bootstrap_mean_interval(std::vector<double>(30, 0.25), 1).lo, 0.25);
  EXPECT_EQ(bootstrap_mean_interval(std::vector<double>(30, 0.25), 1).hi, 0.25);
  const MeanInterval two = bootstrap_mean_interval({-398.0, 466.0}, 1);
  EXPECT_FALSE(two.defined());
  EXPECT_EQ(two.n, 2u);
  // Undefined values are not values.
  std::vector<double> with_nan(20, 1.0);
  with_nan.push_back(std::nan(""));
  EXPECT_EQ(bootstrap_mean_interval(with_nan, 1).n, 20u);
  EXPECT_FALSE(bootstrap_mean_interval({}, 1).defined());
}

TEST(Bootstrap, CoversTheTrueMeanAboutAsOftenAsItSays) {
  // 400 samples of 60 exponential values: a 95% interval holds the mean 1 in roughly
  // 90-99% of them (a plain percentile interval held it in 89.75%: BCa corrects that).
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> e(1.0);
  int covered = 0;
  for (int s = 0; s < 400; ++s) {
    std::vector<double> x(60);
    for (double& v : x) v = e(rng);
    const MeanInterval iv = bootstrap_mean_interval(x, static_cast<std::uint64_t>(s));
    covered += iv.lo <= 1.0 && 1.0 <= iv.hi;
  }
  EXPECT_GE(covered, 360);
  EXPECT_LE(covered, 396);
}

TEST(ComparisonIntervals, TooFewTrialsGetNoBandAndDoNotRescaleTheAxes) {
  TempDir dir;
  // "few" has 2 trials, its Student-t interval -398 .. 466 periods; "many" 20 trials.
  std::string summary =
      "variant,point,drift.speed,strategy,strategy_name,oracle,trials,recover_mean,recover_sd,recover_ci95_lo,"
      "recover_ci95_hi,recover_n\n";
  std::string trials = "variant,point,drift.speed,strategy,strategy_name,oracle,trial,seed,recover\n";
  for (int point = 0; point < 2; ++point) {
    const double speed = point == 0 ? 1000 : 10000;
    summary += fmt::format("default,{},{},few,hybrid,0,2,34,48,-398,466,2\n", point, speed);
    summary += fmt::format("default,{},{},many,sgd,0,20,{},1,{},{},20\n", point, speed, 20 + point, 19.5 + point,
                           20.5 + point);
    trials += fmt::format("default,{},{},few,hybrid,0,0,1,0\ndefault,{},{},few,hybrid,0,1,2,68\n", point, speed, point,
                          speed);
    for (int k = 0; k < 20; ++k)
      trials += fmt::format("default,{},{},many,sgd,0,{},{},{}\n", point, speed, k, k, 19.0 + point + 0.1 * k);
  }
  write_text(dir / "summary.csv", summary);
  write_text(dir / "trials.csv", trials);
  const poltrack::Manifest manifest = poltrack::manifest_from_json(
      {{"experiment", "intervals"},
       {"files", {"summary.csv", "trials.csv"}},
       {"config", {{"axes", {"drift.speed"}}}},
       {"axis_units", {{"drift.speed", "rad/s"}}},
       {"metrics", {{"recover", {{"unit", "periods"}, {"definition", "periods to recover"}}}}}},
      "manifest.json");
  ComparisonOptions opt;
  opt.metrics = {"recover"};
  opt.formats = {FigureFormat::png, FigureFormat::svg};
  const auto files = render_comparisons(dir.path(), manifest, opt, dir / "figs");
  ASSERT_EQ(files.size(), 2u);
  const Image img = read_png(files[0]);
  const PlColor few = strategy_style("few", false).color, many = strategy_style("many", false).color;
  EXPECT_GT(count_color(img, blend_on_white(many, kComparisonBandAlpha), 3), 100);  // many's band
  EXPECT_LT(count_color(img, blend_on_white(few, kComparisonBandAlpha), 3), 20);    // few's: none, not in the legend
  const std::string svg = svg_text(read_text(files[1]));
  EXPECT_NE(svg.find("n=2"), std::string::npos);
  EXPECT_NE(svg.find("no band under 10 values"), std::string::npos);
  EXPECT_NE(svg.find("bootstrap"), std::string::npos);
  // The y axis is the means' and many's band's, not few's -398 .. 466: no tick label
  // below 0 or above 100.
  for (const char* far : {">-100<", ">-200<", ">200<", ">400<", ">-400<"})
    EXPECT_EQ(svg.find(far), std::string::npos) << far;
}

TEST(AnimationFrame, CarriesItsTimeAtTheTopRight) {
  TraceFile t;
  for (int i = 0; i < 50; ++i) {
    const double a = 0.05 * i;
    t.period.push_back(i);
    t.t_s.push_back(i * 1e-6);
    t.s_in.emplace_back(std::cos(a), std::sin(a), 0.0);
    t.s_out.emplace_back(0.0, 0.0, 1.0);
    t.target.emplace_back(0.0, 0.0, 1.0);
    t.meas.emplace_back(0.0, 0.0, 1.0);
    t.chord.push_back(0.0);
  }
  AnimationOptions opt;
  opt.view.width = opt.view.height = 300;
  opt.view.samples = 1;
  opt.frames = 50;
  const Image first = render_animation_frame(t, opt, 0), last = render_animation_frame(t, opt, 49);
  // The stamp's corner differs between frames 0 and 49 ("t = 0 µs" and "t = 49 µs").
  long differ = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 200; x < 300; ++x) differ += first.at(x, y)[0] != last.at(x, y)[0];
  EXPECT_GT(differ, 10);
}

TEST(DistributionFigure, BoxStatisticsOfKnownValues) {
  const BoxStats b = box_stats({1, 2, 3, 4, 5, 6, 7, 8, 9, 100, std::nan("")});
  EXPECT_EQ(b.n, 10u);
  EXPECT_DOUBLE_EQ(b.median, 5.5);
  EXPECT_DOUBLE_EQ(b.q1, 3.25);
  EXPECT_DOUBLE_EQ(b.q3, 7.75);
  EXPECT_DOUBLE_EQ(b.low, 1.0);
  EXPECT_DOUBLE_EQ(b.high, 9.0);  // 100 is beyond 7.75 + 1.5 × 4.5
  ASSERT_EQ(b.outliers.size(), 1u);
  EXPECT_EQ(b.outliers[0], 100.0);
  const BoxStats none = box_stats({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_TRUE(std::isnan(none.median));
  const BoxStats one = box_stats({2.5});
  EXPECT_EQ(one.low, 2.5);
  EXPECT_EQ(one.high, 2.5);
}

TEST(DistributionFigure, EveryPointAndMetricOfASweepAndASinglePointRun) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  int found = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "out" / "figures")) {
    const std::string name = e.path().filename().string();
    found += name.rfind("distribution-", 0) == 0 && e.path().extension() == ".png";
  }
  EXPECT_EQ(found, 4);  // two points × the two default metrics
  TempDir dir;
  write_text(dir / "c.yaml", small_config(4, 80) + "render: {sphere: false, timeseries: false}\n");
  const auto one = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "distribution-0-default-chord_mean.png"));
  const auto bad = run_poltrack("render out --metric no_such_metric --no-comparison", dir.path());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("no_such_metric"), std::string::npos) << bad.err;
}

TEST(HeatmapFigure, AGridOfTwoAxesGetsAPanelPerStrategyOnOneScale) {
  TempDir dir;
  std::string summary =
      "variant,point,drift.speed,period,strategy,strategy_name,oracle,trials,m_mean,m_ci95_lo,"
      "m_ci95_hi\n";
  int point = 0;
  for (const char* speed : {"1000", "10000"})
    for (const char* period : {"1e-06", "2e-06", "5e-06"}) {
      if (std::string(speed) == "10000" && std::string(period) == "5e-06") continue;  // not run: grey
      const double v = std::stod(speed) * std::stod(period);                          // 0.001 .. 0.02
      summary += fmt::format("default,{},{},{},a,hybrid,0,10,{},0,1\n", point, speed, period, v);
      summary += fmt::format("default,{},{},{},b,sgd,0,10,{},0,1\n", point, speed, period, 2 * v);
      ++point;
    }
  summary += "line,9,1000,1e-06,a,hybrid,0,10,0.5,0,1\n";  // a variant of one point: no map
  write_text(dir / "summary.csv", summary);
  const poltrack::Manifest manifest = poltrack::manifest_from_json(
      {{"files", {"summary.csv"}}, {"config", {{"axes", {"drift.speed", "period"}}}}}, "manifest.json");
  HeatmapOptions opt;
  opt.metrics = {"m"};
  const auto files = render_heatmaps(dir.path(), manifest, opt, dir / "figs");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].filename(), "heatmap-default-drift.speed-period-m.png");
  const Image img = read_png(files[0]);
  // The smallest mean (a at 1000, 1e-06) and the largest (b at 10000, 2e-06) span the
  // scale's ends; the cell not run is grey.
  EXPECT_GT(count_color(img, PlColor{68, 1, 84}, 6), 2000);
  EXPECT_GT(count_color(img, PlColor{253, 231, 37}, 6), 2000);
  EXPECT_GT(count_color(img, PlColor{200, 200, 200}, 2), 4000);
}

TEST(TimelineFigure, APointWithTwoTracedTrialsGetsTheMeanOverThem) {
  const SweptRun& r = swept_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  int found = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "out" / "figures")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("timeline-", 0) != 0 || e.path().extension() != ".svg") continue;
    ++found;
    const std::string svg = svg_text(read_text(e.path()));
    EXPECT_NE(svg.find("hybrid-measured (2 trials)"), std::string::npos) << name;  // traces: [0, 1]
    EXPECT_NE(svg.find("none under 10"), std::string::npos) << name;
  }
  EXPECT_EQ(found, 2);  // one per sweep point
  // One traced trial: no timeline (its time series is that figure).
  TempDir dir;
  std::string config = small_config(2, 60);
  config.replace(config.find("traces: [0, 1]"), 14, "traces: [0]");
  write_text(dir / "c.yaml", config + "render: {sphere: false, timeseries: false}\n");
  ASSERT_EQ(run_poltrack("run c.yaml --out out --quiet", dir.path()).status, 0);
  for (const auto& e : fs::directory_iterator(dir / "out" / "figures"))
    EXPECT_NE(e.path().filename().string().rfind("timeline-", 0), 0u) << e.path();
}
