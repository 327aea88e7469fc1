#include "strategies/device_fit.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

namespace poltrack {
namespace {

// An orthonormal tangent basis (u, w) at s.
void tangent_basis(const Stokes& s, Stokes& u, Stokes& w) {
  const Stokes a = std::abs(s.x()) < 0.6 ? Stokes::UnitX() : std::abs(s.y()) < 0.6 ? Stokes::UnitY() : Stokes::UnitZ();
  u = s.cross(a).normalized();
  w = s.cross(u);
}

struct Problem {
  const std::vector<Probe>* probes;
  int stages;
  Device dev;  // its stages are the trial point
  Stokes s0, u, w;
  std::int64_t evaluations = 0;

  Stokes input(const double* x) const {
    const double a = x[4 * stages], b = x[4 * stages + 1];
    const double len = std::hypot(a, b);
    if (len == 0.0) return s0;
    return std::cos(len) * s0 + (std::sin(len) / len) * (a * u + b * w);
  }
  double cost(const double* x) {
    ++evaluations;
    for (int k = 0; k < stages; ++k) dev.set_stage(k, {x[4 * k], x[4 * k + 1], x[4 * k + 2], x[4 * k + 3]});
    const Stokes s_in = input(x);
    double sum = 0.0;
    for (const Probe& pr : *probes) sum += (pr.reading - dev.apply(pr.applied, s_in)).squaredNorm();
    return std::isfinite(sum) ? sum : std::numeric_limits<double>::max();
  }
  static double objective(unsigned, const double* x, double*, void* data) {
    return static_cast<Problem*>(data)->cost(x);
  }
};

}  // namespace

FitResult fit_device(const std::vector<Probe>& probes, const std::vector<StageParams>& nominal, double v_limit,
                     int starts) {
  FitResult best;
  best.stages = nominal;
  if (probes.empty() || nominal.empty()) return best;
  const int stages = static_cast<int>(nominal.size());
  const unsigned n = static_cast<unsigned>(4 * stages + 2);
  std::vector<double> lo(n), hi(n), step(n), x(n);
  for (int k = 0; k < stages; ++k) {
    const StageParams& p = nominal[static_cast<std::size_t>(k)];
    const double vals[4] = {p.v_pi, p.v0, p.va_bias, p.vc_bias};
    for (int j = 0; j < 4; ++j) {
      const auto i = static_cast<std::size_t>(4 * k + j);
      if (j < 2) {
        lo[i] = std::min(0.5 * vals[j], 1.5 * vals[j]);
        hi[i] = std::max(0.5 * vals[j], 1.5 * vals[j]);
        step[i] = 0.1 * std::abs(vals[j]);
      } else {
        lo[i] = vals[j] - 10.0;
        hi[i] = vals[j] + 10.0;
        step[i] = 0.5;
      }
    }
  }
  for (unsigned i = n - 2; i < n; ++i) {
    lo[i] = -std::numbers::pi;
    hi[i] = std::numbers::pi;
    step[i] = 0.3;
  }
  const Device guess(nominal, v_limit);
  const std::unique_ptr<nlopt_opt_s, void (*)(nlopt_opt)> opt(nlopt_create(NLOPT_LN_BOBYQA, n), &nlopt_destroy);
  if (!opt) return best;
  nlopt_set_lower_bounds(opt.get(), lo.data());
  nlopt_set_upper_bounds(opt.get(), hi.data());
  nlopt_set_xtol_rel(opt.get(), 1e-12);
  nlopt_set_maxeval(opt.get(), 20000);
  nlopt_set_initial_step(opt.get(), step.data());
  double best_cost = std::numeric_limits<double>::infinity();
  const std::size_t count = probes.size();
  starts = std::max(1, starts);
  for (int s = 0; s < starts; ++s) {
    const Probe& from = probes[static_cast<std::size_t>(s) * count / static_cast<std::size_t>(starts)];
    Problem pb{&probes, stages, guess, guess.invert(from.applied, from.reading).normalized(), {}, {}};
    if (!all_finite(pb.s0)) pb.s0 = Stokes::UnitZ();
    tangent_basis(pb.s0, pb.u, pb.w);
    for (int k = 0; k < stages; ++k) {
      const StageParams& p = nominal[static_cast<std::size_t>(k)];
      x[static_cast<std::size_t>(4 * k)] = p.v_pi;
      x[static_cast<std::size_t>(4 * k + 1)] = p.v0;
      x[static_cast<std::size_t>(4 * k + 2)] = p.va_bias;
      x[static_cast<std::size_t>(4 * k + 3)] = p.vc_bias;
    }
    x[n - 2] = x[n - 1] = 0.0;
    nlopt_set_min_objective(opt.get(), &Problem::objective, &pb);
    double f = std::numeric_limits<double>::infinity();
    nlopt_optimize(opt.get(), x.data(), &f);  // any result code: the cost says how good it is
    best.evaluations += pb.evaluations;
    if (std::isfinite(f) && f < best_cost) {
      best_cost = f;
      for (int k = 0; k < stages; ++k)
        best.stages[static_cast<std::size_t>(k)] = {
            x[static_cast<std::size_t>(4 * k)], x[static_cast<std::size_t>(4 * k + 1)],
            x[static_cast<std::size_t>(4 * k + 2)], x[static_cast<std::size_t>(4 * k + 3)]};
      best.s_in = pb.input(x.data());
      best.ok = true;
    }
  }
  best.rms = best.ok ? std::sqrt(best_cost / static_cast<double>(count)) : std::numeric_limits<double>::quiet_NaN();
  return best;
}

}  // namespace poltrack
