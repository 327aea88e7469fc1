#include "framework/engine/montecarlo.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "framework/core/stop_signal.hpp"
#include "framework/engine/atomic_file.hpp"
#include "framework/engine/progress.hpp"
#include "framework/engine/traces.hpp"
#include "framework/stats/stats.hpp"

namespace poltrack {
namespace fs = std::filesystem;

void run_trials(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys, int threads,
                const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink) {
  if (keys.empty()) return;
  std::size_t i = 0;
  run_trials(
      cfg,
      [&](TrialKey& k, const std::atomic<bool>&) {
        if (i == keys.size()) return false;
        k = keys[i++];
        return true;
      },
      threads, trace, sink);
}

void run_trials(const ExperimentConfig& cfg, const KeySource& next, int threads,
                const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink) {
  const int n = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::task_arena arena(n);
  const std::size_t tokens = trials_in_flight(n);
  std::atomic<bool> failing{false};
  // Written once, by the thread that set `failing` (a trial's or the sink's failure).
  std::exception_ptr first_error;
  arena.execute([&] {
    tbb::parallel_pipeline(
        tokens, tbb::make_filter<void, TrialKey>(tbb::filter_mode::serial_in_order,
                                                 [&](tbb::flow_control& fc) -> TrialKey {
                                                   TrialKey k;
                                                   if (failing.load() || stop_signal() != 0 || !next(k, failing))
                                                     fc.stop();
                                                   return k;
                                                 }) &
                    tbb::make_filter<TrialKey, std::optional<TrialResult>>(
                        tbb::filter_mode::parallel,
                        [&](const TrialKey& k) -> std::optional<TrialResult> {
                          if (failing.load()) return std::nullopt;
                          try {
                            return run_trial(cfg, k, trace(k));
                          } catch (const Interrupted&) {
                            return std::nullopt;  // the run ends after those in flight
                          } catch (...) {
                            if (!failing.exchange(true)) first_error = std::current_exception();
                            return std::nullopt;
                          }
                        }) &
                    tbb::make_filter<std::optional<TrialResult>, void>(tbb::filter_mode::serial_out_of_order,
                                                                       [&](std::optional<TrialResult> r) {
                                                                         if (!r || failing.load()) return;
                                                                         try {
                                                                           sink(std::move(*r));
                                                                         } catch (...) {
                                                                           if (!failing.exchange(true))
                                                                             first_error = std::current_exception();
                                                                         }
                                                                       }));
  });
  if (first_error) std::rethrow_exception(first_error);
}

namespace {

// The stopping rule at a point with n trials: the widest half-width and whose it is
// (NaN — too few defined values — counts as wider than any). Capped once n reaches
// max_trials with that half-width above the target.
StopOutcome stop_outcome(const ExperimentConfig& cfg, const ResultStore& store, std::int32_t point, std::int64_t n) {
  const Metric metric = cfg.metrics.find(cfg.stop.metric).value_or(Metric::chord_mean);  // checked when loaded
  StopOutcome out;
  double widest = -1.0;  // NaN ranks as +inf
  std::int32_t s = 0;
  for (const auto& values : store.metric(point, metric, n)) {
    RunningMoments mom;
    for (double v : values) mom.add(v);
    const double h = mom.ci_half_width(0.95);
    const double rank = std::isnan(h) ? std::numeric_limits<double>::infinity() : h;
    if (rank > widest) {
      widest = rank;
      out.widest_half_width = h;
      out.limiting_strategy = s;
    }
    ++s;
  }
  out.capped = n >= cfg.stop.max_trials && !(out.widest_half_width <= cfg.stop.half_width);
  return out;
}

bool needs_more(const ExperimentConfig& cfg, const StopOutcome& o, std::int64_t n) {
  return cfg.stop.enabled && n < cfg.stop.max_trials && !(o.widest_half_width <= cfg.stop.half_width);
}

}  // namespace

RunReport run_experiment(const ExperimentConfig& cfg, ResultStore& store, const fs::path& dir, const EngineOptions& opt,
                         std::ostream& progress_out) {
  ThreadExecutor threads(opt.threads);
  return run_experiment(cfg, store, dir, opt, threads, progress_out);
}

RunReport run_experiment(const ExperimentConfig& cfg, ResultStore& store, const fs::path& dir, const EngineOptions& opt,
                         Executor& executor, std::ostream& progress_out) {
  const auto t0 = std::chrono::steady_clock::now();
  RunReport report;
  const auto npoints = static_cast<std::int32_t>(cfg.points.size());
  std::vector<std::int64_t> have(cfg.points.size(), 0), want(cfg.points.size(), cfg.trials);
  std::vector<char> settled(cfg.points.size(), 0);
  ProgressBar bar(progress_out, opt.progress);
  if (cfg.stop.enabled) report.stop.resize(cfg.points.size());

  auto trace_missing = [&](const TrialKey& k) { return traced(cfg, k) && !fs::exists(dir / trace_path(cfg, k)); };
  std::int64_t planned = 0;
  for (;;) {
    std::vector<TrialKey> keys;
    std::int64_t reused = 0;
    for (std::int32_t p = 0; p < npoints; ++p) {
      if (settled[static_cast<std::size_t>(p)]) continue;
      for_each_trial(cfg, p, have[static_cast<std::size_t>(p)], want[static_cast<std::size_t>(p)], opt.shard,
                     [&](const TrialKey& k) {
                       ++planned;
                       if (!store.has(k) || trace_missing(k))
                         keys.push_back(k);
                       else
                         ++reused;
                     });
      have[static_cast<std::size_t>(p)] = want[static_cast<std::size_t>(p)];
    }
    report.reused += reused;
    bar.total(planned);
    bar.add(reused);

    std::vector<TrialResult> pending;
    pending.reserve(opt.commit_batch);
    auto last_commit = std::chrono::steady_clock::now();
    try {
      executor.run(cfg, keys, trace_missing, [&](TrialResult&& r) {
        if (!r.trace.empty()) {
          const auto& pt = cfg.point(r.key.point);
          const bool oracle = r.oracle_used || pt.strategies[static_cast<std::size_t>(r.key.strategy)].built.oracle;
          AtomicFile file(dir / trace_path(cfg, r.key));
          write_trace_csv(file.out(), r.trace, pt.clock.period_s, oracle);
          file.commit();
          r.trace.clear();
          r.trace.shrink_to_fit();
        }
        if (!store.has(r.key)) pending.push_back(std::move(r));
        ++report.computed;
        bar.add(1);
        const auto now = std::chrono::steady_clock::now();
        if (pending.size() >= opt.commit_batch ||
            std::chrono::duration<double>(now - last_commit).count() >= opt.commit_interval_s) {
          store.commit(pending);
          pending.clear();
          last_commit = now;
        }
      });
    } catch (const Interrupted&) {  // an executor that says so itself (MPI): the message is below
    }
    store.commit(pending);
    // After the trials in flight: what finished is in the store, and a rerun resumes.
    throw_if_stopped(fmt::format("{} holds {} finished trials; the same command resumes the run",
                                 ResultStore::file_in(dir).string(), store.size()));

    bool more = false;
    for (std::int32_t p = 0; p < npoints; ++p) {
      auto& s = settled[static_cast<std::size_t>(p)];
      if (s) continue;
      if (!cfg.stop.enabled) {
        s = true;
        continue;
      }
      const StopOutcome o = stop_outcome(cfg, store, p, want[static_cast<std::size_t>(p)]);
      report.stop[static_cast<std::size_t>(p)] = o;
      if (needs_more(cfg, o, want[static_cast<std::size_t>(p)])) {
        want[static_cast<std::size_t>(p)] =
            std::min(cfg.stop.max_trials, want[static_cast<std::size_t>(p)] + cfg.stop.batch);
        more = true;
      } else {
        s = true;
      }
    }
    if (!more) break;
  }
  bar.finish();
  report.trials = want;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace poltrack
