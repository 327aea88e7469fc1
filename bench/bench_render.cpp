// Render time of the Poincaré sphere figure (render/): 1024x1024, a 10^4-point
// trajectory drawn as points joined by a line, supersampling 2 and 4; and of the
// trace animation: 300 frames of 800x800 (the figure's defaults) of a 1000-period
// trace, rendered on all cores and encoded to H.264 MP4 by ffmpeg, supersampling
// 2 (the animation's default) and 4.
// POLTRACK_RENDER_SAMPLE=path.png also writes one such figure there, and
// POLTRACK_ANIMATION_SAMPLE=path.mp4 the benchmark's video.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "render/animation.hpp"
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

// A 1000-period trace: the input's random walk, the output pulled toward the
// target, which switches halfway (as in figure_sets).
TraceFile animation_trace(int n) {
  const std::vector<PointSet> sets = figure_sets(n);
  TraceFile t;
  std::mt19937_64 g(11);
  std::normal_distribution<double> d(0.0, 1.0);
  const Stokes t1 = sets[2].points[0], t2 = sets[2].points[1];
  Stokes o = sets[0].points[0];
  for (int i = 0; i < n; ++i) {
    const Stokes& target = i < n / 2 ? t1 : t2;
    o = (o + 0.02 * (target - o) + 0.002 * Stokes(d(g), d(g), d(g))).normalized();
    t.period.push_back(i + 1);
    t.t_s.push_back((i + 1) * 1e-6);
    t.s_in.push_back(sets[0].points[static_cast<std::size_t>(i)]);
    t.s_out.push_back(o);
    t.meas.push_back(o);
    t.target.push_back(target);
    t.chord.push_back((o - target).norm());
  }
  return t;
}

void BM_Animation(benchmark::State& state) {
  const TraceFile t = animation_trace(1000);
  AnimationOptions opt;  // 800x800, 300 frames at 30 fps, all cores
  opt.view.samples = static_cast<int>(state.range(0));
  const std::filesystem::path mp4 =
      std::filesystem::temp_directory_path() / ("poltrack-bench-animation-" + std::to_string(::getpid()) + ".mp4");
  for (auto _ : state) render_animation(t, opt, mp4);
  std::error_code ec;
  std::filesystem::remove(mp4, ec);
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(opt.frames) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel("800x800, 300 frames of a 1000-period trace, samples " + std::to_string(opt.view.samples) +
                 ", H.264 encode included");
}
// Samples 2 is the animation's default, 4 the sphere figure's.
BENCHMARK(BM_Animation)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  if (const char* p = std::getenv("POLTRACK_RENDER_SAMPLE"); p && *p) {
    SphereView v;
    v.width = v.height = 1024;
    write_png(p, render_sphere(v, figure_sets(2000)));
  }
  if (const char* p = std::getenv("POLTRACK_ANIMATION_SAMPLE"); p && *p) render_animation(animation_trace(1000), {}, p);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
