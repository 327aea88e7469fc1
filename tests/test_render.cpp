// The Poincaré sphere renderer (render/): PNG output, and pixel facts at the
// positions project() gives — colors in front, blending behind, labels, threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <thread>

#include "framework/core/error.hpp"
#include "render/image.hpp"
#include "render/sphere.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;
using namespace poltrack::render;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Rgb = std::array<std::uint8_t, 3>;
const Rgb kRed{220, 30, 30}, kGreen{20, 150, 40}, kBlack{0, 0, 0};

Rgb pixel(const Image& img, double x, double y) {
  const std::uint8_t* p = img.at(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)));
  return {p[0], p[1], p[2]};
}
Rgb pixel(const Image& img, const Projected& q) { return pixel(img, q.x, q.y); }

Stokes view_dir(const SphereView& v) {
  const double az = v.azimuth_deg * kDeg, el = v.elevation_deg * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

// A target on the front hemisphere away from the drawn circles and axes.
Stokes front_target(const SphereView& v) { return (view_dir(v) + Stokes(0.25, -0.35, 0.2)).normalized(); }

// Saves a figure where POLTRACK_RENDER_SAMPLE names a path (to look at it).
void maybe_save(const Image& img) {
  if (const char* p = std::getenv("POLTRACK_RENDER_SAMPLE"); p && *p) write_png(p, img);
}

}  // namespace

