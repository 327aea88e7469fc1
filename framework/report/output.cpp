#include "framework/report/output.hpp"
#include "framework/format/columns.hpp"
#include "framework/format/manifest.hpp"

#include "framework/core/stop_signal.hpp"
#include "framework/engine/executor.hpp"
#include "framework/engine/revision.hpp"
#include "framework/format/results_layout.hpp"
#include "framework/stats/ert.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>
#include <oneapi/tbb/version.h>
#include <sqlite3.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <boost/version.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <thread>

namespace poltrack {
namespace fs = std::filesystem;

namespace {

std::string num(double x) { return fmt::format("{}", x); }

std::size_t max_stages(const ExperimentConfig& cfg) {
  std::size_t n = 0;
  for (const auto& p : cfg.points) n = std::max(n, p.scenario.device.stages.size());
  return n;
}

// "variant,point,<axis...>" values for a strategy at a point.
std::string key_columns(const ExperimentConfig& cfg, std::int32_t point, std::int32_t strategy) {
  const SweepPoint& pt = cfg.point(point);
  const StrategySpec& st = pt.strategy(strategy);
  std::string out = fmt::format("{},{}", pt.variant, point);
  for (const auto& name : cfg.axis_names) {
    std::string v;
    for (const auto& a : pt.axes)
      if (a.axis == name) v = a.value;
    for (const auto& a : st.axes)
      if (a.axis == name) v = a.value;
    out += "," + v;
  }
  return out;
}

std::string key_header(const ExperimentConfig& cfg) {
  return columns::join(columns::kPointKeys) + columns::join(cfg.axis_names, true);
}

}  // namespace

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

// The runtime distribution of recovery after target changes (an ECDF): per point,
// strategy and threshold, the changes recovered within <= n periods. The first row
// is at n = 0; further rows only where the count grows. Exact (RecoveryHistogram
// bin edges are integers); a strategy with no target changes gets one row with
// empty n and zero counts. These are the rows of one histogram after the key columns `head`.
void write_ecdf(std::ostream& out, const std::string& head, const std::string& threshold, const RecoveryHistogram& h) {
  const std::int64_t events = h.events();
  if (events == 0) {
    out << head << fmt::format(",{},,0,0\n", threshold);
    return;
  }
  std::int64_t recovered = h.counts()[0];
  out << head << fmt::format(",{},0,{},{}\n", threshold, recovered, events);
  for (int b = 1; b < RecoveryHistogram::kTimed; ++b) {
    const std::int64_t c = h.counts()[static_cast<std::size_t>(b)];
    if (c == 0) continue;
    recovered += c;
    out << head << fmt::format(",{},{},{},{}\n", threshold, RecoveryHistogram::last_of(b), recovered, events);
  }
}

// "<keys>,label,name,oracle" of a strategy at a point; a strategy is an oracle if it
// says so or any of its trials read the truth.
std::string strategy_head(const ExperimentConfig& cfg, std::int32_t p, std::int32_t s,
                          const std::vector<PointSummary>& summaries) {
  const StrategySpec& st = cfg.strategy(p, s);
  bool oracle = st.built.oracle;
  for (const SummaryRow& r : summaries[static_cast<std::size_t>(p)].rows)
    oracle = oracle || (r.strategy == s && r.oracle);
  return key_columns(cfg, p, s) + fmt::format(",{},{},{}", st.label, st.name, oracle ? 1 : 0);
}

void write_recovery(std::ostream& out, const ExperimentConfig& cfg, const ResultStore& store, const std::string& keys,
                    const std::vector<PointSummary>& summaries, RecoveryEvent event) {
  out << keys << columns::join(columns::kStrategy, true) << columns::join(columns::kRecovery, true) << '\n';
  for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg.points.size()); ++p)
    for (std::int32_t s = 0; s < cfg.strategy_count(p); ++s) {
      const std::string head = strategy_head(cfg, p, s, summaries);
      for (int i = 0; i < 2; ++i)
        write_ecdf(out, head, fmt::format("{}", cfg.recovery.chord[static_cast<std::size_t>(i)]),
                   store.recovery(p, s, i, event));
    }
}

