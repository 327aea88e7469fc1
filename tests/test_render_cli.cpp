// `poltrack render` end to end: figures from a results folder alone, and clear
// errors for a folder that is missing, malformed or holds nothing to draw.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "framework/config/config.hpp"
#include "render/image.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::test;
namespace fs = std::filesystem;

namespace {
struct Rendered {
  TempDir dir;
  poltrack::test::Run run;
  Rendered() {
    write_text(dir / "c.yaml", small_config(2, 120));
    run = run_poltrack("run c.yaml --out out --quiet", dir.path());
  }
};
}  // namespace

TEST(RenderCli, DrawsASphereAndATimeSeriesPerTraceAtTheAskedSize) {
  Rendered r;
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const auto run = run_poltrack("render out --size 300 --samples 2", r.dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  int spheres = 0, series = 0, ecdfs = 0, speeds = 0, distributions = 0, timelines = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "out" / "figures")) {
    ASSERT_EQ(e.path().extension(), ".png");
    const poltrack::render::Image img = poltrack::render::read_png(e.path());
    const std::string name = e.path().filename().string();
    if (name.rfind("sphere-", 0) == 0) {
      EXPECT_EQ(img.width, 300);
      EXPECT_EQ(img.height, 300);
      ++spheres;
    } else if (name.rfind("ecdf-", 0) == 0) {
      EXPECT_EQ(name, "ecdf-0-default-recover0p1.png");  // one sweep point with switching targets
      ++ecdfs;
    } else if (name.rfind("distribution-", 0) == 0) {  // one point, the two default metrics
      EXPECT_EQ(img.width, 900);
      EXPECT_EQ(img.height, 650);
      ++distributions;
    } else if (name.rfind("timeline-", 0) == 0) {  // its one point, two traced trials per strategy
      EXPECT_EQ(name, "timeline-0-default.png");
      ++timelines;
    } else if (name == "sop-speeds.png") {  // one for the run, from its traces
      EXPECT_EQ(img.width, 900);
      EXPECT_EQ(img.height, 650);
      ++speeds;
    } else {
      EXPECT_EQ(name.rfind("timeseries-", 0), 0u) << e.path();
      EXPECT_EQ(img.width, 900);
      EXPECT_EQ(img.height, 1100);
      ++series;
    }
  }
  EXPECT_EQ(spheres, 4);  // traces: [0, 1] of two strategies
  EXPECT_EQ(series, 4);
  EXPECT_EQ(ecdfs, 1);
  EXPECT_EQ(speeds, 1);
  EXPECT_EQ(distributions, 2);
  EXPECT_EQ(timelines, 1);
  EXPECT_NE(run.out.find("13 figure(s)"), std::string::npos) << run.out;
  // No sweep axis: the comparison figure is noted as not applicable, not an error.
  EXPECT_NE(run.out.find("note: no sweep axis has two or more values"), std::string::npos) << run.out;
  const auto only = run_poltrack(
      "render out --no-timeseries --no-ecdf --no-speeds --no-distributions --no-timelines --out spheres --size 100 "
      "--samples 1",
      r.dir.path());
  ASSERT_EQ(only.status, 0) << only.err;
  EXPECT_NE(only.out.find("4 figure(s)"), std::string::npos) << only.out;
}

TEST(RenderCli, OneTrialAndAnotherFolder) {
  Rendered r;
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const auto run = run_poltrack("render out --trial 1 --out figs --size 128 --samples 1", r.dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  int figures = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "figs")) {
    EXPECT_NE(e.path().filename().string().find("trial1"), std::string::npos) << e.path();
    ++figures;
  }
  EXPECT_EQ(figures, 4);  // a sphere and a time series for each strategy's trial 1; no per-experiment figures
  const auto none = run_poltrack("render out --trial 5", r.dir.path());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no trace of trial 5 (traced trials: 0, 1)"), std::string::npos) << none.err;
}

TEST(RenderCli, MissingOrMalformedResultsFolderIsAClearError) {
  TempDir dir;
  auto r = run_poltrack("render nowhere", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nowhere: not a results folder"), std::string::npos) << r.err;

  fs::create_directories(dir / "empty");
  r = run_poltrack("render empty", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no manifest.json"), std::string::npos) << r.err;

  write_text(dir / "bad" / "manifest.json", "{ not json");
  r = run_poltrack("render bad", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("corrupt manifest"), std::string::npos) << r.err;

  write_text(dir / "notraces" / "manifest.json", R"({"files": []})");
  r = run_poltrack("render notraces", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("wrote no traces"), std::string::npos) << r.err;

  // The manifest lists a summary the folder does not hold.
  write_text(dir / "nosummary" / "manifest.json", R"({"files": ["summary.csv"]})");
  r = run_poltrack("render nosummary --no-ecdf", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("summary.csv"), std::string::npos) << r.err;

  write_text(dir / "broken" / "manifest.json", R"({"files": ["traces/0-default/x/trial_0.csv"]})");
  write_text(dir / "broken" / "traces" / "0-default" / "x" / "trial_0.csv",
             "period,t_s,s_in1,s_in2,s_in3,s_out1,s_out2,s_out3,meas1,meas2,meas3,target1,target2,target3,chord,angle,"
             "phase\n1,1e-6,0,0,1,0,0,1,0,0,1,1,0,0,oops,1,hold\n");
  r = run_poltrack("render broken", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("trial_0.csv:2: column 'chord': 'oops' is not a number"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "broken" / "figures" / "sphere-0-default-x-trial0.png"));
}

TEST(RenderCli, RunDrawsTheFiguresItsConfigAsksFor) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(1, 80) + "render: {sphere: true, size: 200, samples: 1}\n");
  const auto run = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  const auto img = poltrack::render::read_png(dir / "out" / "figures" / "sphere-0-default-hybrid-measured-trial0.png");
  EXPECT_EQ(img.width, 200);
  EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "sphere-0-default-hybrid-oracle-trial0.png"));

  write_text(dir / "bad.yaml", small_config(1, 80) + "render: {sphere: true, sise: 200}\n");
  const auto bad = run_poltrack("run bad.yaml --out out2 --quiet", dir.path());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("render.sise: unknown key in render (did you mean 'size'?)"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

TEST(RenderCli, AFolderWithoutTracesStillGetsItsExperimentFigures) {
  TempDir dir;
  std::string text = small_config(2, 80);
  text.replace(text.find("traces: [0, 1]"), 14, "traces: []");
  write_text(dir / "c.yaml", text);
  ASSERT_EQ(run_poltrack("run c.yaml --out out --quiet", dir.path()).status, 0);
  const auto r = run_poltrack("render out", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("note: out: the run wrote no traces"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "ecdf-0-default-recover0p1.png")) << r.out;
  // With the experiment figures off there is nothing to draw: a clear error.
  const auto none = run_poltrack("render out --no-ecdf --no-comparison --no-distributions --no-timelines", dir.path());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("wrote no traces"), std::string::npos) << none.err;
}

