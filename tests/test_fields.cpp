// The records whose fields are listed once (framework/core/fields.hpp, the trial's
// histograms in engine/trial_histograms.hpp) go through every form poltrack keeps them
// in and come back bit for bit: the results store, the MPI archive, trials.csv.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <type_traits>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/framework_schemas.hpp"
#include "framework/engine/mpi/protocol.hpp"
#include "framework/engine/store.hpp"
#include "framework/engine/trial_columns.hpp"
#include "framework/loop/stage_properties.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace poltrack;
using namespace poltrack::test;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_stages(const std::vector<StageParams>& a, const std::vector<StageParams>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (const auto& f : StageParams::fields())
      if (!same_bits(a[k].*f.member, b[k].*f.member)) return false;
  return true;
}

// Values no formatting may round: random bits of every exponent, and the edge cases.
std::vector<StageParams> random_stages(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::vector<StageParams> out(n);
  for (StageParams& p : out)
    visit_fields(p, [&](const auto&, double& v) { v = std::ldexp(mantissa(rng), exponent(rng)); });
  if (!out.empty()) {
    out[0].v_pi = -0.0;
    out[0].vc_bias = std::numeric_limits<double>::denorm_min();
  }
  return out;
}

// Trials of the small configuration, their estimates replaced by random ones and
// their histograms given counts in every bin.
std::vector<TrialResult> random_results(const ExperimentConfig& cfg, std::mt19937_64& rng) {
  std::vector<TrialResult> out;
  for (std::int32_t s = 0; s < cfg.strategy_count(0); ++s)
    for (std::int64_t t = 0; t < 3; ++t) {
      TrialResult r = run_trial(cfg, {0, s, t});
      r.estimated = random_stages(rng, 1 + static_cast<std::size_t>(t));
      r.histograms.visit([&](std::size_t kind, auto& h) {
        for (auto& c : h.counts()) c = static_cast<std::int64_t>(rng() % 1000) + static_cast<std::int64_t>(kind);
      });
      out.push_back(std::move(r));
    }
  return out;
}

}  // namespace

TEST(Fields, StageParamsListsEachOfItsFieldsOnce) {
  static_assert(sizeof(StageParams) == StageParams::fields().size() * sizeof(double));
  std::set<std::string_view> names;
  std::vector<double StageParams::*> members;
  for (const auto& f : StageParams::fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_EQ(std::count(members.begin(), members.end(), f.member), 0) << f.name;
    members.push_back(f.member);
    EXPECT_EQ(f.unit, "V");
    EXPECT_FALSE(f.meaning.empty());
  }
  // The spread's half-widths pair with the fields one for one.
  static_assert(StageSpread::members().size() == StageParams::fields().size());
  StageSpread spread;
  for (std::size_t i = 0; i < StageSpread::members().size(); ++i) spread.*StageSpread::members()[i] = 1.0 + i;
  EXPECT_EQ(spread.v_pi, 1.0);
  EXPECT_EQ(spread.vc_bias, 4.0);
}

TEST(Fields, TrialHistogramsVisitsEveryHistogramUnderItsKind) {
  TrialHistograms h;
  std::size_t visited = 0, bins = 0;
  h.visit([&](std::size_t kind, auto& x) {
    EXPECT_EQ(kind, visited++);
    bins += x.counts().size();
  });
  EXPECT_EQ(visited, histogram_kinds({}).size());
  EXPECT_EQ(bins, 2 * ErrorHistogram::kBins + 4 * RecoveryHistogram::kBins);
  EXPECT_EQ(sizeof(TrialHistograms), bins * sizeof(std::int64_t));  // no histogram left out of the visit
  const HistogramKinds kinds = histogram_kinds({{0.2, 0.05}});
  EXPECT_EQ(std::set<std::string>(kinds.begin(), kinds.end()).size(), kinds.size());
  EXPECT_EQ(kinds[2], "recover_0p2");
  EXPECT_EQ(kinds[5], "transient_0p05");
  h.recovery(RecoveryEvent::transient, 1).add(7);
  EXPECT_EQ(h.after_transient[1].counts()[7], 1);
}

namespace {

// Each field of a TrialResult on its own, as the archive writes it, by name.
std::vector<std::pair<std::string, std::string>> archived_fields(TrialResult r) {
  std::vector<std::pair<std::string, std::string>> out;
  TrialResult::visit(r, [&](const char* name, auto& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, TrialHistograms>) {
      std::string bytes;
      field.visit([&](std::size_t, auto& h) { bytes += mpi::to_bytes(h.counts()); });
      out.emplace_back(name, bytes);
    } else {
      out.emplace_back(name, mpi::to_bytes(field));
    }
  });
  return out;
}

