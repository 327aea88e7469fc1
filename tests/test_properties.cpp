// Open per-trial properties (framework/loop/properties.hpp): plugins registered here,
// outside the framework, declare and report numbers that reach the store, trials.csv,
// summary.csv and the manifest — and a plugin that breaks the declaration contract
// is refused.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/registrations.hpp"
#include "framework/config/registry.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;
namespace fs = std::filesystem;

namespace {

// Holds the initial voltages and counts the periods it measured.
struct CountingOptions {
  bool undeclared = false;  // also report a property it did not declare
};
class CountingStrategy final : public Strategy {
 public:
  explicit CountingStrategy(const CountingOptions& o) : opt_(o) {}
  void run(Port& port) override {
    const Voltages v = port.initial_voltages();
    while (!port.done()) {
      port.measure(v, Phase::hold);
      ++periods_;
    }
  }
  void report(TrialProperties& out) const override {
    out.set("periods_seen", static_cast<double>(periods_));
    if (opt_.undeclared) out.set("surprise", 1.0);
  }

 private:
  CountingOptions opt_;
  std::int64_t periods_ = 0;
};

// The input SOP stays put; the plant counts its advances and says how long its trial was.
struct StillOptions {};
// A drift that declares and reports nothing (every built-in plant reports its speeds).
class MuteDrift final : public Drift {
 public:
  explicit MuteDrift(const TrialContext& ctx) : s_(ctx.start_sop) {}
  Stokes advance(std::int64_t) override { return s_; }

 private:
  Stokes s_;
};

class StillDrift final : public Drift {
 public:
  explicit StillDrift(const TrialContext& ctx) : s_(ctx.start_sop), period_s_(ctx.clock.period_s) {}
  Stokes advance(std::int64_t) override {
    ++advances_;
    return s_;
  }
  void report(TrialProperties& out) const override {
    out.set("advances", static_cast<double>(advances_));
    out.set("duration", static_cast<double>(advances_) * period_s_);
  }

 private:
  Stokes s_;
  double period_s_;
  std::int64_t advances_ = 0;
};

Registry test_registry() {
  Registry r = make_registry();
  Schema<CountingOptions> cs;
  cs.flag("undeclared", &CountingOptions::undeclared, "also report an undeclared property");
  auto counting = make_plugin<Strategy>(
      "counting", "holds and counts", cs,
      [](const CountingOptions& o, const TrialContext&) { return std::make_unique<CountingStrategy>(o); });
  counting.properties = {{"periods_seen", "periods", "periods the strategy measured"},
                         {"never_set", "1", "declared and never reported: undefined"}};
  r.strategies.add(std::move(counting));
  auto still = make_plugin<Drift>(
      "still", "no drift, counted", Schema<StillOptions>{},
      [](const StillOptions&, const TrialContext& ctx) { return std::make_unique<StillDrift>(ctx); });
  r.drifts.add(make_plugin<Drift>(
      "mute", "no drift, no properties", Schema<StillOptions>{},
      [](const StillOptions&, const TrialContext& ctx) { return std::make_unique<MuteDrift>(ctx); }));
  still.properties = {{"advances", "periods", "periods the plant advanced"},
                      {"duration", "s", "the trial's simulated time"}};
  r.drifts.add(std::move(still));
  return r;
}

std::string config(const std::string& drift, bool undeclared = false) {
  return "experiment: props\nseed: 3\ntrials: 4\nperiods: 50\n"
         "scenario:\n  drift: {plant: " +
         drift +
         "}\n  targets: {plant: fixed}\n"
         "strategies:\n  - {strategy: counting" +
         std::string(undeclared ? ", undeclared: true" : "") +
         "}\n"
         "  - {strategy: hold}\n";
}

// Column `name` of every data row of a CSV.
std::vector<std::string> column(const fs::path& file, const std::string& name) {
  const auto c = test::csv_column(file, name);
  EXPECT_NE(c, std::vector<std::string>{"<missing>"}) << "no column " << name << " in " << file;
  return c;
}

int run(const Registry& reg, const test::TempDir& dir, const std::string& text, std::string& err_text) {
  test::write_text(dir / "c.yaml", text);
  RunCommand cmd;
  cmd.config = (dir / "c.yaml").string();
  cmd.out = (dir / "out").string();
  cmd.quiet = true;
  std::ostringstream out, err;
  const int status = run_command(cmd, reg, out, err);
  err_text = err.str();
  return status;
}

}  // namespace