TEST(RenderPng, WritesRgba8OfTheAskedSizeAndReadsItBack) {
  test::TempDir dir;
  SphereView v;
  v.width = 320;
  v.height = 240;
  v.samples = 2;
  const Image img = render_sphere(v, {});
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  ASSERT_EQ(img.rgba.size(), 320u * 240u * 4u);
  const auto path = dir / "sphere.png";
  write_png(path, img);
  // IHDR: width, height (big-endian), bit depth 8, colour type 6 (RGBA).
  std::ifstream in(path, std::ios::binary);
  unsigned char h[26];
  in.read(reinterpret_cast<char*>(h), sizeof h);
  ASSERT_TRUE(in.good());
  EXPECT_EQ(std::string(reinterpret_cast<char*>(h + 1), 3), "PNG");
  EXPECT_EQ((h[16] << 24) | (h[17] << 16) | (h[18] << 8) | h[19], 320);
  EXPECT_EQ((h[20] << 24) | (h[21] << 16) | (h[22] << 8) | h[23], 240);
  EXPECT_EQ(h[24], 8);
  EXPECT_EQ(h[25], 6);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 320);
  EXPECT_EQ(back.height, 240);
  EXPECT_EQ(back.rgba, img.rgba);
  // No temporary file is left next to it.
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(RenderPng, MissingOrCorruptFileThrowsNamingIt) {
  test::TempDir dir;
  const auto missing = dir / "nope.png";
  try {
    read_png(missing);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.png"), std::string::npos) << e.what();
  }
  const auto corrupt = dir / "corrupt.png";
  test::write_text(corrupt, "\x89PNG\r\n\x1a\n this is not a png at all");
  try {
    read_png(corrupt);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.png"), std::string::npos) << e.what();
  }
  // A PNG cut short is corrupt too.
  Image img{8, 8, std::vector<std::uint8_t>(8 * 8 * 4, 200)};
  const auto good = dir / "good.png";
  write_png(good, img);
  std::string bytes = test::read_text(good);
  test::write_text(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(read_png(dir / "cut.png"), std::runtime_error);
  // Writing into a folder that does not exist names the file.
  try {
    write_png(dir / "no_such_dir" / "x.png", img);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.png"), std::string::npos) << e.what();
  }
}

TEST(RenderSphere, BackgroundWhereNothingIsDrawn) {
  SphereView v;
  v.width = 300;
  v.height = 200;
  v.samples = 2;
  v.background = {250, 248, 240};
  const Image img = render_sphere(v, {});
  for (auto [x, y] : {std::pair{0, 0}, {299, 0}, {0, 199}, {299, 199}, {5, 100}, {294, 100}}) {
    const std::uint8_t* p = img.at(x, y);
    EXPECT_EQ(p[0], 250);
    EXPECT_EQ(p[1], 248);
    EXPECT_EQ(p[2], 240);
    EXPECT_EQ(p[3], 255);
  }
  // The sphere itself is drawn: its centre is not the background.
  EXPECT_NE(pixel(img, 150, 100), (Rgb{250, 248, 240}));
}

TEST(RenderSphere, FrontPointsKeepTheirExactColourAtTheirProjectedPixel) {
  SphereView v;  // defaults: 800x800, azimuth 35, elevation 25, samples 4
  const Stokes t = front_target(v);
  // Output SOPs on a small ring around the target, the target itself in black.
  PointSet out{{}, kRed, false, 1.0, false};
  const Stokes a = t.cross(Stokes::UnitZ()).normalized(), b = t.cross(a);
  for (int k = 0; k < 8; ++k) {
    const double phi = 2 * std::numbers::pi * k / 8;
    out.points.push_back((t + 0.12 * (std::cos(phi) * a + std::sin(phi) * b)).normalized());
  }
  PointSet target{{t}, kBlack, false, 1.0, false};
  const Image img = render_sphere(v, {out, target});
  maybe_save(img);
  for (const Stokes& p : out.points) {
    const Projected q = project(v, p);
    ASSERT_TRUE(q.front);
    EXPECT_EQ(pixel(img, q), kRed) << q.x << "," << q.y;
  }
  const Projected qt = project(v, t);
  ASSERT_TRUE(qt.front);
  EXPECT_EQ(pixel(img, qt), kBlack);
  // Between the ring points (away from them) the sphere shows, not red.
  const Projected mid = project(v, (t + 0.06 * a).normalized());
  EXPECT_NE(pixel(img, mid), kRed);
}

TEST(RenderSphere, PerSetPointSizesAndSmallPointsOnTopOfBigOnes) {
  SphereView v;
  v.width = v.height = 400;
  v.samples = 1;
  v.point_size = 6;
  const Stokes t = front_target(v);
  // The output exactly on its target: the big black target marker is drawn first, the red output on it.
  PointSet target{{t}, kBlack, false, 3.0, false};
  PointSet out{{t}, kRed, false, 1.0, false};
  const Image img = render_sphere(v, {target, out});
  const Projected q = project(v, t);
  ASSERT_TRUE(q.front);
  EXPECT_EQ(pixel(img, q), kRed);
  // The target's disc is 3 x 6 = 18 px wide: black 6 px from the centre (outside the red dot), not at 12 px.
  EXPECT_EQ(pixel(img, q.x + 6.0, q.y), kBlack);
  EXPECT_EQ(pixel(img, q.x, q.y + 6.0), kBlack);
  EXPECT_NE(pixel(img, q.x + 12.0, q.y), kBlack);
  // The same with the order of the sets swapped: size, not order, decides.
  EXPECT_EQ(pixel(render_sphere(v, {out, target}), q), kRed);
  PointSet bad = out;
  bad.size = 0;
  EXPECT_THROW(render_sphere(v, {bad}), poltrack::Error);
}

TEST(RenderSphere, RingMarkersShowWhatLiesInsideThem) {
  SphereView v;
  v.width = v.height = 400;
  v.samples = 1;
  v.point_size = 6;
  const Stokes t = front_target(v);
  // A target ring 4 x 6 = 24 px across (ring 2.4 px wide) over an output on the target.
  PointSet target{{t}, kBlack, false, 4.0, true};
  PointSet out{{t}, kRed, false, 1.0, false};
  const Image img = render_sphere(v, {target, out});
  const Projected q = project(v, t);
  ASSERT_TRUE(q.front);
  EXPECT_EQ(pixel(img, q), kRed);                  // inside the ring: the output
  EXPECT_EQ(pixel(img, q.x + 11.0, q.y), kBlack);  // on the ring
  EXPECT_EQ(pixel(img, q.x - 11.0, q.y), kBlack);
  EXPECT_NE(pixel(img, q.x + 6.0, q.y), kBlack);  // between the dot and the ring: the sphere
  EXPECT_NE(pixel(img, q.x + 6.0, q.y), kRed);
  EXPECT_NE(pixel(img, q.x + 16.0, q.y), kBlack);  // outside the ring
  // A ring is drawn over a bigger disc of another set.
  PointSet big{{t}, kGreen, false, 8.0, false};
  EXPECT_EQ(pixel(render_sphere(v, {target, big}), q.x + 11.0, q.y), kBlack);
}

TEST(RenderSphere, ProjectAgreesWithTheDrawingEverywhereInFront) {
  SphereView v;
  v.width = 500;
  v.height = 400;  // not square
  v.samples = 3;
  v.azimuth_deg = -70;
  v.elevation_deg = 40;
  v.labels = false;
  const Stokes d = view_dir(v);
  int checked = 0;
  for (int i = 0; i < 40; ++i) {
    // A spread of SOPs over the front hemisphere, one per render so none overlap.
    const Stokes p = (d + 0.9 * Stokes(std::sin(1.3 * i), std::cos(2.1 * i), std::sin(0.7 * i + 1))).normalized();
    const Projected q = project(v, p);
    if (!q.front || p.dot(d) < 0.05) continue;
    const Image img = render_sphere(v, {{{p}, kGreen, false}});
    EXPECT_EQ(pixel(img, q), kGreen) << "point " << i << " at " << q.x << "," << q.y;
    ++checked;
    if (checked == 8) break;
  }
  EXPECT_GE(checked, 6);
}

TEST(RenderSphere, InputTrajectoryIsGreenAlongItsLine) {
  SphereView v;
  v.labels = false;
  // An arc of the equator on the front side, 10 degree steps, joined by a line.
  PointSet in{{}, kGreen, true, 1.0, false};
  for (int k = -6; k <= 6; ++k) {
    const double phi = (v.azimuth_deg + 10.0 * k) * kDeg;
    in.points.emplace_back(std::cos(phi), std::sin(phi), 0.0);
  }
  const Image img = render_sphere(v, {in});
  auto greenish = [](Rgb c) { return c[1] > 100 && c[0] < 70 && c[2] < 80; };
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const Projected q = project(v, in.points[i]);
    ASSERT_TRUE(q.front);
    EXPECT_EQ(pixel(img, q), kGreen);
    if (i == 0) continue;
    // Along the line between the points: 1/4, 1/2, 3/4 of the way.
    for (double f : {0.25, 0.5, 0.75}) {
      const Projected m = project(v, (1 - f) * in.points[i - 1] + f * in.points[i]);
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) found = greenish(pixel(img, m.x + dx, m.y + dy));
      EXPECT_TRUE(found) << "segment " << i << " at " << f << ": " << m.x << "," << m.y;
    }
  }
  // Without the line, the midpoints are not green.
  in.line = false;
  const Image dots = render_sphere(v, {in});
  const Projected m = project(v, 0.5 * (in.points[3] + in.points[4]));
  EXPECT_FALSE(greenish(pixel(dots, m)));
}

