// `nlopt`: derivative-free optimization of the electrode voltages with any of
// NLopt's derivative-free algorithms, by its NLopt name (LN_* local trackers,
// GN_* global acquisition).
//
// Time (docs/design.md §4): every objective evaluation is one measurement period,
// port.measure(x, Phase::probe); its output error counts in the statistics like
// any other period. The objective is the measured chord |normalize(reading) - t|
// with the reading's own target t; a missing reading (non-finite or zero) is the
// worst chord, 2.0, so NLopt never sees a NaN.
//
// Bounds (`box`): by default every voltage in [-v_limit, v_limit] of the calibrated
// device. `box: principal` narrows each stage to the bounding box of its principal
// domain |Gamma| <= pi on the calibrated device, widened by 10% for calibration
// error: bias +- 1.1 sqrt(4 V0^2 + Vpi^2) / 2 (about +-12 V for the reference
// stage) — it still holds every rotation a stage can make, and a global search
// then covers one copy of the periodic landscape instead of about 25.
//
// Runs and restarts. One optimizer run starts from a point x0 and ends at the
// first of:
//   - the algorithm's own stop (xtol) or `budget` evaluations;
//   - the trial's schedule: every `restart_every`-th evaluation of the trial
//     (evaluations K, 2K, ...; 0 = off);
//   - an error rise: a valid reading whose chord exceeds the best chord of the
//     current run by more than `restart_above` (0 = off) plus what its distance
//     from the best point can explain. The chord is Lipschitz in the voltages:
//     moving stage k's (Va, Vc) by d volts rotates the output by at most L_k d
//     radians, L_k = sqrt(2) pi max(1/|Vpi|, 1/(2|V0|)) from the calibrated
//     device, so the rule is  chord > best + sum_k L_k |x_k - best_k| + restart_above.
//     The optimizer's own exploration on an unchanged landscape can never fire it;
//     a drift or disturbance that moves the landscape under a converged optimizer
//     does. With a noisy polarimeter, keep restart_above above the noise spread;
//   - a target change (a reading whose target differs from the run's target: the
//     landscape changed);
//   - the end of the trial.
// The next run starts from the best point of the run that ended (by measured
// chord), or from the last applied voltages when that run had no valid reading.
// The first run starts from the initial voltages. Global algorithms (GN_*)
// ignore x0 and search the whole box every run.
// Unwrapping (`unwrap`, default on): a restart point is first mapped, stage by
// stage, to the voltages of the same rotation on the calibrated device with
// retardation |Gamma| <= pi. At full-wave retardation |Gamma| = 2 pi m the stage
// is the identity whatever its axis, so the chord is flat along that circle and
// local algorithms (COBYLA especially) crawl there; the principal domain holds
// every rotation a stage can make and has no such circle. With calibration error
// the mapped point is slightly off (about 2 pi m times the relative error of the
// estimated Vpi, V0), which the next run corrects.
// Initial step of a run: `step` for the first run and after a target change;
// otherwise the step a restart needs near a good point, 2 c / L (c the best chord
// of the run that ended, or the chord that fired an error rise; L = max_k L_k),
// clamped to [step/100, step] — so a converged tracker restarts with probes
// about as small as its error instead of jumping by `step`.
//
// Stopping: before each measurement the objective checks port.done() (and any
// pending restart); if set, it calls nlopt_force_stop and returns without
// measuring, so NLopt returns and run() returns with port.done() true, never
// calling measure after the last period.
//
// Implementation notes. The optimizer is driven through NLopt's C API (the
// header nlopt.hpp wraps it): nlopt::opt::optimize throws an exception — which
// allocates — for every forced stop, and forced stops are how restarts happen,
// every few dozen periods. The C API returns codes instead. One nlopt_opt is
// created per trial and reused by every run; the point is a fixed-size array, so
// this file allocates nothing per run or per evaluation. Exceptions thrown by the
// port (PlantError, StrategyError) are caught inside the C callback (they must not
// cross NLopt's C frames), the run is stopped, and they are rethrown from run().
//
// Heap use inside NLopt (its C core calls malloc, which operator-new counters do
// not see; counted with an interposed malloc on Debian's NLopt 2.7.1, 2 voltages):
//   per run (nlopt_optimize call), none per evaluation: LN_PRAXIS 1, LN_NELDERMEAD 4,
//     LN_BOBYQA 5, LN_COBYLA 7, GN_ISRES 3, GN_CRS2_LM 31, GN_ESCH 103;
//   LN_SBPLX: 5 per run plus about one per subspace sweep (every few evaluations);
//   GN_DIRECT, GN_DIRECT_L, GN_DIRECT_L_RAND: about 2 per evaluation (DIRECT keeps
//     every rectangle it has divided, until the run ends), bounded by `budget`.
// Runs end on budget, convergence, target changes and error rises, so in steady
// state a local tracker mallocs a few times per restart — not per period, but not
// zero either; the project's counting allocator cannot see it.
//
// Randomness: stochastic algorithms (GN_CRS2_LM, GN_DIRECT_L_RAND, GN_ISRES,
// GN_ESCH, LN_PRAXIS) use NLopt's Mersenne Twister; it is seeded with
// nlopt_srand() right before every run from the trial's strategy stream. Debian's
// NLopt 2.7.1 keeps that generator in thread-local storage (its state is read via
// __tls_get_addr), so concurrent trials on different threads do not share it; a
// run never leaves its thread, so results depend only on the trial's key.
#include <nlopt.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <numbers>

