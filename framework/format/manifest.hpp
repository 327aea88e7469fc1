// manifest.json as one record: report/ fills a Manifest and writes it, render/ reads
// the file back into one. Each record names its fields once, in its visit(): the
// writer and the reader (manifest.cpp) are both driven by it, so a key is spelled once.
//
// Reading is lenient, as a figure of a hand-written or older manifest should still be
// drawn: a key that is missing or of another type leaves its field at the default
// below (an element of a list or map of another type is left out). Only the list of
// files is required.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace poltrack {

// A field's third argument to visit: written only when it is not empty (none, "", []),
// as a reader takes its absence for the default.
inline constexpr bool kOmitEmpty = true;

// A metric's or a per-trial property's unit and definition.
struct QuantityInfo {
  std::string unit, definition;
  std::string censored_by;  // a right-censored property's 0/1 column; "" otherwise
  template <class Self, class F>
  static void visit(Self& q, F&& f) {
    f("unit", q.unit);
    f("definition", q.definition);
    f("censored_by", q.censored_by, kOmitEmpty);
  }
  bool operator==(const QuantityInfo&) const = default;
};

struct ManifestShard {
  std::int64_t index = 1, count = 1;
  template <class Self, class F>
  static void visit(Self& s, F&& f) {
    f("index", s.index);
    f("count", s.count);
  }
  bool operator==(const ManifestShard&) const = default;
};

// One shard folder a merge read.
struct MergedShard {
  std::string folder;
  ManifestShard shard;
  template <class Self, class F>
  static void visit(Self& m, F&& f) {
    f("folder", m.folder);
    f("shard", m.shard);
  }
  bool operator==(const MergedShard&) const = default;
};

// A value of one sweep axis, as outputs write it ("drift.speed", "1000"); of a
// strategy's own axis ("hybrid.eps"), the parameter it sweeps ("eps") too.
struct SweepValue {
  std::string axis, value, param;
  template <class Self, class F>
  static void visit(Self& v, F&& f) {
    f("axis", v.axis);
    f("param", v.param);
    f("value", v.value);
  }
  bool operator==(const SweepValue&) const = default;
};

// One strategy of one sweep point, as summary.csv has a row of it.
struct ManifestStrategy {
  std::int32_t point = 0;
  std::string variant;
  std::string label;  // unique within the point
  std::string name;   // registry name
  bool oracle = false;
  std::int64_t trials = 0;
  double periods_per_s = 0;  // loop periods simulated per second of one thread
  // The label before its own sweep values, and those values in the label's order:
  // label == swept_label(base, ...) (format/names.hpp).
  std::string base;
  std::vector<SweepValue> sweep;
  template <class Self, class F>
  static void visit(Self& s, F&& f) {
    f("point", s.point);
    f("variant", s.variant);
    f("strategy", s.label);
    f("strategy_name", s.name);
    f("oracle", s.oracle);
    f("trials", s.trials);
    f("periods_per_s", s.periods_per_s);
    f("base", s.base);
    f("sweep", s.sweep);
  }
  bool operator==(const ManifestStrategy&) const = default;

  bool sweeps(std::string_view axis) const;
  // The label without the value of `axis` (one line of a figure over that axis).
  std::string label_without(std::string_view axis) const;
};

// How the stopping rule ended at one sweep point.
struct ManifestStop {
  std::int64_t point = 0;
  std::string variant;
  std::int64_t trials = 0;
  std::string outcome;  // "converged" or "capped"
  std::string metric;
  double target_half_width = 0;
  std::optional<double> widest_half_width;  // none when no strategy had an interval
  std::string limiting_strategy;            // its label
  template <class Self, class F>
  static void visit(Self& o, F&& f) {
    f("point", o.point);
    f("variant", o.variant);
    f("trials", o.trials);
    f("outcome", o.outcome);
    f("metric", o.metric);
    f("target_half_width", o.target_half_width);
    f("widest_half_width", o.widest_half_width);  // null when none
    f("limiting_strategy", o.limiting_strategy);
  }
  bool operator==(const ManifestStop&) const = default;
};

