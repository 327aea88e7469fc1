// Render time of the Poincaré sphere figure (render/): 1024x1024, a 10^4-point
// trajectory drawn as points joined by a line, supersampling 2 and 4.
// POLTRACK_RENDER_SAMPLE=path.png also writes one such figure there.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "render/sphere.hpp"

using namespace poltrack;
using namespace poltrack::render;

namespace {

// A slow random walk on the sphere (input, green), a copy pulled toward the
// target (output, red), and two targets (black).
std::vector<PointSet> figure_sets(int n) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> d(0.0, 1.0);
  PointSet in{{}, {20, 150, 40}, true}, out{{}, {220, 30, 30}, true};
  const Stokes t1 = Stokes(0.75, 0.45, 0.5).normalized(), t2 = Stokes(0.2, 0.9, -0.35).normalized();
  Stokes s = Stokes(0.3, 0.2, 0.93).normalized(), o = s;
  for (int i = 0; i < n; ++i) {
    s = (s + 0.01 * Stokes(d(g), d(g), d(g))).normalized();
    const Stokes& t = i < n / 2 ? t1 : t2;
    o = (o + 0.004 * (t - o) + 0.002 * Stokes(d(g), d(g), d(g))).normalized();
    in.points.push_back(s);
    out.points.push_back(o);
  }
  in.points.resize(static_cast<std::size_t>(n));
  out.points.resize(static_cast<std::size_t>(n) / 10);  // keep the total at ~n + n/10 points
  return {in, out, PointSet{{t1, t2}, {0, 0, 0}, false}};
}

void BM_RenderSphere(benchmark::State& state) {
  SphereView v;
  v.width = v.height = 1024;
  v.samples = static_cast<int>(state.range(0));
  std::vector<PointSet> sets = figure_sets(10000);
  sets.resize(1);  // exactly 10^4 trajectory points, points + line
  for (auto _ : state) {
    Image img = render_sphere(v, sets);
    benchmark::DoNotOptimize(img.rgba.data());
  }
  state.SetLabel("1024x1024, 1e4 points + line, samples " + std::to_string(v.samples));
}
BENCHMARK(BM_RenderSphere)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (const char* p = std::getenv("POLTRACK_RENDER_SAMPLE"); p && *p) {
    SphereView v;
    v.width = v.height = 1024;
    write_png(p, render_sphere(v, figure_sets(2000)));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