TEST(Fields, ATrialResultRoundTripsThroughTheArchive) {
  const Registry reg = make_registry();
  const ExperimentConfig cfg = parse_experiment(small_config(3, 60), "small.yaml", reg);
  std::mt19937_64 rng(3101);
  mpi::ResultBatch batch;
  batch.last = true;
  batch.results = random_results(cfg, rng);
  batch.results[1].oracle_used = true;
  batch.results[2].properties = {{"strategy_x", std::numeric_limits<double>::quiet_NaN()}, {"drift_y", -0.0}};
  TraceRow row;
  row.period = 41;
  row.chord = 0.25;
  row.hold_chord = std::numeric_limits<double>::quiet_NaN();
  batch.results[0].trace = {row, row};
  const mpi::ResultBatch back = mpi::from_bytes<mpi::ResultBatch>(mpi::to_bytes(batch));
  ASSERT_EQ(back.results.size(), batch.results.size());
  EXPECT_TRUE(back.last);
  for (std::size_t i = 0; i < batch.results.size(); ++i) {
    const auto sent = archived_fields(batch.results[i]), received = archived_fields(back.results[i]);
    ASSERT_EQ(sent.size(), 8u);  // every field of TrialResult, by its visit
    for (std::size_t f = 0; f < sent.size(); ++f) EXPECT_EQ(sent[f], received[f]) << "result " << i;
    EXPECT_TRUE(same_stages(batch.results[i].estimated, back.results[i].estimated)) << i;
    EXPECT_EQ(batch.results[i].histograms, back.results[i].histograms) << i;
  }
}

// Each stored column of a trial as its bits, by name (visit_trial_columns).
std::vector<std::pair<std::string, std::string>> stored_columns(const auto& trial, const MetricTable& metrics) {
  std::vector<std::pair<std::string, std::string>> out;
  auto bits = [](double v) { return std::isnan(v) ? std::string("nan") : fmt::format("{:a}", v); };
  visit_trial_columns(trial, metrics, [&](std::string_view name, const auto& field, bool = false) {
    using Field = std::decay_t<decltype(field)>;
    std::string text;
    if constexpr (std::is_same_v<Field, std::vector<StageParams>>) {
      for (const StageParams& p : field) visit_fields(p, [&](const auto&, double v) { text += bits(v) + " "; });
    } else if constexpr (std::is_floating_point_v<Field>) {
      text = bits(field);
    } else {
      text = std::to_string(field);
    }
    out.emplace_back(name, text);
  });
  return out;
}

bool same_properties(const std::vector<std::pair<std::string, double>>& a,
                     const std::vector<std::pair<std::string, double>>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const auto& x, const auto& y) {
    return x.first == y.first && (same_bits(x.second, y.second) || (std::isnan(x.second) && std::isnan(y.second)));
  });
}

}  // namespace

TEST(Fields, ATrialResultRoundTripsThroughTheStore) {
  const Registry reg = make_registry();
  const ExperimentConfig cfg = parse_experiment(small_config(3, 60), "small.yaml", reg);
  std::mt19937_64 rng(3102);
  std::vector<TrialResult> results = random_results(cfg, rng);
  results[1].oracle_used = true;
  results[2].seconds = 0.125;
  TempDir dir;
  {
    ResultStore store(dir.path(), cfg, false);
    store.commit(results);
  }
  const ResultStore store(dir.path(), cfg, false);  // reopened: every checksum holds
  std::size_t i = 0;
  store.for_each_trial(0, [&](const StoredTrial& t) {
    ASSERT_LT(i, results.size());
    const TrialResult& r = results[i++];
    EXPECT_EQ(stored_columns(t, cfg.metrics), stored_columns(r, cfg.metrics)) << i;
    EXPECT_TRUE(same_stages(t.estimated, r.estimated)) << i;
    EXPECT_TRUE(same_properties(t.properties, r.properties)) << i;
  });
  EXPECT_EQ(i, results.size());
  for (std::int32_t s = 0; s < cfg.strategy_count(0); ++s) {
    TrialHistograms merged;
    for (const TrialResult& r : results)
      if (r.key.strategy == s) merged.merge(r.histograms);
    EXPECT_EQ(store.histogram(0, s, false), merged.chord);
    EXPECT_EQ(store.histogram(0, s, true), merged.track);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(store.recovery(0, s, k, RecoveryEvent::target_change), merged.after_change[k]);
      EXPECT_EQ(store.recovery(0, s, k, RecoveryEvent::transient), merged.after_transient[k]);
    }
  }
}

// trials.csv names a column for each field of each stage, from StageParams::fields(),
// and its values read back as the strategy estimated them.
TEST(Fields, TheEstimatesRoundTripThroughTrialsCsv) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(2, 60));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out out", dir.path()).status, 0);
  const Registry reg = make_registry();
  const ExperimentConfig cfg = load_experiment((dir / "config.yaml").string(), reg);
  const ResultStore store(dir / "out", cfg, false);
  std::vector<std::vector<StageParams>> stored;
  store.for_each_trial(0, [&](const StoredTrial& t) { stored.push_back(t.estimated); });
  for (const auto& f : StageParams::fields()) {
    const std::vector<std::string> column =
        csv_column(dir / "out" / "trials.csv", "est_" + std::string(f.name) + "_s1");
    ASSERT_EQ(column.size(), stored.size()) << f.name;
    for (std::size_t i = 0; i < column.size(); ++i) {
      ASSERT_FALSE(stored[i].empty());
      EXPECT_TRUE(same_bits(std::stod(column[i]), stored[i][0].*f.member)) << f.name << " row " << i;
    }
  }
}