// The events, recoveries and periods spent of ert.csv's rows: after target changes
// and after transients, to each recovery threshold.
struct ErtKind {
  const char* name;
  Metric events, never[2], spent[2];
};
constexpr ErtKind kErtKinds[] = {
    {"target_change",
     Metric::target_changes,
     {Metric::recover1_never, Metric::recover2_never},
     {Metric::recover1_spent, Metric::recover2_spent}},
    {"transient",
     Metric::transients,
     {Metric::transient1_never, Metric::transient2_never},
     {Metric::transient1_spent, Metric::transient2_spent}},
};

// ert.csv's rows a strategy has: a kind and a threshold each.
constexpr std::size_t kErtRowsPerStrategy = std::size(kErtKinds) * 2;

// The metrics ert.csv reads, in the order ErtRows takes them: per kind, its events,
// then per threshold the events never recovered and the periods spent.
constexpr std::size_t kErtValuesPerKind = 1 + 2 * 2;
std::vector<Metric> ert_metrics() {
  std::vector<Metric> out;
  for (const ErtKind& k : kErtKinds) {
    out.push_back(k.events);
    for (std::size_t i = 0; i < 2; ++i) {
      out.push_back(k.never[i]);
      out.push_back(k.spent[i]);
    }
  }
  return out;
}

// One row's runs from its kind's values as ert_metrics() orders them.
RecoveryRuns ert_runs(const double* kind, std::size_t threshold) {
  const double events = kind[0], never = kind[1 + 2 * threshold], spent = kind[2 + 2 * threshold];
  return {events, events - never, spent};
}

// A point's ERT samples in ert.csv's row order (strategy, event, threshold), read from
// the store's columns of ert_metrics() trial by trial.
class ErtRows {
 public:
  ErtRows(const ResultStore& store, std::int32_t point, std::size_t strategies)
      : samples_(strategies * kErtRowsPerStrategy) {
    read(store, point, &ErtSample::add);
    // Rows beyond the bootstrap's size take their delta interval from a second pass.
    if (std::any_of(samples_.begin(), samples_.end(), [](const ErtSample& e) { return e.needs_residuals(); }))
      read(store, point, &ErtSample::add_residual);
  }
  const std::vector<ErtSample>& samples() const { return samples_; }

 private:
  void read(const ResultStore& store, std::int32_t point, void (ErtSample::*take)(const RecoveryRuns&)) {
    store.for_each_metrics(point, ert_metrics(), [&](const TrialKey& key, const double* v) {
      ErtSample* row = &samples_[static_cast<std::size_t>(key.strategy) * kErtRowsPerStrategy];
      for (std::size_t k = 0; k < std::size(kErtKinds); ++k, v += kErtValuesPerKind)
        for (std::size_t i = 0; i < 2; ++i) ((row++)->*take)(ert_runs(v, i));
    });
  }

  std::vector<ErtSample> samples_;
};

// The ERT of every row of point p (stats/ert.hpp). The resampled trial indices are
// the same for every strategy of a point (paired): one draw of them serves every row.
std::vector<ExpectedRunningTime> point_erts(const ExperimentConfig& cfg, std::int32_t p, const ErtRows& rows) {
  return expected_running_times(
      rows.samples(), RandomStream(StreamKey{cfg.seed, static_cast<std::uint32_t>(p), 0, Purpose::bootstrap}));
}

// ert.csv's rows of point p: COCO's expected running time to each recovery threshold,
// after target changes and after transients, with its bootstrap interval.
void write_ert(std::ostream& out, const ExperimentConfig& cfg, std::int32_t p,
               const std::vector<ExpectedRunningTime>& erts, const std::vector<PointSummary>& summaries) {
  const auto strategies = cfg.strategy_count(p);
  std::size_t row = 0;
  for (std::int32_t s = 0; s < strategies; ++s) {
    const std::string head = strategy_head(cfg, p, s, summaries);
    for (const ErtKind& k : kErtKinds)
      for (std::size_t i = 0; i < 2; ++i) {
        const ExpectedRunningTime& e = erts[row++];
        out << head
            << fmt::format(",{},{},{},{},{},{},{},{}\n", k.name, cfg.recovery.chord[i], e.events, e.recovered, e.spent,
                           num(e.ert), num(e.ci95_lo), num(e.ci95_hi));
      }
  }
}

