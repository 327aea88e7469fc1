// report.html (render/report.hpp): what a run's page holds, that every image and link
// it has points at a file of the folder, that it asks nothing of a network, and that a
// real browser (Debian's chromium, headless) loads it with every image and no console
// message.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>

#include "framework/format/results_layout.hpp"
#include "render/html.hpp"
#include "render/report_sections.hpp"
#include "tests/image_support.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::test;
namespace fs = std::filesystem;

namespace {

// A run of the small configuration with its figures in all three formats.
struct ReportRun {
  TempDir dir;
  Run run;
  fs::path page;
  ReportRun() {
    write_text(dir / "c.yaml", small_config(3, 120) + "render: {formats: [png, svg, pdf], samples: 1, size: 200}\n");
    run = run_poltrack("run c.yaml --out out --quiet", dir.path());
    page = dir / "out" / poltrack::layout::kReport;
  }
};

const ReportRun& report_run() {
  static const ReportRun r;
  return r;
}

std::string url_decoded(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The values of every src= and href= of the page, but in-page anchors.
std::vector<std::string> references(const std::string& html) {
  std::vector<std::string> out;
  const std::regex attr(R"re((?:src|href)="([^"#][^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attr); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

}  // namespace

TEST(ReportPage, ARunWritesItsConditionsTablesFiguresAndFiles) {
  const ReportRun& r = report_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  ASSERT_TRUE(fs::exists(r.page));
  const std::string html = read_text(r.page);
  EXPECT_NE(html.find("poltrack results: small"), std::string::npos);
  // The conditions, with the options' units from the schemas and the plugins.
  EXPECT_NE(html.find("<td>scenario.polarimeter.noise</td><td>0</td><td>rad</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>scenario.drift.speed</td><td>6283.19</td><td>rad/s</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>scenario.device.stages[0].v_pi</td><td>-10.5</td><td>V</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>period_s</td><td>1e-06</td><td>s</td>"), std::string::npos);
  EXPECT_NE(html.find("master seed</td><td>7</td>"), std::string::npos);
  // The strategies in their figure colours, the oracle named so.
  EXPECT_NE(html.find("</span>hybrid[oracle]</td><td>hybrid</td><td>yes (oracle)</td>"), std::string::npos);
  EXPECT_NE(html.find("</span>hybrid-measured</td><td>hybrid</td><td>no</td>"), std::string::npos);
  EXPECT_NE(html.find("<span class=\"opt\">dd = 0.2 V</span>"), std::string::npos);
  // Per metric the mean with its interval (3 trials: too few, flagged) and the paired comparison.
  EXPECT_NE(html.find("<h3 id=\"metric-chord_mean\">chord_mean</h3>"), std::string::npos);
  EXPECT_NE(html.find("n = 3: no interval"), std::string::npos);
  EXPECT_NE(html.find("Paired difference strategy − hybrid"), std::string::npos);
  // Every image is a figure of the folder, each format linked; every link resolves.
  for (const std::string& ref : references(html)) {
    EXPECT_EQ(ref.find("://"), std::string::npos) << ref;  // nothing from a network
    EXPECT_TRUE(fs::exists(r.page.parent_path() / url_decoded(ref))) << ref;
  }
  std::size_t pngs = 0, svgs = 0, images = 0;
  for (const auto& e : fs::directory_iterator(r.dir / "out" / "figures")) {
    pngs += e.path().extension() == ".png";
    svgs += e.path().extension() == ".svg";
  }
  for (std::size_t at = 0; (at = html.find("<img src=\"figures/", at)) != std::string::npos; ++at) ++images;
  EXPECT_GT(pngs, 4u);
  EXPECT_EQ(images, pngs);  // each figure once, as its PNG
  EXPECT_EQ(svgs, pngs);
  for (const char* file : {"summary.csv", "comparison.csv", "trials.csv", "manifest.json"})
    EXPECT_NE(html.find(fmt::format("href=\"{}\"", file)), std::string::npos) << file;
  EXPECT_NE(html.find("traces/"), std::string::npos);
}

TEST(ReportPage, WrittenBesideTheFiguresOfRenderOutAndNotWithNoReport) {
  const ReportRun& r = report_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir dir;
  const auto other = run_poltrack(
      fmt::format("render {} --out {} --no-sphere --no-timeseries", (r.dir / "out").string(), (dir / "figs").string()),
      dir.path());
  ASSERT_EQ(other.status, 0) << other.err;
  const fs::path page = dir / "figs" / poltrack::layout::kReport;
  ASSERT_TRUE(fs::exists(page)) << other.out;
  EXPECT_NE(other.out.find("report.html"), std::string::npos);
  for (const std::string& ref : references(read_text(page)))
    EXPECT_TRUE(fs::exists(page.parent_path() / url_decoded(ref))) << ref;
  const auto none = run_poltrack(
      fmt::format("render {} --out {} --no-report", (r.dir / "out").string(), (dir / "figs2").string()), dir.path());
  ASSERT_EQ(none.status, 0) << none.err;
  EXPECT_FALSE(fs::exists(dir / "figs2" / poltrack::layout::kReport));
}

TEST(ReportPage, EveryFigureKindHasItsHeading) {
  TempDir dir;
  for (std::string_view kind : poltrack::layout::kFigureKinds) write_text(dir / fmt::format("{}x.png", kind), "");
  write_text(dir / "notes.png", "");  // not a figure of poltrack's
  const std::string html = poltrack::render::report::figures(dir.path(), dir.path());
  std::size_t headings = 0, figures = 0;
  for (std::size_t at = 0; (at = html.find("<h3>", at)) != std::string::npos; ++at) ++headings;
  for (std::size_t at = 0; (at = html.find("<figure>", at)) != std::string::npos; ++at) ++figures;
  EXPECT_EQ(headings, poltrack::layout::kFigureKinds.size());
  EXPECT_EQ(figures, poltrack::layout::kFigureKinds.size());
  EXPECT_EQ(html.find("notes.png"), std::string::npos);
}

TEST(ReportPage, TextIsEscapedAndLinksEncoded) {
  using poltrack::render::html_escape;
  EXPECT_EQ(html_escape(R"(<a href="x">&'</a>)"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(poltrack::render::report::relative_href("/r/figures/a b#1.png", "/r"), "figures/a%20b%231.png");
  EXPECT_EQ(poltrack::render::report::relative_href("/r/summary.csv", "/r/figs"), "../summary.csv");
}

TEST(ReportPage, EveryCommittedReportPointsOnlyAtFilesOfItsFolder) {
  int pages = 0;
  for (const auto& e : fs::directory_iterator(fs::path(POLTRACK_SOURCE_DIR) / "results")) {
    const fs::path page = e.path() / poltrack::layout::kReport;
    if (!fs::exists(page)) continue;
    ++pages;
    for (const std::string& ref : references(read_text(page))) {
      EXPECT_EQ(ref.find("://"), std::string::npos) << page << ": " << ref;
      EXPECT_EQ(ref.find(".."), std::string::npos) << page << ": " << ref;
      EXPECT_TRUE(fs::exists(e.path() / url_decoded(ref))) << page << ": " << ref;
    }
  }
  EXPECT_GE(pages, 8);
}

#ifdef POLTRACK_CHROMIUM
namespace {

struct Browser {
  std::string dom, log;
};

// The page as headless chromium leaves it after its load event, and what it logged.
Browser open_in_chromium(const fs::path& page, const fs::path& work, const std::string& extra = "--dump-dom") {
  const fs::path dom = work / "dom.html", log = work / "chromium.log";
  const std::string cmd = fmt::format(
      "timeout 120 '{}' --headless=new --no-sandbox --disable-gpu --no-first-run --user-data-dir='{}' "
      "--enable-logging=stderr --v=0 --virtual-time-budget=20000 {} 'file://{}' > '{}' 2> '{}'",
      POLTRACK_CHROMIUM, (work / "profile").string(), extra, fs::absolute(page).string(), dom.string(), log.string());
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_text(log);
  return {read_text(dom), read_text(log)};
}

std::string body_attribute(const std::string& dom, const std::string& name) {
  const std::regex attr(name + R"re(="(\d+)")re");
  std::smatch m;
  return std::regex_search(dom, m, attr) ? m[1].str() : "";
}

// Console messages chromium logged for the page (not its own start-up noise).
std::vector<std::string> console_lines(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find("CONSOLE") != std::string::npos) out.push_back(line);
  return out;
}

}  // namespace

TEST(ReportBrowser, ChromiumLoadsEveryImageWithNoConsoleMessageAndKeepsAScreenshot) {
  const ReportRun& r = report_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir work;
  const Browser b = open_in_chromium(r.page, work.path());
  const std::string images = body_attribute(b.dom, "data-images");
  ASSERT_FALSE(images.empty()) << "the page's load script did not run:\n" << b.dom.substr(0, 400);
  EXPECT_GT(std::stoi(images), 4);
  EXPECT_EQ(body_attribute(b.dom, "data-images-loaded"), images);
  EXPECT_TRUE(console_lines(b.log).empty()) << fmt::format("{}", fmt::join(console_lines(b.log), "\n"));
  // The screenshot is kept in the build tree, beside the program, for a person to look at.
  const fs::path shot = fs::path(POLTRACK_BINARY).parent_path() / "report-screenshot.png";
  fs::remove(shot);
  open_in_chromium(r.page, work.path(), fmt::format("--window-size=1400,2400 --screenshot='{}'", shot.string()));
  ASSERT_TRUE(fs::exists(shot));
  const poltrack::render::Image img = poltrack::render::read_png(shot);
  EXPECT_EQ(img.width, 1400);
  EXPECT_GT(count_color(img, poltrack::render::PlColor{255, 255, 255}, 0), 0);
  EXPECT_LT(count_color(img, poltrack::render::PlColor{255, 255, 255}, 0), img.width * img.height * 98 / 100);
}

TEST(ReportBrowser, AMissingFigureIsFlaggedOnThePageAndInTheConsole) {
  const ReportRun& r = report_run();
  ASSERT_EQ(r.run.status, 0) << r.run.err;
  TempDir copy;
  fs::copy(r.dir / "out", copy / "out", fs::copy_options::recursive);
  fs::path removed;
  for (const auto& e : fs::directory_iterator(copy / "out" / "figures"))
    if (e.path().extension() == ".png" && removed.empty()) removed = e.path();
  ASSERT_FALSE(removed.empty());
  fs::remove(removed);
  TempDir work;
  const Browser b = open_in_chromium(copy / "out" / poltrack::layout::kReport, work.path());
  const int images = std::stoi(body_attribute(b.dom, "data-images"));
  EXPECT_EQ(std::stoi(body_attribute(b.dom, "data-images-loaded")), images - 1);
  EXPECT_NE(b.dom.find("1 figure(s) did not load"), std::string::npos);
  EXPECT_FALSE(console_lines(b.log).empty());
}

TEST(ReportBrowser, TheCommittedPaperReportLoadsWhole) {
  const fs::path page = fs::path(POLTRACK_SOURCE_DIR) / "results" / "paper" / poltrack::layout::kReport;
  ASSERT_TRUE(fs::exists(page));
  TempDir work;
  const Browser b = open_in_chromium(page, work.path());
  const std::string images = body_attribute(b.dom, "data-images");
  ASSERT_FALSE(images.empty());
  EXPECT_GT(std::stoi(images), 0);
  EXPECT_EQ(body_attribute(b.dom, "data-images-loaded"), images);
  EXPECT_TRUE(console_lines(b.log).empty());
}
#endif