TEST(Properties, DeclaredPropertiesReachTrialsSummaryAndManifest) {
  const Registry reg = test_registry();
  test::TempDir dir;
  std::string err;
  ASSERT_EQ(run(reg, dir, config("still"), err), 0) << err;
  const fs::path out = dir / "out";

  const auto strategy = column(out / "trials.csv", "strategy");
  const auto seen = column(out / "trials.csv", "strategy_periods_seen");
  const auto never = column(out / "trials.csv", "strategy_never_set");
  const auto advances = column(out / "trials.csv", "drift_advances");
  const auto duration = column(out / "trials.csv", "drift_duration");
  ASSERT_EQ(strategy.size(), 8u);
  for (std::size_t i = 0; i < strategy.size(); ++i) {
    EXPECT_EQ(advances[i], "50");                          // every trial's plant, whatever the strategy
    EXPECT_EQ(duration[i], fmt::format("{}", 50 * 1e-6));  // the plant's own product, shortest form
    if (strategy[i] == "counting") {
      EXPECT_EQ(seen[i], "50");
      EXPECT_EQ(never[i], "nan");  // declared, not reported: undefined
    } else {
      EXPECT_EQ(seen[i], "");  // hold declares nothing: not applicable
      EXPECT_EQ(never[i], "");
    }
  }
  const auto label = column(out / "summary.csv", "strategy");
  const auto mean = column(out / "summary.csv", "strategy_periods_seen_mean");
  const auto n = column(out / "summary.csv", "strategy_periods_seen_n");
  const auto never_n = column(out / "summary.csv", "strategy_never_set_n");
  const auto drift_sd = column(out / "summary.csv", "drift_advances_sd");
  ASSERT_EQ(label.size(), 2u);
  EXPECT_EQ(label[0], "counting");
  EXPECT_EQ(mean[0], "50");
  EXPECT_EQ(n[0], "4");
  EXPECT_EQ(never_n[0], "0");
  EXPECT_EQ(mean[1], "");
  EXPECT_EQ(drift_sd[0], "0");
  EXPECT_EQ(drift_sd[1], "0");

  const auto manifest = nlohmann::json::parse(test::read_text(out / "manifest.json"));
  EXPECT_EQ(manifest["properties"]["drift_duration"]["unit"], "s");
  EXPECT_EQ(manifest["properties"]["strategy_periods_seen"]["definition"], "periods the strategy measured");

  // A resumed run reads the properties back from the store: the same files.
  const std::string trials = test::read_text(out / "trials.csv"), summary = test::read_text(out / "summary.csv");
  ASSERT_EQ(run(reg, dir, config("still"), err), 0) << err;
  EXPECT_EQ(test::read_text(out / "trials.csv"), trials);
  EXPECT_EQ(test::read_text(out / "summary.csv"), summary);
}

TEST(Properties, WithoutDeclarationsTheOutputsHaveNoPropertyColumns) {
  const Registry reg = test_registry();
  test::TempDir dir;
  std::string err;
  ASSERT_EQ(run(reg, dir, config("mute"), err), 0) << err;
  const std::string header = test::read_text(dir / "out" / "trials.csv").substr(0, 4000);
  EXPECT_EQ(header.find("drift_"), std::string::npos);
  EXPECT_NE(header.find("strategy_periods_seen"), std::string::npos);
}

TEST(Properties, AnUndeclaredPropertyIsABrokenContract) {
  const Registry reg = test_registry();
  test::TempDir dir;
  std::string err;
  EXPECT_EQ(run(reg, dir, config("still", true), err), 1);
  EXPECT_NE(err.find("the strategy 'counting' reported the property 'surprise', which it does not declare"),
            std::string::npos)
      << err;
}

TEST(Properties, ABadPropertyNameIsRefusedAtRegistration) {
  Registry r;
  for (const char* bad : {"Bad", "has space", "", "dup"}) {
    auto p = make_plugin<Strategy>(
        "x", "x", Schema<CountingOptions>{},
        [](const CountingOptions& o, const TrialContext&) { return std::make_unique<CountingStrategy>(o); });
    p.properties = {{bad, "1", "?"}};
    if (std::string(bad) == "dup") p.properties.push_back({"dup", "1", "?"});
    try {
      r.strategies.add(std::move(p));
      FAIL() << "property name '" << bad << "' was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::internal);
      EXPECT_NE(std::string(e.what()).find("declares the property"), std::string::npos) << e.what();
    }
  }
}