// What render reads of a sweep point from the normalized configuration
// (config.points[P]); not written by itself.
struct ManifestPoint {
  std::string variant;
  std::optional<double> period_s;  // the loop period T, s (Manifest::period_s)
  std::vector<SweepValue> axes;    // the point's scenario sweep values
  // Each strategy's label and, when it has one, its switching threshold eps (rad, chord).
  std::vector<std::pair<std::string, std::optional<double>>> switch_thresholds;
  bool operator==(const ManifestPoint&) const = default;
};

struct Manifest {
  std::string experiment, config_file, config_hash, config_identity;
  nlohmann::json config;  // the normalized configuration (config/normalize.cpp)
  std::uint64_t seed = 0;
  std::string git_revision, command_line, host;
  std::string start_utc, end_utc;  // ISO 8601, UTC
  double wall_seconds = 0;
  int threads = 0;
  ManifestShard shard;
  struct Execution {
    std::string kind;  // "threads", "mpi" or "merge"
    int processes = 1;
    std::vector<int> threads_per_process;
    std::vector<std::string> hosts;
    template <class Self, class F>
    static void visit(Self& e, F&& f) {
      f("kind", e.kind);
      f("processes", e.processes);
      f("threads_per_process", e.threads_per_process);
      f("hosts", e.hosts);
    }
    bool operator==(const Execution&) const = default;
  } execution;
  std::vector<MergedShard> merged_from;  // a merge's shard folders, by shard index
  std::int64_t trials_run = 0, trials_reused = 0;
  std::vector<std::string> warnings;
  std::string compiler;
  struct Cpu {
    std::string model;
    unsigned logical_cores = 0;
    template <class Self, class F>
    static void visit(Self& c, F&& f) {
      f("model", c.model);
      f("logical_cores", c.logical_cores);
    }
    bool operator==(const Cpu&) const = default;
  } cpu;
  std::map<std::string, std::string> libraries;  // name -> version
  std::vector<ManifestStrategy> strategies;
  std::map<std::string, QuantityInfo> metrics, properties;
  std::optional<std::vector<ManifestStop>> stop;  // none without a stopping rule
  std::map<std::string, std::string> axis_units, axis_scales;
  std::vector<std::string> files;  // relative paths, the exports and traces
  bool operator==(const Manifest&) const = default;

  template <class Self, class F>
  static void visit(Self& m, F&& f) {
    f("experiment", m.experiment);
    f("config_file", m.config_file);
    f("config_hash", m.config_hash);
    f("config_identity", m.config_identity);
    f("config", m.config);
    f("seed", m.seed);
    f("git_revision", m.git_revision);
    f("command_line", m.command_line);
    f("host", m.host);
    f("start_utc", m.start_utc);
    f("end_utc", m.end_utc);
    f("wall_seconds", m.wall_seconds);
    f("threads", m.threads);
    f("shard", m.shard);
    f("execution", m.execution);
    f("merged_from", m.merged_from, kOmitEmpty);
    f("trials_run", m.trials_run);
    f("trials_reused", m.trials_reused);
    f("warnings", m.warnings, kOmitEmpty);
    f("compiler", m.compiler);
    f("cpu", m.cpu);
    f("libraries", m.libraries);
    f("strategies", m.strategies);
    f("metrics", m.metrics);
    f("properties", m.properties);
    f("stop", m.stop, kOmitEmpty);
    f("axis_units", m.axis_units);
    f("axis_scales", m.axis_scales);
    f("files", m.files);
  }

  // Read from `config`: its sweep axes in order, and its points.
  std::vector<std::string> axes() const;
  std::vector<ManifestPoint> points() const;
  // Point P, or nullopt when the manifest has no such point.
  std::optional<ManifestPoint> point(std::int64_t p) const;
  // Point P's loop period T (s): config.points[P].period_s, else what a hand-written
  // manifest may hold (.period, or the configuration's period_s or period).
  std::optional<double> period_s(std::int64_t point) const;
  const ManifestStrategy* strategy(std::int64_t point, std::string_view label) const;
  bool lists(std::string_view file) const;
};

nlohmann::json to_json(const Manifest& m);

// Throws poltrack::Error (bad_input), the message naming `file`, for text that is not
// JSON or has no list of files.
Manifest parse_manifest(std::string_view text, const std::string& file);
Manifest manifest_from_json(const nlohmann::json& j, const std::string& file);

}  // namespace poltrack