#include "framework/config/registry.hpp"

namespace poltrack {
namespace {

// The derivative-free algorithms on offer (all need only bounds and an objective).
// Not offered: gradient-based ones (LD_*, there is no gradient), those needing a
// subsidiary optimizer (MLSL, AUGLAG), and LN_NEWUOA_BOUND, whose bound-constrained
// subproblem mallocs hundreds of times per evaluation.
const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names{"LN_COBYLA",  "LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX",
                                              "LN_PRAXIS",  "GN_DIRECT", "GN_DIRECT_L",   "GN_DIRECT_L_RAND",
                                              "GN_CRS2_LM", "GN_ISRES",  "GN_ESCH"};
  return names;
}

struct NloptOptions {
  std::string algorithm = "LN_COBYLA";  // of the five local ones, the best tracker of the paper's drift
  std::int64_t budget = 40;             // evaluations (periods) per optimizer run
  std::int64_t restart_every = 0;       // restart at every K-th evaluation of the trial; 0 = off
  double restart_above = 0.03;          // chord: restart when a reading exceeds the run's best by this
                                        // beyond what its voltage distance explains; 0 = off
  double step = 1.0;                    // V: initial step of local algorithms
  double xtol = 1e-3;                   // V: absolute tolerance on every voltage (> 0)
  bool unwrap = true;                   // restarts start from the same rotation with |Gamma| <= pi per stage
  std::string box = "limits";           // search box: limits = +-v_limit; principal = around |Gamma| <= pi
  std::string validate() const {
    if (nlopt_algorithm_from_string(algorithm.c_str()) < 0)
      return "algorithm '" + algorithm + "' is not known to the linked NLopt library";
    return {};
  }
};

constexpr double kWorstChord = 2.0;

class NloptStrategy final : public Strategy {
 public:
  NloptStrategy(const NloptOptions& o, const TrialContext& ctx)
      : opt_(o), algorithm_(nlopt_algorithm_from_string(o.algorithm.c_str())), rng_(ctx.rng) {}

