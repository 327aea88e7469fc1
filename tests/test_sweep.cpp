// Sweeps read in two passes (framework/config/sweep.hpp): discovery finds the axes by
// the identity of their list or range node, and each point substitutes its values
// into the trees and parses them plainly. These tests hold the identity, the
// substitution, the places that are not sweeps, and that every point parses exactly
// the values its axes name.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/schema.hpp"
#include "framework/config/sweep.hpp"
#include "framework/config/yaml_tree.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;
using poltrack::test::small_config;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

Tree list_of(std::vector<double> xs) {
  Tree t = Tree::sequence();
  for (double x : xs) t.push_back(Tree::number(x));
  return t;
}

std::string edit(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

}  // namespace

TEST(SweepIdentity, EveryListAndMapHasOneSharedByItsCopies) {
  const Tree a = list_of({1, 2}), b = list_of({1, 2});
  EXPECT_NE(a.id(), 0u);
  EXPECT_NE(a.id(), b.id()) << "equal content, distinct nodes";
  const Tree copy = a;
  EXPECT_EQ(copy.id(), a.id());
  EXPECT_NE(Tree::mapping().id(), Tree::mapping().id());
  EXPECT_EQ(Tree::number(1).id(), 0u);
  EXPECT_EQ(Tree::text("x").id(), 0u);
}

TEST(SweepAssignment, ReplacesOnlyTheAssignedNodeWhereverItsCopiesSit) {
  const Tree swept = list_of({1, 2, 3}), same_content = list_of({1, 2, 3});
  Tree inner = Tree::mapping();
  inner.add("x", swept);
  inner.add("y", same_content);
  Tree root = Tree::mapping();
  root.add("a", inner);
  root.add("b", swept);  // a copy of the same node
  const Tree out = assigned(root, {{swept.id(), Tree::number(2)}});
  ASSERT_TRUE(out.find("a") && out.find("b"));
  EXPECT_EQ(out.find("a")->find("x")->text(), "2");
  EXPECT_EQ(out.find("b")->text(), "2");
  ASSERT_TRUE(out.find("a")->find("y")->is_sequence()) << "a list of equal content is another node";
  EXPECT_EQ(out.find("a")->find("y")->size(), 3u);
  EXPECT_EQ(root.find("b")->size(), 3u) << "the source is left as it was";
}

TEST(SweepDiscovery, RecordsAListWhereAScalarIsReadAndParsesItsFirstValue) {
  const Tree n = list_of({0.5, 0.25});
  const Where w{"f.yaml", "x"};
  EXPECT_THROW(parse_number(n, w, any_finite()), InputError) << "no sweep without a discovery";
  const SweepDiscovery d;
  EXPECT_EQ(parse_number(n, w, any_finite()), 0.5);
  EXPECT_EQ(parse_number(n, w, any_finite()), 0.5) << "met twice, one axis";
  ASSERT_EQ(d.axes().size(), 1u);
  EXPECT_EQ(d.axes()[0].node, n.id());
  EXPECT_EQ(d.axes()[0].path, "x");
  EXPECT_EQ(d.axes()[0].texts, (std::vector<std::string>{"0.5", "0.25"}));
}

TEST(SweepDiscovery, ListsReadAsListsAreNotSweeps) {
  const SweepDiscovery d;
  Tree sop = Tree::sequence();
  sop.push_back(list_of({0, 1}));
  sop.push_back(Tree::number(0));
  sop.push_back(Tree::number(1));
  EXPECT_THROW(parse_sop(sop, Where{"f.yaml", "s"}), InputError);
  Tree numbers = Tree::sequence();
  numbers.push_back(list_of({1, 2}));
  EXPECT_THROW(parse_numbers(numbers, Where{"f.yaml", "v"}, any_finite()), InputError);
  EXPECT_TRUE(d.axes().empty());
  {
    const SweepDiscovery::Pause pause;
    EXPECT_EQ(SweepDiscovery::active(), nullptr);
    EXPECT_THROW(parse_number(list_of({1, 2}), Where{"f.yaml", "p"}, any_finite()), InputError);
  }
  EXPECT_EQ(SweepDiscovery::active(), &d);
}