TEST(RenderCli, AFolderKeptWithoutItsTracesStillGetsItsExportsFigures) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(2, 80));
  ASSERT_EQ(run_poltrack("run c.yaml --out out --quiet", dir.path()).status, 0);
  fs::remove_all(dir / "out" / "traces");
  fs::remove_all(dir / "out" / "figures");
  const auto r = run_poltrack("render out", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("note: 4 of the traces the manifest lists are not in out"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "ecdf-0-default-recover0p1.png")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "figures" / "sphere-0-default-hybrid-measured-trial0.png"));
}

TEST(RenderCli, AnimationOfATracedTrialAsAnMp4) {
  Rendered r;
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  const auto run = run_poltrack(
      "render out --trial 0 --animation --frames 12 --fps 24 --size 96 --samples 1 --no-sphere --no-timeseries",
      r.dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  const fs::path mp4 = r.dir / "out" / "figures" / "animation-0-default-hybrid-measured-trial0.mp4";
  ASSERT_TRUE(fs::exists(mp4)) << run.out;
  EXPECT_TRUE(fs::exists(r.dir / "out" / "figures" / "animation-0-default-hybrid-oracle-trial0.mp4"));
  EXPECT_NE(run.out.find("2 figure(s)"), std::string::npos) << run.out;
  // The video has the asked frames and size (ffprobe comes with ffmpeg).
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height,codec_name -of csv=p=0 '" +
      mp4.string() + "' > '" + (r.dir / "probe.txt").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_text(r.dir / "probe.txt"), "h264,96,96,12\n");
  // An odd size cannot be encoded (yuv420p): a clear error, exit 2, and no video.
  const auto odd =
      run_poltrack("render out --trial 1 --animation --frames 4 --size 97 --samples 1 --out odd", r.dir.path());
  EXPECT_EQ(odd.status, 2) << odd.out << odd.err;
  EXPECT_NE(odd.err.find("97"), std::string::npos) << odd.err;
  EXPECT_FALSE(fs::exists(r.dir / "odd" / "animation-0-default-hybrid-measured-trial1.mp4"));
}

// The flags of `poltrack render` are generated from the render: section's schema, so
// every numeric option refuses the same out-of-range value with the same words on
// the command line and in a config file, and `--help` shows the schema's default.
TEST(RenderCli, FlagsAndTheRenderSectionShareOneDescription) {
  TempDir dir;
  const auto help = run_poltrack("render --help", dir.path());
  ASSERT_EQ(help.status, 0) << help.err;
  int checked = 0;
  for (const poltrack::ParamInfo& p : poltrack::figure_schema().describe()) {
    if (p.kind != poltrack::ParamInfo::Kind::number && p.kind != poltrack::ParamInfo::Kind::integer) continue;
    std::string flag = "--" + p.name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag << " missing from --help";
    EXPECT_NE(help.out.find("default " + p.default_value), std::string::npos) << p.name;
    ASSERT_TRUE(std::isfinite(p.range.lo)) << p.name << " has no lower bound to test";
    const std::string below = fmt::format("{}", p.range.lo - 1);
    const std::string words = poltrack::check_value(p, below);
    ASSERT_FALSE(words.empty()) << p.name << " accepts " << below;
    const auto cli = run_poltrack("render out " + flag + " " + below, dir.path());
    EXPECT_EQ(cli.status, 2) << cli.err;
    EXPECT_NE(cli.err.find(flag + ": " + words), std::string::npos) << cli.err;
    write_text(dir / (p.name + ".yaml"), small_config(1, 20) + "render: {" + p.name + ": " + below + "}\n");
    const auto yaml = run_poltrack("run " + p.name + ".yaml --out o --quiet", dir.path());
    EXPECT_EQ(yaml.status, 2) << yaml.err;
    EXPECT_NE(yaml.err.find("render." + p.name + ": " + words), std::string::npos) << yaml.err;
    ++checked;
  }
  EXPECT_GE(checked, 8);
}