TEST(RenderSphere, BackPointIsBlendedDimmerThanInFront) {
  SphereView v;
  v.width = v.height = 400;
  v.samples = 2;
  v.labels = false;
  const Stokes p = front_target(v);
  PointSet set{{p}, kRed, false, 1.0, false};
  const Image front = render_sphere(v, {set});
  const Projected qf = project(v, p);
  ASSERT_TRUE(qf.front);
  EXPECT_EQ(pixel(front, qf), kRed);
  // Looking from the opposite side, the same point is behind the sphere.
  SphereView opposite = v;
  opposite.azimuth_deg += 180;
  opposite.elevation_deg = -v.elevation_deg;
  const Image back = render_sphere(opposite, {set});
  const Projected qb = project(opposite, p);
  ASSERT_FALSE(qb.front);
  const Rgb c = pixel(back, qb);
  EXPECT_NE(c, kRed);
  EXPECT_GT(c[0], c[1] + 60) << "still reddish";  // visible through the sphere
  EXPECT_GT(c[1], kRed[1] + 20) << "blended with the sphere";
  EXPECT_GT(c[2], kRed[2] + 20) << "blended with the sphere";
}

TEST(RenderSphere, AzimuthMovesTheProjectedPoint) {
  SphereView v;
  v.width = v.height = 400;
  v.samples = 2;
  v.labels = false;
  v.elevation_deg = 0;
  const Stokes p = Stokes(std::cos(20 * kDeg), 0.0, std::sin(20 * kDeg));  // near +s1, above the equator
  const double r = 0.38 * 400;                                             // sphere radius in pixels
  v.azimuth_deg = 0;
  const Projected q0 = project(v, p);
  EXPECT_NEAR(q0.x, 200.0, 1e-9);  // straight ahead
  EXPECT_NEAR(q0.y, 200.0 - r * std::sin(20 * kDeg), 1e-9);
  EXPECT_TRUE(q0.front);
  // Turning the view toward +s2 moves +s1 to the left, and the other way to the right.
  v.azimuth_deg = 60;
  const Projected ql = project(v, p);
  EXPECT_NEAR(ql.x, 200.0 - r * std::cos(20 * kDeg) * std::sin(60 * kDeg), 1e-9);
  EXPECT_NEAR(ql.y, q0.y, 1e-9);
  EXPECT_TRUE(ql.front);
  const Image left = render_sphere(v, {{{p}, kRed, false}});
  EXPECT_EQ(pixel(left, ql), kRed);
  EXPECT_NE(pixel(left, q0), kRed);
  v.azimuth_deg = -60;
  const Projected qr = project(v, p);
  EXPECT_NEAR(qr.x, 200.0 + r * std::cos(20 * kDeg) * std::sin(60 * kDeg), 1e-9);
  const Image right = render_sphere(v, {{{p}, kRed, false}});
  EXPECT_EQ(pixel(right, qr), kRed);
  // Behind once the view has turned more than 90 degrees away.
  v.azimuth_deg = 120;
  EXPECT_FALSE(project(v, p).front);
}