  void run(Port& port) override {
    port_ = &port;
    current_ = port.initial_voltages();
    // Only the driven stages' voltages are optimized; the others hold.
    const int n = 2 * std::min(port.driven_stages(), current_.stages());
    dims_ = n;
    const Device& dev = port.calibrated_device();
    limit_ = dev.v_limit();
    if (n <= 0 || n > 2 * kMaxStages || dev.stages() < 1 || algorithm_ < 0) {
      hold_to_end();
      return;
    }
    set_lipschitz(dev, n);
    std::unique_ptr<nlopt_opt_s, void (*)(nlopt_opt)> handle(nlopt_create(algorithm_, static_cast<unsigned>(n)),
                                                             &nlopt_destroy);
    if (!handle) throw std::bad_alloc();
    h_ = handle.get();
    set_bounds(dev, n);
    nlopt_set_lower_bounds(h_, lower_.data());
    nlopt_set_upper_bounds(h_, upper_.data());
    nlopt_set_min_objective(h_, &NloptStrategy::objective, this);
    nlopt_set_maxeval(h_, static_cast<int>(std::min<std::int64_t>(opt_.budget, std::numeric_limits<int>::max())));
    nlopt_set_xtol_abs1(h_, opt_.xtol);

    std::array<double, 2 * kMaxStages> start{};
    for (int i = 0; i < n; ++i) start[idx(i)] = clamp(i, current_[i], 0.0);
    double step = opt_.step;
    while (!port.done()) {
      optimize_once(start, step);
      restart_from(dev, n, start, step);
    }
    h_ = nullptr;
  }

 private:
  // The objective's Lipschitz constant per stage (rad per V of chord), from the
  // calibrated parameters: it scales the next run's initial step to the error.
  void set_lipschitz(const Device& dev, int n) {
    lipschitz_max_ = 0.0;
    for (int k = 0; k < n / 2; ++k) {
      const StageParams& p = dev.stage(std::min(k, dev.stages() - 1));
      const double l =
          std::sqrt(2.0) * std::numbers::pi * std::max(1.0 / std::abs(p.v_pi), 1.0 / (2.0 * std::abs(p.v0)));
      lipschitz_[idx(k)] = std::isfinite(l) ? l : std::numeric_limits<double>::infinity();
      lipschitz_max_ = std::max(lipschitz_max_, lipschitz_[idx(k)]);
    }
  }

  // +-v_limit on every electrode; with box: principal, each stage's box around its
  // biases that holds every retardation up to pi (10% margin).
  void set_bounds(const Device& dev, int n) {
    for (int i = 0; i < n; ++i) {
      lower_[idx(i)] = -limit_;
      upper_[idx(i)] = limit_;
    }
    if (opt_.box != "principal") return;
    for (int k = 0; k < std::min(n / 2, dev.stages()); ++k) {
      const StageParams& p = dev.stage(k);
      const double half = 1.1 * 0.5 * std::hypot(2.0 * p.v0, p.v_pi);
      const double bias[2] = {p.va_bias, p.vc_bias};
      for (int j = 0; j < 2; ++j) {
        const std::size_t i = idx(2 * k + j);
        const double lo = std::max(-limit_, bias[j] - half), hi = std::min(limit_, bias[j] + half);
        if (std::isfinite(lo) && std::isfinite(hi) && lo < hi) lower_[i] = lo, upper_[i] = hi;
      }
    }
  }

  // One optimizer run from `start` with initial step `step`.
  void optimize_once(const std::array<double, 2 * kMaxStages>& start, double step) {
    run_evals_ = 0;
    stop_ = Stop::none;
    run_best_chord_ = std::numeric_limits<double>::infinity();
    run_start_ = start;
    run_best_ = start;
    x_ = start;
    // No step beyond the box: COBYLA given a step of 1e308 loops without evaluating.
    std::array<double, 2 * kMaxStages> steps{};
    for (std::size_t i = 0; i < steps.size(); ++i) steps[i] = std::min(step, 0.5 * (upper_[i] - lower_[i]));
    nlopt_set_initial_step(h_, steps.data());
    nlopt_srand(rng_.next_u32());
    double f = kWorstChord;
    nlopt_optimize(h_, x_.data(), &f);  // every result code (success, maxeval, forced stop,
                                        // roundoff-limited, failure) just ends the run
    if (pending_) std::rethrow_exception(pending_);
    if (run_evals_ == 0 && !port_->done()) {
      // NLopt returned without evaluating anything: spend the period holding, so
      // the loop always advances.
      observe(port_->measure(current_, Phase::hold), current_);
    }
  }

