// The columns of the tables poltrack writes (framework/format/columns.hpp): names
// formed as outputs spell them, one list per table with no name twice, and a trace
// written by the engine read back by render through the same names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "framework/engine/traces.hpp"
#include "framework/format/columns.hpp"
#include "render/trace_file.hpp"

using namespace poltrack;
namespace fs = std::filesystem;

TEST(Columns, NamesAreFormedAsTheOutputsSpellThem) {
  EXPECT_EQ(columns::estimate("v_pi", 2), "est_v_pi_s2");
  EXPECT_EQ(columns::of("chord_mean", columns::ci95_lo), "chord_mean_ci95_lo");
  EXPECT_EQ(columns::pooled("track_angle", "p999"), "pooled_track_angle_p999");
  EXPECT_EQ(columns::trace::sop(columns::trace::target, 3), "target3");
  EXPECT_EQ(columns::join(columns::kPointKeys), "variant,point");
  EXPECT_EQ(columns::join(columns::kStrategy, true), ",strategy,strategy_name,oracle");
  EXPECT_EQ(columns::join(std::vector<std::string>{}, true), "");
}

TEST(Columns, NoTableNamesAColumnTwice) {
  for (int stages : {0, 1, 4}) {
    const std::vector<std::string> t = columns::trace::all(stages);
    EXPECT_EQ(std::set<std::string>(t.begin(), t.end()).size(), t.size()) << stages;
    EXPECT_EQ(t.size(), 2u + 12u + 2u * static_cast<std::size_t>(stages) + 6u);
  }
  std::set<std::string_view> results(columns::kPointKeys.begin(), columns::kPointKeys.end());
  results.insert(columns::kStrategy.begin(), columns::kStrategy.end());
  results.insert(columns::kTrial.begin(), columns::kTrial.end());
  EXPECT_EQ(results.size(), 7u) << "keys, strategy and trial columns are distinct";
  std::set<std::string_view> ert(columns::kErt.begin(), columns::kErt.end());
  EXPECT_EQ(ert.size(), columns::kErt.size());
  std::set<std::string_view> cmp(columns::kComparison.begin(), columns::kComparison.end());
  EXPECT_EQ(cmp.size(), columns::kComparison.size());
}

// Random rows (fixed seed) through the engine's writer and render's reader.
TEST(Columns, ATraceWrittenByTheEngineReadsBackInRender) {
  std::mt19937 rng(31);
  std::normal_distribution<double> g;
  const auto sop = [&] { return Stokes(g(rng), g(rng), g(rng)).normalized(); };
  std::vector<TraceRow> rows;
  for (int k = 0; k < 20; ++k) {
    TraceRow r;
    r.period = k;
    r.s_in = sop();
    r.s_out = sop();
    r.meas = sop();
    r.target = sop();
    r.applied = Voltages::zeros(2);
    r.chord = (r.s_out - r.target).norm();
    r.phase = k % 2 ? Phase::sgd : Phase::rotation;
    rows.push_back(r);
  }
  const fs::path file = fs::temp_directory_path() / "poltrack_columns_trace.csv";
  {
    std::ofstream out(file);
    write_trace_csv(out, rows, 1e-6, true);
  }
  std::ifstream in(file);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, columns::join(columns::trace::all(2)));
  const render::TraceFile t = render::read_trace(file);
  fs::remove(file);
  ASSERT_EQ(t.period.size(), rows.size());
  EXPECT_TRUE(t.oracle);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(t.period[k], rows[k].period);
    EXPECT_DOUBLE_EQ(t.t_s[k], 1e-6 * static_cast<double>(k));
    EXPECT_EQ(t.chord[k], rows[k].chord);
    EXPECT_EQ(t.s_in[k], rows[k].s_in);
    EXPECT_EQ(t.target[k], rows[k].target);
    EXPECT_EQ(t.phase[k], std::string(phase_name(rows[k].phase)));
  }
}