// "model name" of /proc/cpuinfo (Linux), or "unknown".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown";
}

// The libraries the program was built with, and their versions.
std::map<std::string, std::string> library_versions() {
  return {{"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
          {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                        NLOHMANN_JSON_VERSION_PATCH)},
          {"cli11", CLI11_VERSION},
          {"boost", fmt::format("{}.{}.{}", BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000, BOOST_VERSION % 100)},
          {"onetbb", fmt::format("{}.{}", TBB_VERSION_MAJOR, TBB_VERSION_MINOR)},
          {"sqlite", sqlite3_libversion()},
          {"yaml-cpp", POLTRACK_YAML_CPP_VERSION},
          {"random123", "Philox4x32-10"}};
}

ManifestShard manifest_shard(const Shard& s) { return {s.index, s.count}; }

void describe_run(Manifest& m, const ExperimentConfig& cfg, const RunInfo& info, const RunReport& report) {
  m.experiment = cfg.experiment;
  m.config_file = cfg.file;
  m.config_hash = cfg.hash;
  m.config_identity = cfg.identity;
  m.config = cfg.normalized;
  m.seed = cfg.seed;
  m.git_revision = git_revision();
  m.command_line = info.command_line;
  m.host = host_name();
  m.start_utc = info.start_utc;
  m.end_utc = info.end_utc;
  m.wall_seconds = info.wall_seconds;
  m.threads = info.threads;
  m.shard = manifest_shard(info.shard);
  m.execution = {info.execution.kind, info.execution.processes, info.execution.threads, info.execution.hosts};
  for (const auto& [folder, shard] : info.merged_from) m.merged_from.push_back({folder, manifest_shard(shard)});
  m.trials_run = report.computed;
  m.trials_reused = report.reused;
  m.warnings = cfg.warnings;
  m.compiler = compiler_name();
  m.cpu = {cpu_model(), std::thread::hardware_concurrency()};
  m.libraries = library_versions();
}

ManifestStrategy manifest_strategy(const ExperimentConfig& cfg, const SummaryRow& r) {
  const SweepPoint& pt = cfg.point(r.point);
  const StrategySpec& s = cfg.strategy(r.point, r.strategy);
  ManifestStrategy out{r.point, pt.variant, s.label, s.name, r.oracle, r.trials, r.periods_per_s(cfg), s.base, {}};
  for (const AxisValue& a : s.axes) out.sweep.push_back({a.axis, a.value, a.param});
  return out;
}

std::vector<ManifestStop> stop_outcomes(const ExperimentConfig& cfg, const RunReport& report) {
  std::vector<ManifestStop> stop;
  for (std::size_t p = 0; p < report.stop.size(); ++p) {
    const StopOutcome& o = report.stop[p];
    const auto point = static_cast<std::int32_t>(p);
    stop.push_back({point, cfg.point(point).variant, report.trials.empty() ? cfg.trials : report.trials[p],
                    o.capped ? "capped" : "converged", cfg.stop.metric, cfg.stop.half_width,
                    std::isnan(o.widest_half_width) ? std::nullopt : std::optional<double>(o.widest_half_width),
                    cfg.strategy(point, o.limiting_strategy).label});
  }
  return stop;
}

void describe_outputs(Manifest& m, const ExperimentConfig& cfg, const RunReport& report, const ExportResult& ex) {
  for (const PointSummary& ps : ex.points)
    for (const SummaryRow& r : ps.rows) m.strategies.push_back(manifest_strategy(cfg, r));
  for (std::size_t k = 0; k < kMetricCount; ++k) {
    const MetricInfo& mi = cfg.metrics[static_cast<Metric>(k)];
    m.metrics[mi.name] = {mi.unit, mi.definition, ""};
  }
  for (const PropertyColumn& c : property_columns(cfg)) {
    const std::string role = c.column.substr(0, c.column.size() - c.info.name.size());
    m.properties[c.column] = {c.info.unit, c.info.definition,
                              c.info.censored_by.empty() ? "" : role + c.info.censored_by};
  }
  if (cfg.stop.enabled) m.stop = stop_outcomes(cfg, report);
  for (const auto& name : cfg.axis_names) {
    const auto it = cfg.axis_info.find(name);
    m.axis_units[name] = it == cfg.axis_info.end() ? "" : it->second.unit;
    m.axis_scales[name] = it == cfg.axis_info.end() ? "list" : it->second.scale;
  }
  m.files = ex.files;
}

