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

namespace {

// The pipeline's three stages: keys in order, trials in parallel, results to the sink
// one at a time. The first failure, a trial's or the sink's, stops it and is kept.
class TrialPipeline {
 public:
  TrialPipeline(const ExperimentConfig& cfg, const KeySource& next, const std::function<bool(const TrialKey&)>& trace,
                const std::function<void(TrialResult&&)>& sink)
      : cfg_(cfg), next_(next), trace_(trace), sink_(sink) {}

  TrialKey next_key(tbb::flow_control& fc) {
    TrialKey k;
    if (failing_.load() || stop_signal() != 0 || !next_(k, failing_)) fc.stop();
    return k;
  }

  std::optional<TrialResult> run(const TrialKey& k) {
    if (failing_.load()) return std::nullopt;
    try {
      return run_trial(cfg_, k, trace_(k));
    } catch (const Interrupted&) {
      return std::nullopt;  // the run ends after those in flight
    } catch (...) {
      fail();
      return std::nullopt;
    }
  }

  void deliver(std::optional<TrialResult> r) {
    if (!r || failing_.load()) return;
    try {
      sink_(std::move(*r));
    } catch (...) {
      fail();
    }
  }

  void rethrow_failure() const {
    if (first_error_) std::rethrow_exception(first_error_);
  }

 private:
  // Written once, by the thread that set `failing_`.
  void fail() {
    if (!failing_.exchange(true)) first_error_ = std::current_exception();
  }

  const ExperimentConfig& cfg_;
  const KeySource& next_;
  const std::function<bool(const TrialKey&)>& trace_;
  const std::function<void(TrialResult&&)>& sink_;
  std::atomic<bool> failing_{false};
  std::exception_ptr first_error_;
};

}  // namespace