  // The next run's start (the best point, unwrapped) and initial step (from the error).
  void restart_from(const Device& dev, int n, std::array<double, 2 * kMaxStages>& start, double& step) const {
    if (std::isfinite(run_best_chord_)) {
      start = run_best_;
    } else {
      for (int i = 0; i < n; ++i) start[idx(i)] = clamp(i, current_[i], 0.0);
    }
    if (opt_.unwrap) unwrap(dev, n, start);
    double c = stop_ == Stop::error_rise ? trigger_chord_ : run_best_chord_;
    if (stop_ == Stop::target_change || !std::isfinite(c)) c = kWorstChord;
    step = std::clamp(2.0 * c / lipschitz_max_, opt_.step / 100.0, opt_.step);
    if (!std::isfinite(step)) step = opt_.step;
  }

  enum class Stop : std::uint8_t { none, ended, error_rise, target_change };

  static std::size_t idx(int i) { return static_cast<std::size_t>(i); }

  // Voltage i clamped to the bounds; a non-finite x becomes `fallback`.
  double clamp(int i, double x, double fallback) const {
    if (!std::isfinite(x)) x = fallback;
    return std::clamp(x, lower_[idx(i)], upper_[idx(i)]);
  }

  // Maps every driven stage's voltages to those of the same rotation on the
  // calibrated device with retardation |Gamma| <= pi (Device::shortest_equivalent),
  // inside the bounds.
  void unwrap(const Device& dev, int n, std::array<double, 2 * kMaxStages>& x) const {
    Voltages v = Voltages::zeros(n / 2);
    for (int i = 0; i < n; ++i) v[i] = x[idx(i)];
    for (int k = 0; k < std::min(n / 2, dev.stages()); ++k) {
      dev.shortest_equivalent(k, v);
      for (int i = 2 * k; i < 2 * k + 2; ++i) x[idx(i)] = clamp(i, v[i], x[idx(i)]);
    }
  }

  void hold_to_end() {
    while (!port_->done()) port_->measure(current_, Phase::hold);
  }

  static double objective(unsigned n, const double* x, double*, void* data) {
    return static_cast<NloptStrategy*>(data)->evaluate(static_cast<int>(n), x);
  }

  double evaluate(int n, const double* x) {
    if (stop_ != Stop::none || port_->done()) {
      if (stop_ == Stop::none) stop_ = Stop::ended;
      nlopt_force_stop(h_);
      return kWorstChord;
    }
    Voltages v = current_;
    for (int i = 0; i < n; ++i) v[i] = clamp(i, x[i], run_start_[idx(i)]);
    try {
      const Reading& r = port_->measure(v, Phase::probe);
      ++run_evals_;
      ++trial_evals_;
      const double c = observe(r, v);
      if (stop_ == Stop::none && ((opt_.restart_every > 0 && trial_evals_ % opt_.restart_every == 0) || port_->done()))
        stop_ = Stop::ended;
      if (stop_ != Stop::none) nlopt_force_stop(h_);
      return c;
    } catch (...) {
      pending_ = std::current_exception();
      stop_ = Stop::ended;
      nlopt_force_stop(h_);
      return kWorstChord;
    }
  }

  // The largest chord change a move from the run's best point to v can cause.
  double explained(const Voltages& v) const {
    double sum = 0.0;
    for (int k = 0; k < dims_ / 2; ++k)
      sum +=
          lipschitz_[idx(k)] * std::hypot(v[2 * k] - run_best_[idx(2 * k)], v[2 * k + 1] - run_best_[idx(2 * k + 1)]);
    return sum;
  }