TEST(RenderLabels, AxisLabelsNearTheAxisEndsAndOnlyWhenAsked) {
  SphereView v;
  v.samples = 2;
  const int em = static_cast<int>(std::lround(0.032 * 800));
  auto dark_in_box = [&](const Image& img, const Projected& c) {
    int n = 0;
    for (int y = static_cast<int>(c.y) - 2 * em; y <= static_cast<int>(c.y) + 2 * em; ++y)
      for (int x = static_cast<int>(c.x) - 2 * em; x <= static_cast<int>(c.x) + 2 * em; ++x) {
        if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
        const std::uint8_t* p = img.at(x, y);
        n += p[0] < 40 && p[1] < 40 && p[2] < 40;  // ink, darker than any drawn line
      }
    return n;
  };
  const Image with = render_sphere(v, {});
  v.labels = false;
  const Image without = render_sphere(v, {});
  for (int k = 0; k < 3; ++k) {
    const Projected tip = project(v, 1.2 * Stokes::Unit(k));
    EXPECT_GT(dark_in_box(with, tip), 20) << "S" << k + 1;
    EXPECT_EQ(dark_in_box(without, tip), 0) << "S" << k + 1;
  }
}

TEST(RenderConcurrency, TwoThreadsGiveTheSequentialImages) {
  SphereView a, b;
  a.width = a.height = b.width = b.height = 300;
  a.samples = b.samples = 2;
  b.azimuth_deg = 120;
  b.elevation_deg = -10;
  std::vector<PointSet> sets{{{front_target(a), front_target(b)}, kRed, true, 1.0, false},
                             {{Stokes::UnitX(), Stokes::UnitY(), Stokes::UnitZ()}, kBlack, false, 2.0, false}};
  const Image sa = render_sphere(a, sets), sb = render_sphere(b, sets);
  for (int round = 0; round < 3; ++round) {
    Image ta, tb;
    std::thread t1([&] { ta = render_sphere(a, sets); });
    std::thread t2([&] { tb = render_sphere(b, sets); });
    t1.join();
    t2.join();
    EXPECT_EQ(ta.rgba, sa.rgba);
    EXPECT_EQ(tb.rgba, sb.rgba);
  }
  EXPECT_NE(sa.rgba, sb.rgba);
}