TEST(SweepDiscovery, ValuesWrittenInAnotherUnitAreWrittenOutInTheOptionsUnit) {
  SweepDiscovery d;
  Tree n = Tree::sequence();
  n.push_back(Tree::text("2 ms"));
  n.push_back(Tree::text("0.5"));
  const Where w{"f.yaml", "t"};
  EXPECT_EQ(parse_quantity(n, w, any_finite(), "s"), 0.002);
  d.note_unit(n, "s", false);
  ASSERT_EQ(d.axes().size(), 1u);
  EXPECT_EQ(d.axes()[0].unit, "s");
  EXPECT_EQ(d.axes()[0].texts, (std::vector<std::string>{"0.002", "0.5"}));
}

// Two axes with the same values, one of them reached through a YAML alias: each is
// its own axis, and every point parses exactly the pair its axes name.
TEST(SweepPoints, EveryPointParsesTheValuesItsAxesName) {
  for (const bool alias : {false, true}) {
    std::string cfg = edit(small_config(2, 50), "polarimeter: {noise: 0}", "polarimeter: {noise: &v [0, 0.01, 0.02]}");
    cfg = edit(cfg, "error_sd: 0.1}", alias ? "error_sd: *v}" : "error_sd: [0, 0.01, 0.02]}");
    const ExperimentConfig c = parse_experiment(cfg, "sweep.yaml", registry());
    ASSERT_EQ(c.points.size(), 9u) << (alias ? "alias" : "lists");
    std::set<std::pair<double, double>> seen;
    for (const SweepPoint& p : c.points) {
      ASSERT_EQ(p.axes.size(), 2u);
      EXPECT_EQ(p.axes[0].axis, "polarimeter.noise");
      EXPECT_EQ(p.axes[1].axis, "calibration.error_sd");
      EXPECT_EQ(p.scenario.polarimeter.noise, std::stod(p.axes[0].value));
      EXPECT_EQ(p.scenario.calibration.error_sd, std::stod(p.axes[1].value));
      seen.emplace(p.scenario.polarimeter.noise, p.scenario.calibration.error_sd);
    }
    EXPECT_EQ(seen.size(), 9u) << "every combination once";
  }
}

// A sweep in the base scenario is an axis of each variant that keeps it, and none of a
// variant that sets the key itself.
TEST(SweepPoints, ABaseSweepIsAnAxisOfTheVariantsThatKeepIt) {
  std::string cfg = edit(small_config(2, 50), "polarimeter: {noise: 0}", "polarimeter: {noise: [0, 0.01]}");
  const auto at = cfg.find("strategies:");
  cfg = cfg.substr(0, at) +
        "variants:\n"
        "  - {name: keeps}\n"
        "  - {name: sets, scenario: {polarimeter: {noise: 0.03}}}\n" +
        cfg.substr(at);
  const ExperimentConfig c = parse_experiment(cfg, "variants.yaml", registry());
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[0].variant, "keeps");
  EXPECT_EQ(c.points[0].scenario.polarimeter.noise, 0.0);
  EXPECT_EQ(c.points[1].scenario.polarimeter.noise, 0.01);
  EXPECT_EQ(c.points[2].variant, "sets");
  EXPECT_TRUE(c.points[2].axes.empty());
  EXPECT_EQ(c.points[2].scenario.polarimeter.noise, 0.03);
}

// A strategy's own sweep multiplies the strategy; its values reach its options.
TEST(SweepPoints, AStrategySweepMakesOneStrategyPerValue) {
  const std::string cfg = edit(small_config(2, 50), "eps: 0.1}", "eps: {from: 0.05, to: 0.15, steps: 3}}");
  const ExperimentConfig c = parse_experiment(cfg, "strategies.yaml", registry());
  ASSERT_EQ(c.points.size(), 1u);
  std::vector<std::string> labels;
  for (const StrategySpec& s : c.points[0].strategies) labels.push_back(s.label);
  // The first strategy reads the true gradient: an oracle, named so in its label.
  EXPECT_EQ(labels, (std::vector<std::string>{"hybrid[oracle][eps=0.05]", "hybrid[oracle][eps=0.1]",
                                              "hybrid[oracle][eps=0.15]", "hybrid-measured"}));
  for (std::size_t k = 0; k < 3; ++k) {
    const StrategySpec& s = c.points[0].strategies[k];
    ASSERT_EQ(s.axes.size(), 1u);
    EXPECT_EQ(s.axes[0].param, "eps");
    EXPECT_EQ(s.built.params.find("eps")->text(), s.axes[0].value) << s.label;
  }
}