void write_manifest(const fs::path& dir, const ExperimentConfig& cfg, const RunInfo& info, const RunReport& report,
                    const ExportResult& ex) {
  Manifest m;
  describe_run(m, cfg, info, report);
  describe_outputs(m, cfg, report, ex);
  // Paths and the command line may hold bytes that are not UTF-8: shown as U+FFFD.
  write_file_atomic(dir / layout::kManifest,
                    to_json(m).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace

namespace {

// The rows of trials.csv, summary.csv and comparison.csv, one function a row kind.
class CsvRows {
 public:
  explicit CsvRows(const ExperimentConfig& cfg)
      : cfg_(cfg), stages_(max_stages(cfg)), keys_(key_header(cfg)), properties_(property_columns(cfg)) {
    for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg.points.size()); ++p) {
      auto& keys = key_columns_.emplace_back();
      for (std::int32_t s = 0; s < cfg.strategy_count(p); ++s) keys.push_back(key_columns(cfg, p, s));
    }
  }

  const std::string& keys() const { return keys_; }

  std::string trials_header() const {
    std::string h = keys_ + columns::join(columns::kStrategy, true) + columns::join(columns::kTrial, true);
    for (std::size_t k = 1; k <= stages_; ++k)
      for (const auto& f : StageParams::fields()) h += "," + columns::estimate(f.name, k);
    for (std::size_t m = 0; m < kMetricCount; ++m) h += "," + cfg_.metrics[static_cast<Metric>(m)].name;
    for (const PropertyColumn& c : properties_) h += "," + c.column;
    return h + "\n";
  }

  std::string summary_header() const {
    std::string h = keys_ + columns::join(columns::kStrategy, true) + columns::join(columns::kSummary, true);
    for (std::size_t m = 0; m < kMetricCount; ++m) h += moments_header(cfg_.metrics[static_cast<Metric>(m)].name);
    for (std::string_view kind : columns::kPooledKinds)
      for (std::string_view p : columns::kPooledPercentiles) h += "," + columns::pooled(kind, p);
    for (const PropertyColumn& c : properties_)
      h += c.info.censored_by.empty() ? moments_header(c.column) : km_header(c.column);
    return h + "\n";
  }

  std::string comparison_header() const {
    return keys_ + "," + std::string(columns::strategy) + columns::join(columns::kComparison, true) + "\n";
  }

  // Appended to `row` without a string per field: trials.csv has a row per trial.
  void trial_row(std::int32_t p, const StoredTrial& t, fmt::memory_buffer& row) const {
    const StrategySpec& s = cfg_.strategy(p, t.key.strategy);
    auto out = std::back_inserter(row);
    fmt::format_to(out, "{},{},{},{},{},{}",
                   key_columns_[static_cast<std::size_t>(p)][static_cast<std::size_t>(t.key.strategy)], s.label, s.name,
                   (s.built.oracle || t.oracle_used) ? 1 : 0, t.key.trial, cfg_.seed);
    for (std::size_t k = 0; k < stages_; ++k) {
      if (k >= t.estimated.size()) {
        for (std::size_t i = 0; i < StageParams::fields().size(); ++i) fmt::format_to(out, ",");
        continue;
      }
      visit_fields(t.estimated[k], [&](const auto&, double v) { fmt::format_to(out, ",{}", v); });
    }
    for (double x : t.metrics.values) fmt::format_to(out, ",{}", x);
    // Empty where the trial's plugins do not declare the property, nan where it is undefined.
    for (const PropertyColumn& c : properties_) {
      row.push_back(',');
      for (const auto& [column, value] : t.properties)
        if (column == c.column) fmt::format_to(out, "{}", value);
    }
    row.push_back('\n');
  }

  std::string summary_row(std::int32_t p, const SummaryRow& r) const {
    const StrategySpec& s = cfg_.strategy(p, r.strategy);
    std::string row = key_columns(cfg_, p, r.strategy) +
                      fmt::format(",{},{},{},{},{}", s.label, s.name, r.oracle ? 1 : 0, r.trials, r.rank);
    for (const RunningMoments& m : r.metrics) row += moments(m);
    for (int kind = 0; kind < 4; ++kind) {
      const ErrorHistogram& h = kind % 2 ? r.track : r.chord;
      for (double q : kPooledPercentiles) {
        const double c = h.quantile(q);
        row += "," + num(kind < 2 ? c : angle_from_chord(c));
      }
    }
    for (const PropertyColumn& c : properties_) {
      if (!c.info.censored_by.empty()) {
        const auto it = r.censored.find(c.column);
        row += it == r.censored.end() ? ",,,,," : km(it->second);
        continue;
      }
      const auto it = r.properties.find(c.column);
      row += it == r.properties.end() ? ",,,,," : moments(it->second);
    }
    return row + "\n";
  }

  std::string comparison_row(std::int32_t p, const ComparisonRow& c) const {
    const SweepPoint& pt = cfg_.point(p);
    const MetricInfo& mi = cfg_.metrics[c.metric];
    const double h = c.diff.ci_half_width(0.95);
    return key_columns(cfg_, p, c.strategy) +
           fmt::format(",{},{},{},{},{},{},{},{},{},{}\n", pt.strategy(c.strategy).label, pt.strategy(c.baseline).label,
                       mi.name, mi.unit, c.diff.count(), num(c.diff.mean()), num(c.diff.sd()), num(c.diff.mean() - h),
                       num(c.diff.mean() + h), num(c.wilcoxon_p));
  }

 private:
  static std::string moments_header(std::string_view name) { return suffixed(name, columns::kMoments); }
  // A right-censored property: its Kaplan-Meier median, the median's 95% interval,
  // and the counts of exact and censored values (stats/kaplan_meier.hpp).
  static std::string km_header(std::string_view name) { return suffixed(name, columns::kKaplanMeier); }
  template <std::size_t N>
  static std::string suffixed(std::string_view name, const std::array<std::string_view, N>& suffixes) {
    std::string h;
    for (std::string_view s : suffixes) h += "," + columns::of(name, s);
    return h;
  }
  static std::string km(const KaplanMeierMedian& k) {
    return fmt::format(",{},{},{},{},{}", num(k.median), num(k.ci95_lo), num(k.ci95_hi), k.events, k.censored);
  }
  // mean, sd, the 95% Student-t interval of the mean, n
  static std::string moments(const RunningMoments& m) {
    const double h = m.ci_half_width(0.95);
    return fmt::format(",{},{},{},{},{}", num(m.mean()), num(m.sd()), num(m.mean() - h), num(m.mean() + h), m.count());
  }

  const ExperimentConfig& cfg_;
  std::size_t stages_;
  std::string keys_;
  std::vector<PropertyColumn> properties_;
  std::vector<std::vector<std::string>> key_columns_;  // [point][strategy]
};

// The traces the run asked for that exist in the folder.
void list_traces(const fs::path& dir, const ExperimentConfig& cfg, const RunReport& report,
                 std::vector<std::string>& files) {
  std::vector<std::int64_t> traced_trials = cfg.traces;
  std::sort(traced_trials.begin(), traced_trials.end());
  for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg.points.size()); ++p) {
    const std::int64_t n = report.trials.empty() ? cfg.trials : report.trials[static_cast<std::size_t>(p)];
    const auto strategies = cfg.strategy_count(p);
    for (const std::int64_t t : traced_trials)  // never a key per trial
      for (std::int32_t s = 0; s < strategies && t < n; ++s)
        if (const TrialKey k{p, s, t}; fs::exists(dir / trace_path(cfg, k))) files.push_back(trace_path(cfg, k));
  }
}

}  // namespace

