#include "output.hpp"

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <boost/version.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <map>

namespace poltrack {
namespace fs = std::filesystem;

namespace {

std::string num(double x) { return fmt::format("{}", x); }

std::size_t max_stages(const ExperimentConfig& cfg) {
  std::size_t n = 0;
  for (const auto& v : cfg.variants) n = std::max(n, v.scenario.device.stages.size());
  return n;
}

const StrategySpec& spec_of(const ExperimentConfig& cfg, std::int32_t v, std::int32_t s) {
  return cfg.variants[static_cast<std::size_t>(v)].strategies[static_cast<std::size_t>(s)];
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

void write_file_atomic(const fs::path& path, const std::string& content) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + fmt::format(".tmp-{}", ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(fmt::format("{}: cannot write the file", path.string()));
    }
  }
  fs::rename(tmp, path);
}

std::string trials_csv(const ExperimentConfig& cfg, const std::vector<TrialResult>& results) {
  std::string out = "variant,strategy,strategy_name,oracle,trial,seed";
  const std::size_t stages = max_stages(cfg);
  for (std::size_t k = 1; k <= stages; ++k)
    out += fmt::format(",est_v_pi_s{0},est_v0_s{0},est_va_bias_s{0},est_vc_bias_s{0}", k);
  for (std::size_t m = 0; m < kMetricCount; ++m) out += fmt::format(",{}", metric_info(static_cast<Metric>(m)).name);
  out += '\n';
  for (const TrialResult& r : results) {
    const StrategySpec& s = spec_of(cfg, r.key.variant, r.key.strategy);
    out += fmt::format("{},{},{},{},{},{}", cfg.variants[static_cast<std::size_t>(r.key.variant)].name,
                       s.label, s.name, (s.built.oracle || r.oracle_used) ? 1 : 0, r.key.trial, cfg.seed);
    for (std::size_t k = 0; k < stages; ++k) {
      if (k < r.estimated.size()) {
        const StageParams& p = r.estimated[k];
        out += fmt::format(",{},{},{},{}", num(p.v_pi), num(p.v0), num(p.va_bias), num(p.vc_bias));
      } else {
        out += ",,,,";
      }
    }
    for (double x : r.metrics.values) out += "," + num(x);
    out += '\n';
  }
  return out;
}

std::string summary_csv(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows) {
  std::string out = "variant,strategy,strategy_name,oracle,trials,periods_per_s";
  for (std::size_t m = 0; m < kMetricCount; ++m) {
    const auto n = metric_info(static_cast<Metric>(m)).name;
    out += fmt::format(",{0}_mean,{0}_sd,{0}_ci95_lo,{0}_ci95_hi,{0}_n", n);
  }
  out += '\n';
  for (const SummaryRow& r : rows) {
    const StrategySpec& s = spec_of(cfg, r.variant, r.strategy);
    out += fmt::format("{},{},{},{},{},{}", cfg.variants[static_cast<std::size_t>(r.variant)].name,
                       s.label, s.name, r.oracle ? 1 : 0, r.trials, num(r.periods_per_s));
    for (const RunningMoments& m : r.metrics) {
      const double h = m.ci_half_width(0.95);
      out += fmt::format(",{},{},{},{},{}", num(m.mean()), num(m.sd()), num(m.mean() - h),
                         num(m.mean() + h), m.count());
    }
    out += '\n';
  }
  return out;
}

std::string trace_csv(const std::vector<TraceRow>& trace, double period_s) {
  std::string out = "period,t_s,s_in1,s_in2,s_in3";
  const int stages = trace.empty() ? 0 : trace.front().applied.stages();
  for (int k = 1; k <= stages; ++k) out += fmt::format(",va_{0},vc_{0}", k);
  out += ",s_out1,s_out2,s_out3,meas1,meas2,meas3,target1,target2,target3,chord,angle,phase\n";
  for (const TraceRow& r : trace) {
    out += fmt::format("{},{},{},{},{}", r.period, num(static_cast<double>(r.period) * period_s),
                       num(r.s_in.x()), num(r.s_in.y()), num(r.s_in.z()));
    for (int k = 0; k < stages; ++k) out += fmt::format(",{},{}", num(r.applied.va(k)), num(r.applied.vc(k)));
    for (const Stokes* s : {&r.s_out, &r.meas, &r.target})
      out += fmt::format(",{},{},{}", num(s->x()), num(s->y()), num(s->z()));
    out += fmt::format(",{},{},{}\n", num(r.chord), num(angle_from_chord(r.chord)), phase_name(r.phase));
  }
  return out;
}

std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key) {
  return fmt::format("traces/{}/{}/trial_{}.csv", cfg.variants[static_cast<std::size_t>(key.variant)].name,
                     spec_of(cfg, key.variant, key.strategy).label, key.trial);
}