  // Books a reading taken with voltages v; returns its measured chord (2.0 when missing).
  double observe(const Reading& r, const Voltages& v) {
    current_ = v;
    Stokes s;
    const bool valid = normalize_sop(r.sop, r.target, s) && all_finite(r.target);
    double c = valid ? chord_error(s, r.target) : kWorstChord;
    if (!std::isfinite(c)) c = kWorstChord;
    if (!has_target_) {
      target_ = r.target;
      has_target_ = true;
    } else if (r.target != target_) {
      target_ = r.target;  // the landscape changed: the run restarts
      stop_ = Stop::target_change;
      return c;
    }
    if (!valid) return c;
    if (c < run_best_chord_) {
      run_best_chord_ = c;
      for (int i = 0; i < dims_; ++i) run_best_[idx(i)] = v[i];
    } else if (opt_.restart_above > 0 && stop_ == Stop::none &&
               c > run_best_chord_ + explained(v) + opt_.restart_above) {
      stop_ = Stop::error_rise;
      trigger_chord_ = c;
    }
    return c;
  }

  NloptOptions opt_;
  nlopt_algorithm algorithm_;
  int dims_ = 0;  // the optimized voltages, 2 per driven stage
  RandomStream rng_;

  // Per trial.
  Port* port_ = nullptr;
  nlopt_opt h_ = nullptr;
  double limit_ = 70.0;
  std::array<double, 2 * kMaxStages> lower_{}, upper_{};  // V, the search box
  std::array<double, kMaxStages> lipschitz_{};            // rad/V per stage, from the calibrated device
  double lipschitz_max_ = 0.0;
  Voltages current_;  // the voltages of the last measurement
  Stokes target_{1.0, 0.0, 0.0};
  bool has_target_ = false;
  std::int64_t trial_evals_ = 0;
  std::exception_ptr pending_;

  // Per run.
  std::array<double, 2 * kMaxStages> x_{}, run_start_{}, run_best_{};
  double run_best_chord_ = std::numeric_limits<double>::infinity();
  double trigger_chord_ = kWorstChord;
  std::int64_t run_evals_ = 0;
  Stop stop_ = Stop::none;
};

}  // namespace

void register_nlopt(Registry& r) {
  Schema<NloptOptions> s;
  s.choice("algorithm", &NloptOptions::algorithm, algorithm_names(),
           "NLopt derivative-free algorithm: LN_* local trackers, GN_* global acquisition over the voltage box")
      .integer("budget", &NloptOptions::budget, "evaluations",
               "evaluations (one period each) per optimizer run before it restarts", between(1, 1e9))
      .integer("restart_every", &NloptOptions::restart_every, "evaluations",
               "also restart at every K-th evaluation of the trial (a fixed schedule); 0 = only the budget",
               between(0, 1e12))
      .number("restart_above", &NloptOptions::restart_above, "1",
              "restart when a measured chord exceeds the current run's best chord by this much more than "
              "its voltage distance from the best point can explain (Lipschitz bound); 0 = off",
              between(0, 2))
      .number("step", &NloptOptions::step, "V",
              "initial step of the local algorithms for the first run and after a target change; other "
              "restarts use 2 chord / L (L the calibrated device's rad/V), clamped to [step/100, step]; "
              "never more than half the search box",
              positive_volts())
      .number("xtol", &NloptOptions::xtol, "V",
              "absolute tolerance on every voltage that ends a run (> 0; without one, trust-region "
              "algorithms may shrink their radius into subnormal numbers before they stop)",
              positive_volts())
      .choice("box", &NloptOptions::box, {"limits", "principal"},
              "search box: limits = every voltage in +-v_limit; principal = per stage the bounding box of "
              "|Gamma| <= pi (every rotation a stage can make) widened by 10%, within +-v_limit")
      .flag("unwrap", &NloptOptions::unwrap,
            "restart points move to the voltages of the same rotation (calibrated device) with "
            "retardation <= pi per stage, away from the flat full-wave circles |Gamma| = 2 pi m");
  r.strategies.add(make_plugin<Strategy>(
      "nlopt",
      "an NLopt derivative-free algorithm; every evaluation is one probe period; restarts from the best "
      "point on budget, schedule, error rise and target change",
      s, [](const NloptOptions& o, const TrialContext& ctx) { return std::make_unique<NloptStrategy>(o, ctx); }));
}

}  // namespace poltrack