// One pass over a point's stored trials, a few rows in flight (never the point's
// whole): read in order from the store, formatted as trials.csv rows in parallel,
// then written and summarized in order (so every sum is added as in one sequential pass).
void pass_over_trials(const ResultStore& store, std::int32_t p, const CsvRows& rows, std::ostream& out,
                      PointSummarizer& summarizer) {
  struct Row {
    StoredTrial trial;
    fmt::memory_buffer text;
  };
  ResultStore::TrialReader reader(store, p);
  tbb::parallel_pipeline(
      static_cast<std::size_t>(16 * tbb::this_task_arena::max_concurrency()),
      tbb::make_filter<void, std::shared_ptr<Row>>(tbb::filter_mode::serial_in_order,
                                                   [&](tbb::flow_control& fc) {
                                                     auto r = std::make_shared<Row>();
                                                     if (!reader.next(r->trial)) fc.stop();
                                                     return r;
                                                   }) &
          tbb::make_filter<std::shared_ptr<Row>, std::shared_ptr<Row>>(tbb::filter_mode::parallel,
                                                                       [&](std::shared_ptr<Row> r) {
                                                                         rows.trial_row(p, r->trial, r->text);
                                                                         return r;
                                                                       }) &
          tbb::make_filter<std::shared_ptr<Row>, void>(tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Row> r) {
            out.write(r->text.data(), static_cast<std::streamsize>(r->text.size()));
            summarizer.add(r->trial);
          }));
}