std::string manifest_json(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows,
                          const RunInfo& info, const std::vector<std::string>& files) {
  nlohmann::json j;
  j["tool"] = "poltrack";
  j["experiment"] = cfg.experiment;
  j["config_file"] = cfg.file;
  j["config_hash"] = cfg.hash;
  j["config"] = cfg.normalized;
  j["seed"] = cfg.seed;
  j["git_revision"] = git_revision();
  j["command_line"] = info.command_line;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  j["host"] = host;
  j["start_utc"] = info.start_utc;
  j["end_utc"] = info.end_utc;
  j["wall_seconds"] = info.wall_seconds;
  j["compiler"] = std::string("g++ ") + __VERSION__;
  j["libraries"] = {
      {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
      {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                    NLOHMANN_JSON_VERSION_PATCH)},
      {"cli11", CLI11_VERSION},
      {"boost", fmt::format("{}.{}.{}", BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000, BOOST_VERSION % 100)},
      {"yaml-cpp", "0.7 (Debian 12)"},
      {"random123", "Philox4x32-10"}};
  nlohmann::json strategies = nlohmann::json::array();
  for (const SummaryRow& r : rows) {
    const StrategySpec& s = spec_of(cfg, r.variant, r.strategy);
    strategies.push_back({{"variant", cfg.variants[static_cast<std::size_t>(r.variant)].name},
                          {"strategy", s.label},
                          {"strategy_name", s.name},
                          {"oracle", r.oracle},
                          {"trials", r.trials},
                          {"periods_per_s", r.periods_per_s}});
  }
  j["strategies"] = strategies;
  nlohmann::json metrics = nlohmann::json::object();
  for (std::size_t m = 0; m < kMetricCount; ++m) {
    const MetricInfo& mi = metric_info(static_cast<Metric>(m));
    metrics[std::string(mi.name)] = {{"unit", mi.unit}, {"definition", mi.definition}};
  }
  j["metrics"] = metrics;
  j["files"] = files;
  return j.dump(2) + "\n";
}

std::vector<std::string> write_outputs(const fs::path& dir, const ExperimentConfig& cfg,
                                       const std::vector<TrialResult>& results,
                                       const std::vector<SummaryRow>& rows, const RunInfo& info) {
  std::vector<std::string> files;
  for (const TrialResult& r : results) {
    if (r.trace.empty()) continue;
    const std::string rel = trace_path(cfg, r.key);
    write_file_atomic(dir / rel, trace_csv(r.trace, cfg.clock.period_s));
    files.push_back(rel);
  }
  write_file_atomic(dir / "trials.csv", trials_csv(cfg, results));
  write_file_atomic(dir / "summary.csv", summary_csv(cfg, rows));
  files.insert(files.begin(), {"summary.csv", "trials.csv"});
  files.push_back("manifest.json");
  write_file_atomic(dir / "manifest.json", manifest_json(cfg, rows, info, files));
  return files;
}

std::string summary_table(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows,
                          std::int32_t variant) {
  const VariantSpec& v = cfg.variants[static_cast<std::size_t>(variant)];
  std::size_t width = 8;
  for (const auto& s : v.strategies) width = std::max(width, s.label.size() + (s.built.oracle ? 0 : 0));
  std::string out = fmt::format("{} / {}{}{}: {} trials x {} periods of {} s\n", cfg.experiment, v.name,
                                v.description.empty() ? "" : " — ", v.description, cfg.trials,
                                cfg.clock.periods, cfg.clock.period_s);
  out += fmt::format("  {:<{}}  {:>21}  {:>14}  {:>11}  {:>15}  {:>10}\n", "strategy", width,
                     "mean chord (95% CI)", "track p99 chord", "frac > 0.1", "recovery (per.)", "periods/s");
  for (const SummaryRow& r : rows) {
    if (r.variant != variant) continue;
    const StrategySpec& s = spec_of(cfg, r.variant, r.strategy);
    const auto& m = r.metrics;
    auto mean = [&m](Metric x) { return m[static_cast<std::size_t>(x)].mean(); };
    const double h = m[static_cast<std::size_t>(Metric::chord_mean)].ci_half_width(0.95);
    out += fmt::format("  {:<{}}  {:>10.4g} ± {:<8.2g}  {:>14.4g}  {:>11.4g}  {:>15.3g}  {:>10.3g}\n",
                       s.label + (r.oracle && s.label.find("oracle") == std::string::npos ? "[oracle]" : ""),
                       width, mean(Metric::chord_mean), h, mean(Metric::track_chord_p99),
                       mean(Metric::frac_chord_gt_0p1), mean(Metric::recover_0p1_mean), r.periods_per_s);
  }
  out += "  chord = |s_out - target| (1, on the unit Poincaré sphere), true output before each action; "
         "means over trials.\n  track p99: 99th percentile over tracking periods; recovery: periods from a "
         "target change to chord < 0.1.\n";
  return out;
}

}  // namespace poltrack