void run_trials(const ExperimentConfig& cfg, const KeySource& next, int threads,
                const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink) {
  const int n = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::task_arena arena(n);
  TrialPipeline pipeline(cfg, next, trace, sink);
  arena.execute([&] {
    tbb::parallel_pipeline(
        trials_in_flight(n),
        tbb::make_filter<void, TrialKey>(tbb::filter_mode::serial_in_order,
                                         [&](tbb::flow_control& fc) { return pipeline.next_key(fc); }) &
            tbb::make_filter<TrialKey, std::optional<TrialResult>>(tbb::filter_mode::parallel,
                                                                   [&](const TrialKey& k) { return pipeline.run(k); }) &
            tbb::make_filter<std::optional<TrialResult>, void>(
                tbb::filter_mode::serial_out_of_order,
                [&](std::optional<TrialResult> r) { pipeline.deliver(std::move(r)); }));
  });
  pipeline.rethrow_failure();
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

namespace {

// Where a sweep point stands: the trials planned so far, the trials it wants now, and
// whether it is done (no stopping rule, or its rule satisfied or capped).
struct PointProgress {
  std::int64_t have = 0, want = 0;
  bool settled = false;
};

// One run: batches of trials until every point is settled. A batch is what the points
// want beyond what they have, less what the store holds already; the stopping rule
// then raises what a point wants, or settles it.
class ExperimentRun {
 public:
  ExperimentRun(const ExperimentConfig& cfg, ResultStore& store, const fs::path& dir, const EngineOptions& opt,
                Executor& executor, std::ostream& progress_out)
      : cfg_(cfg),
        store_(store),
        dir_(dir),
        opt_(opt),
        executor_(executor),
        bar_(progress_out, opt.progress),
        points_(cfg.points.size(), PointProgress{0, cfg.trials, false}) {
    if (cfg.stop.enabled) report_.stop.resize(cfg.points.size());
  }

  RunReport run() {
    const auto t0 = std::chrono::steady_clock::now();
    do run_batch(plan_batch());
    while (advance());
    bar_.finish();
    for (const PointProgress& p : points_) report_.trials.push_back(p.want);
    report_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report_;
  }

 private:
  bool trace_missing(const TrialKey& k) const { return traced(cfg_, k) && !fs::exists(dir_ / trace_path(cfg_, k)); }

  // The keys of the trials the unsettled points want and the store does not hold.
  std::vector<TrialKey> plan_batch() {
    std::vector<TrialKey> keys;
    std::int64_t reused = 0;
    for (std::int32_t p = 0; p < cfg_.point_count(); ++p) {
      PointProgress& at = progress(p);
      if (at.settled) continue;
      for_each_trial(cfg_, p, at.have, at.want, opt_.shard, [&](const TrialKey& k) {
        ++planned_;
        if (!store_.has(k) || trace_missing(k))
          keys.push_back(k);
        else
          ++reused;
      });
      at.have = at.want;
    }
    report_.reused += reused;
    bar_.total(planned_);
    bar_.add(reused);
    return keys;
  }

  void run_batch(const std::vector<TrialKey>& keys) {
    pending_.reserve(opt_.commit_batch);
    last_commit_ = std::chrono::steady_clock::now();
    try {
      executor_.run(
          cfg_, keys, [this](const TrialKey& k) { return trace_missing(k); },
          [this](TrialResult&& r) { take(std::move(r)); });
    } catch (const Interrupted&) {  // an executor that says so itself (MPI): the message is below
    }
    store_.commit(pending_);
    pending_.clear();
    // After the trials in flight: what finished is in the store, and a rerun resumes.
    throw_if_stopped(fmt::format("{} holds {} finished trials; the same command resumes the run",
                                 ResultStore::file_in(dir_).string(), store_.size()));
  }

  // A finished trial: its trace written at once, its result committed in batches.
  void take(TrialResult&& r) {
    if (!r.trace.empty()) {
      const auto& pt = cfg_.point(r.key.point);
      const bool oracle = r.oracle_used || pt.strategy(r.key.strategy).built.oracle;
      AtomicFile file(dir_ / trace_path(cfg_, r.key));
      write_trace_csv(file.out(), r.trace, pt.clock.period_s, oracle);
      file.commit();
      r.trace.clear();
      r.trace.shrink_to_fit();
    }
    if (!store_.has(r.key)) pending_.push_back(std::move(r));
    ++report_.computed;
    bar_.add(1);
    const auto now = std::chrono::steady_clock::now();
    if (pending_.size() >= opt_.commit_batch ||
        std::chrono::duration<double>(now - last_commit_).count() >= opt_.commit_interval_s) {
      store_.commit(pending_);
      pending_.clear();
      last_commit_ = now;
    }
  }

  // The stopping rule at each unsettled point; whether any wants more trials.
  bool advance() {
    bool more = false;
    for (std::int32_t p = 0; p < cfg_.point_count(); ++p) {
      PointProgress& at = progress(p);
      if (at.settled) continue;
      if (!cfg_.stop.enabled) {
        at.settled = true;
        continue;
      }
      const StopOutcome o = stop_outcome(cfg_, store_, p, at.want);
      report_.stop[static_cast<std::size_t>(p)] = o;
      if (needs_more(cfg_, o, at.want)) {
        at.want = std::min(cfg_.stop.max_trials, at.want + cfg_.stop.batch);
        more = true;
      } else {
        at.settled = true;
      }
    }
    return more;
  }

  PointProgress& progress(std::int32_t p) { return points_[static_cast<std::size_t>(p)]; }

  const ExperimentConfig& cfg_;
  ResultStore& store_;
  const fs::path& dir_;
  const EngineOptions& opt_;
  Executor& executor_;
  ProgressBar bar_;
  std::vector<PointProgress> points_;
  RunReport report_;
  std::int64_t planned_ = 0;
  std::vector<TrialResult> pending_;
  std::chrono::steady_clock::time_point last_commit_;
};

}  // namespace

RunReport run_experiment(const ExperimentConfig& cfg, ResultStore& store, const fs::path& dir, const EngineOptions& opt,
                         Executor& executor, std::ostream& progress_out) {
  return ExperimentRun(cfg, store, dir, opt, executor, progress_out).run();
}

}  // namespace poltrack