ExportResult export_results(const fs::path& dir, const ExperimentConfig& cfg, const ResultStore& store,
                            const RunInfo& info, const RunReport& report) {
  ExportResult ex;
  using layout::Export, layout::file_of;
  AtomicFile trials(dir / file_of(Export::trials)), summary(dir / file_of(Export::summary)),
      comparison(dir / file_of(Export::comparison)), recovery(dir / file_of(Export::recovery)),
      transients(dir / file_of(Export::transient_recovery)), ert(dir / file_of(Export::ert));
  const CsvRows rows(cfg);
  trials.out() << rows.trials_header();
  summary.out() << rows.summary_header();
  comparison.out() << rows.comparison_header();
  ert.out() << rows.keys() << columns::join(columns::kStrategy, true) << columns::join(columns::kErt, true) << '\n';
  const auto points = static_cast<std::int32_t>(cfg.points.size());
  // Each point's ERT bootstrap, from its own read of the few columns it needs, runs as
  // a task beside the point's main pass (and the later points').
  std::vector<std::unique_ptr<ErtRows>> ert_rows(cfg.points.size());
  std::vector<std::vector<ExpectedRunningTime>> erts(cfg.points.size());
  tbb::task_group bootstraps;
  const std::string stopped =
      fmt::format("{}: no export was written (the store is consistent; the same command writes them)", dir.string());
  throw_if_stopped(stopped);  // not in the loop: its bootstraps run until they are waited for
  for (std::int32_t p = 0; p < points; ++p) {
    const auto i = static_cast<std::size_t>(p);
    ert_rows[i] = std::make_unique<ErtRows>(store, p, cfg.points[i].strategies.size());
    bootstraps.run([&, p, i] {
      erts[i] = point_erts(cfg, p, *ert_rows[i]);
      ert_rows[i].reset();  // its trials are not held beyond their point's bootstrap
    });
    PointSummarizer summarizer(cfg, store, p);
    pass_over_trials(store, p, rows, trials.out(), summarizer);
    PointSummary ps = summarizer.finish();
    for (const SummaryRow& r : ps.rows) summary.out() << rows.summary_row(p, r);
    for (const ComparisonRow& c : ps.comparisons) comparison.out() << rows.comparison_row(p, c);
    ex.points.push_back(std::move(ps));
  }
  bootstraps.wait();
  for (std::int32_t p = 0; p < points; ++p) write_ert(ert.out(), cfg, p, erts[static_cast<std::size_t>(p)], ex.points);
  write_recovery(recovery.out(), cfg, store, rows.keys(), ex.points, RecoveryEvent::target_change);
  write_recovery(transients.out(), cfg, store, rows.keys(), ex.points, RecoveryEvent::transient);
  throw_if_stopped(stopped);
  summary.commit();
  comparison.commit();
  trials.commit();
  recovery.commit();
  transients.commit();
  ert.commit();
  ex.files = {std::string(layout::kStore)};
  for (std::string_view f : layout::kExports) ex.files.emplace_back(f);
  list_traces(dir, cfg, report, ex.files);
  ex.files.emplace_back(layout::kManifest);
  write_manifest(dir, cfg, info, report, ex);
  return ex;
}

// The compiler that built this file (the whole program is built with one).
std::string compiler_name() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("g++ ") + __VERSION__;
#else
  return "unknown";
