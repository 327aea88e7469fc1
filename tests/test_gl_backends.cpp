// The sphere's two off-screen OpenGL backends (render/gl_context.hpp): both are there
// on Debian 12, both draw the same figure within the tolerance docs/design.md states,
// a configuration chooses one, and a name that is neither is refused.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "framework/core/error.hpp"
#include "render/gl_context.hpp"
#include "render/image.hpp"
#include "render/sphere.hpp"
#include "tests/test_support.hpp"

using namespace poltrack::render;
using namespace poltrack::test;
namespace fs = std::filesystem;

namespace {

// A sphere with random SOPs (fixed seed) on both hemispheres, joined and not.
std::vector<PointSet> random_sets() {
  std::mt19937_64 rng(20261225);
  std::normal_distribution<double> g;
  PointSet path{{}, {30, 140, 60}, true, 1.0, false}, marks{{}, {210, 40, 40}, false, 2.0, false};
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d v(g(rng), g(rng), g(rng));
    (k % 2 ? path : marks).points.push_back(poltrack::Stokes(v.normalized()));
  }
  return {path, marks};
}

// Pixels whose largest channel difference exceeds `tol`.
long differing(const Image& a, const Image& b, int tol) {
  long n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4)
    for (int c = 0; c < 3; ++c)
      if (std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])) > tol) {
        ++n;
        break;
      }
  return n;
}

}  // namespace

TEST(GlBackends, BothWorkHereAndAutoTakesOsmesaFirst) {
  for (const auto b : {GlBackend::osmesa, GlBackend::egl}) EXPECT_EQ(gl_backend_problem(b), "") << name_of(b);
  EXPECT_EQ(choose_gl_backend("auto"), GlBackend::osmesa);
  EXPECT_EQ(choose_gl_backend("egl"), GlBackend::egl);
  EXPECT_THROW(choose_gl_backend("vulkan"), poltrack::Error);
}

TEST(GlBackends, OsmesaAndEglDrawTheSameSphereWithinTolerance) {
  for (const int samples : {1, 4}) {
    SphereView v;
    v.width = v.height = 320;
    v.samples = samples;
    v.renderer = "osmesa";
    const Image a = render_sphere(v, random_sets());
    v.renderer = "egl";
    const Image b = render_sphere(v, random_sets());
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    // The stated tolerance: no channel of any pixel more than 2 levels apart.
    EXPECT_EQ(differing(a, b, 2), 0) << "samples " << samples;
    std::printf("samples %d: %ld of %d pixels differ at all\n", samples, differing(a, b, 0), v.width * v.height);
    // The same figure again on one thread's kept context, at another size, is drawn afresh.
    v.width = v.height = 200;
    const Image c = render_sphere(v, random_sets());
    v.renderer = "osmesa";
    EXPECT_EQ(differing(c, render_sphere(v, random_sets()), 2), 0);
  }
}

TEST(GlBackends, ARunsRenderSectionChoosesTheRendererAndRefusesAnUnknownOne) {
  TempDir dir;
  write_text(dir / "c.yaml",
             small_config(2, 60) + "render: {renderer: egl, size: 160, samples: 1, timeseries: false}\n");
  const auto run = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "figures" / "sphere-0-default-hybrid-measured-trial0.png"));
  write_text(dir / "bad.yaml", small_config(2, 60) + "render: {renderer: vulkan}\n");
  const auto bad = run_poltrack("run bad.yaml --out out2 --quiet", dir.path());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.yaml:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("vulkan"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("auto, osmesa, egl"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

// Where OSMesa is gone (here: its file hidden behind /dev/null in a private mount
// namespace), `auto` takes EGL and the sphere is the same figure.
TEST(GlBackends, WithoutOsmesaAutoTakesEglAndDrawsTheSameSphere) {
  const std::string lib = gl_backend_library(GlBackend::osmesa);
  if (lib.empty() || lib.front() != '/') GTEST_SKIP() << "OSMesa was not found at configure time: " << lib;
  const std::string hide = fmt::format("mount --bind /dev/null '{}'", fs::canonical(lib).string());
  if (std::system(fmt::format("unshare -m sh -c \"{}\" > /dev/null 2>&1", hide).c_str()) != 0)
    GTEST_SKIP() << "needs a private mount namespace (unshare -m and mount, as root)";
  TempDir dir;
  write_text(dir / "c.yaml", small_config(2, 60) + "render: {size: 160, samples: 2, timeseries: false}\n");
  const std::string cmd = fmt::format(
      "cd '{0}' && unshare -m sh -c \"{1} && '{2}' --version > version.txt && '{2}' run c.yaml --out egl --quiet\" "
      "> log.txt 2>&1 && '{2}' run c.yaml --out osmesa --quiet >> log.txt 2>&1",
      dir.path().string(), hide, POLTRACK_BINARY);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text(dir / "log.txt");
  const std::string version = read_text(dir / "version.txt");
  EXPECT_NE(version.find("osmesa ("), std::string::npos) << version;
  EXPECT_NE(version.find("): unavailable: cannot load OSMesa"), std::string::npos) << version;
  EXPECT_NE(version.find("renderer: auto takes egl"), std::string::npos) << version;
  const std::string sphere = "figures/sphere-0-default-hybrid-measured-trial0.png";
  const Image a = read_png(dir / "egl" / sphere), b = read_png(dir / "osmesa" / sphere);
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  EXPECT_EQ(differing(a, b, 2), 0);
}