// The stages' properties are declared and set from one file (loop/stage_properties):
// what is set is what is declared, name for name, for 1 to 4 stages.
TEST(Fields, StagePropertiesSetAreThoseDeclared) {
  const auto names = [](const std::vector<PropertyInfo>& declared) {
    std::vector<std::string> out;
    for (const PropertyInfo& p : declared) out.push_back(p.name);
    return out;
  };
  const auto set = [](const TrialProperties& props) {
    std::vector<std::string> out;
    for (const auto& [name, value] : props.values()) out.push_back(name);
    return out;
  };
  for (std::size_t stages = 1; stages <= 4; ++stages) {
    DeviceOptions d;
    d.stages.assign(stages, StageParams{});
    d.spread.v0 = 0.1;
    TrialProperties drawn;
    report_drawn_stages(d.stages, drawn);
    EXPECT_EQ(set(drawn), names(drawn_stage_properties(d))) << stages;
    EXPECT_EQ(set(drawn).front(), "v_pi_s1");
    TrialProperties errors;
    std::vector<StageParams> estimated = d.stages;
    estimated.back().vc_bias += 3.0;
    report_calibration_errors(estimated, d.stages, errors);
    std::vector<std::string> declared = names(calibration_error_properties(stages)), got = set(errors);
    std::sort(declared.begin(), declared.end());
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, declared) << stages;
    EXPECT_DOUBLE_EQ(errors.values().back().second, std::sqrt(9.0 / (4.0 * static_cast<double>(stages))));
  }
  EXPECT_TRUE(drawn_stage_properties(DeviceOptions{}).empty());  // no spread: nothing drawn
}

namespace {

// Random values (fixed seed) within each number's and integer's range, through the
// schema into the struct and back out as its normalized tree.
template <class Opt>
void expect_round_trip(const Schema<Opt>& schema, const char* what, std::mt19937_64& rng) {
  Tree given = Tree::mapping();
  std::vector<std::pair<std::string, double>> set;
  for (const ParamInfo& p : schema.describe()) {
    if (p.alias || (p.kind != ParamInfo::Kind::number && p.kind != ParamInfo::Kind::integer)) continue;
    const double lo = std::max(p.range.lo, -1e6), hi = std::min(p.range.hi, 1e6);
    double x = lo + (hi - lo) * std::uniform_real_distribution<double>(0.05, 0.95)(rng);
    if (p.kind == ParamInfo::Kind::integer) x = std::round(x);
    given.add(p.name,
              p.kind == ParamInfo::Kind::integer ? Tree::integer(static_cast<std::int64_t>(x)) : Tree::number(x));
    set.emplace_back(p.name, x);
  }
  Opt o{};
  for (const ParamInfo& p : schema.describe())
    if (p.required && !given.find(p.name)) given.add(p.name, Tree::text("x"));
  schema.apply(entries_of(given, Where{what, ""}), Where{what, ""}, Mark{}, o, what);
  const Tree back = schema.to_tree(o);
  ASSERT_FALSE(set.empty()) << what;
  for (const auto& [name, x] : set) {
    const Tree* v = back.find(name);
    ASSERT_TRUE(v) << what << "." << name;
    double y;
    ASSERT_TRUE(scalar_to_double(v->scalar(), y)) << what << "." << name;
    EXPECT_EQ(y, x) << what << "." << name;
  }
}

}  // namespace

// Every framework options struct describes its keys beside itself (`describe`); its
// schema reads every number it lists into the struct and writes the same back.
TEST(Fields, EveryFrameworkOptionsStructRoundTripsThroughItsSchema) {
  std::mt19937_64 rng(2031);
  for (int round = 0; round < 20; ++round) {
    expect_round_trip(clock_schema(), "clock", rng);
    expect_round_trip(stage_schema(), "stage", rng);
    expect_round_trip(spread_schema(), "spread", rng);
    expect_round_trip(device_schema(), "device", rng);
    expect_round_trip(polarimeter_schema(), "polarimeter", rng);
    expect_round_trip(calibration_schema(), "calibration", rng);
    expect_round_trip(limits_schema(), "limits", rng);
    expect_round_trip(figure_schema(), "render", rng);
  }
}

// A stage's keys and its spread's are StageParams::fields(), in order: one list.
TEST(Fields, StageAndSpreadKeysAreTheStageFields) {
  std::vector<std::string> fields;
  for (const auto& f : StageParams::fields()) fields.emplace_back(f.name);
  EXPECT_EQ(stage_schema().names(), fields);
  EXPECT_EQ(spread_schema().names(), fields);
  for (const ParamInfo& p : stage_schema().describe()) EXPECT_EQ(p.unit, "V") << p.name;
}