#endif
}

std::string stop_report(const ExperimentConfig& cfg, const RunReport& report) {
  if (!cfg.stop.enabled) return "";
  const std::optional<Metric> found = cfg.metrics.find(cfg.stop.metric);
  const MetricInfo* mi = found ? &cfg.metrics[*found] : nullptr;
  const std::string unit = mi && mi->unit != "1" ? " " + std::string(mi->unit) : "";
  std::string out =
      fmt::format("stopping rule: 95% CI half-width of mean {} <= {}{}, batches of {}, at most {} trials\n",
                  cfg.stop.metric, cfg.stop.half_width, unit, cfg.stop.batch, cfg.stop.max_trials);
  for (std::size_t p = 0; p < report.stop.size(); ++p) {
    const StopOutcome& o = report.stop[p];
    const SweepPoint& pt = cfg.points[p];
    const std::int64_t n = report.trials.empty() ? cfg.trials : report.trials[p];
    const std::string& who = pt.strategy(o.limiting_strategy).label;
    out += o.capped ? fmt::format("  point {} ({}): CAPPED at {} trials, half-width {:.3g}{} > {} (widest: '{}')\n", p,
                                  pt.variant, n, o.widest_half_width, unit, cfg.stop.half_width, who)
                    : fmt::format("  point {} ({}): converged at {} trials, widest half-width {:.3g}{} ('{}')\n", p,
                                  pt.variant, n, o.widest_half_width, unit, who);
  }
  return out;
}

std::string summary_table(const ExperimentConfig& cfg, const PointSummary& ps, std::int32_t point) {
  const SweepPoint& pt = cfg.point(point);
  std::size_t width = 8;
  for (const auto& s : pt.strategies) width = std::max(width, s.label.size() + 8);
  std::string axes;
  for (const auto& a : pt.axes) axes += fmt::format(" {}={}", a.axis, a.value);
  std::int64_t trials = 0;
  for (const auto& r : ps.rows) trials = std::max(trials, r.trials);
  std::string out = fmt::format("{} / {}{}{}{}: {} trials x {} periods of {} s\n", cfg.experiment, pt.variant,
                                axes.empty() ? "" : " [" + axes.substr(1) + "]", pt.description.empty() ? "" : " — ",
                                pt.description, trials, pt.clock.periods, pt.clock.period_s);
  const std::int32_t b = baseline_of(cfg, point);
  out += fmt::format("  {:>4}  {:<{}}  {:>21}  {:>15}  {:>10}  {:>15}  {:>24}  {:>9}\n", "rank", "strategy", width,
                     "mean chord (95% CI)", "track p99 chord", "frac > 0.1", "recovery (per.)",
                     "vs baseline: Δ chord (p)", "periods/s");
  for (const SummaryRow& r : ps.rows) {
    const StrategySpec& s = pt.strategy(r.strategy);
    auto mean = [&r](Metric x) { return r.metrics[static_cast<std::size_t>(x)].mean(); };
    const double h = r.metric(Metric::chord_mean).ci_half_width(0.95);
    std::string vs = "(baseline)";
    for (const ComparisonRow& c : ps.comparisons)
      if (c.strategy == r.strategy && c.metric == Metric::chord_mean)
        vs = fmt::format("{:+.3g} (p={:.2g})", c.diff.mean(), c.wilcoxon_p);
    if (r.strategy != b && vs == "(baseline)") vs = "-";
    const bool marked =
        s.label == "oracle" || (s.label.size() >= 8 && s.label.compare(s.label.size() - 8, 8, "[oracle]") == 0);
    const std::string label = s.label + (r.oracle && !marked ? " [oracle]" : "");
    out += fmt::format("  {:>4}  {:<{}}  {:>10.4g} ± {:<8.2g}  {:>15.4g}  {:>10.4g}  {:>15.3g}  {:>24}  {:>9.3g}\n",
                       r.rank, label, width, mean(Metric::chord_mean), h, mean(Metric::track_chord_p99),
                       mean(Metric::frac_chord_gt_0p1), mean(Metric::recover1_mean), vs, r.periods_per_s(cfg));
  }
  return out;
}

}  // namespace poltrack
