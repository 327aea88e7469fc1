// The format-neutral configuration tree (framework/config/tree.hpp): its scalars read
// exactly as yaml-cpp reads them, a tree built by hand (as a dictionary from another
// front end or a JSON file would be) configures a plugin the same way as YAML, and
// the YAML conversion refuses what would hide or explode a configuration.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/config/yaml_tree.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::vector<std::string> scalar_samples() {
  std::vector<std::string> s = {"0",     "1",      "-1",       "+1",
                                "1e3",   "1E-3",   ".5",       "5.",
                                "0x1F",  "010",    "1_000",    " 1",
                                "1 ",    "",       "-",        "+",
                                "e3",    "inf",    ".inf",     ".Inf",
                                ".INF",  "+.inf",  "-.inf",    "-.Inf",
                                ".nan",  ".NaN",   "nan",      "NaN",
                                "1e400", "-1e400", "4.9e-324", "true",
                                "True",  "TRUE",   "tRue",     "false",
                                "False", "yes",    "Yes",      "YES",
                                "no",    "NO",     "on",       "On",
                                "OFF",   "y",      "Y",        "n",
                                "N",     "1.0.0",  "0.1",      "6283.185307179586",
                                "1e-06", "12abc",  "abc",      "TrUe",
                                "oN",    "~"};
  // Random strings over the characters numbers and flags are made of (fixed seed).
  std::mt19937 rng(20161214);
  const std::string alphabet = "0123456789+-.eExXabfnoOtTuyYrRsSlL ";
  std::uniform_int_distribution<std::size_t> len(1, 8), pick(0, alphabet.size() - 1);
  for (int i = 0; i < 20000; ++i) {
    std::string x;
    for (std::size_t k = len(rng); k > 0; --k) x += alphabet[pick(rng)];
    s.push_back(x);
  }
  return s;
}

}  // namespace

TEST(Tree, ScalarsReadAsYamlCppReadsThem) {
  for (const std::string& text : scalar_samples()) {
    const YAML::Node node(text);
    double want_x = 0, got_x = 0;
    const bool want = YAML::convert<double>::decode(node, want_x);
    const bool got = scalar_to_double(Tree::Scalar(std::in_place_index<0>, text), got_x);
    ASSERT_EQ(got, want) << "'" << text << "'";
    if (want && std::isnan(want_x)) {
      EXPECT_TRUE(std::isnan(got_x)) << text;
    } else if (want) {
      EXPECT_EQ(got_x, want_x) << text;
    }
    bool want_b = false, got_b = false;
    const bool wb = YAML::convert<bool>::decode(node, want_b);
    const bool gb = scalar_to_flag(Tree::Scalar(std::in_place_index<0>, text), got_b);
    ASSERT_EQ(gb, wb) << "'" << text << "'";
    if (wb) {
      EXPECT_EQ(got_b, want_b) << text;
    }
  }
}

TEST(Tree, TypedScalarsReadAsTheirValue) {
  double x = 0;
  EXPECT_TRUE(scalar_to_double(Tree::number(0.25).scalar(), x));
  EXPECT_EQ(x, 0.25);
  EXPECT_TRUE(scalar_to_double(Tree::integer(-7).scalar(), x));
  EXPECT_EQ(x, -7.0);
  EXPECT_FALSE(scalar_to_double(Tree::flag(true).scalar(), x));
  bool b = false;
  EXPECT_TRUE(scalar_to_flag(Tree::flag(true).scalar(), b));
  EXPECT_TRUE(b);
  EXPECT_FALSE(scalar_to_flag(Tree::number(1.0).scalar(), b));
  EXPECT_EQ(Tree::number(0.1).text(), "0.1");
  EXPECT_EQ(Tree::number(6283.185307179586).text(), "6283.185307179586");
  EXPECT_EQ(Tree::integer(1000).text(), "1000");
  EXPECT_EQ(Tree::flag(false).text(), "false");
}

TEST(Tree, AHandBuiltTreeConfiguresAStrategyAsYamlDoes) {
  Tree dict = Tree::mapping();
  dict.add("eps", Tree::number(0.05)).add("m", Tree::integer(3)).add("stabilizer", Tree::text("spsa"));
  const Where w{"dict", "strategy"};
  const Built<Strategy> from_dict = registry().strategies.build("hybrid", dict, w);
  const Built<Strategy> from_yaml =
      registry().strategies.build("hybrid", parse_yaml("{eps: 0.05, m: 3, stabilizer: spsa}", "t.yaml"), w);
  EXPECT_EQ(to_json(from_dict.params).dump(), to_json(from_yaml.params).dump());
  EXPECT_EQ(to_json(from_dict.params)["eps"], 0.05);
  EXPECT_EQ(to_json(from_dict.params)["m"], 3);

  // The same checks, whatever the source: a typed value of the wrong kind, and a range.
  Tree wrong = Tree::mapping();
  wrong.add("m", Tree::flag(true));
  try {
    registry().strategies.build("hybrid", wrong, w);
    FAIL() << "a flag was taken for an integer";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "dict: strategy.m: expected an integer, got 'true'");
  }
  Tree negative = Tree::mapping();
  negative.add("eps", Tree::number(-1.0));
  EXPECT_THROW(registry().strategies.build("hybrid", negative, w), InputError);
}

TEST(Tree, JsonRoundTripKeepsTypes) {
  const nlohmann::json j = nlohmann::json::parse(R"({"a": 1, "b": 0.5, "c": "x", "d": [true, null], "e": {"f": -2}})");
  EXPECT_EQ(to_json(tree_from_json(j)), j);
}

TEST(Tree, YamlKeepsLinesAndColumns) {
  const Tree t = parse_yaml("a: 1\nb:\n  - x\n  - {c: 2}\n", "f.yaml");
  ASSERT_TRUE(t.is_mapping());
  ASSERT_NE(t.find("b"), nullptr);
  const Tree& b = *t.find("b");
  EXPECT_EQ(b[0].mark().line, 2);
  EXPECT_EQ(b[0].mark().column, 4);
  EXPECT_EQ(b[1].find("c")->text(), "2");
  EXPECT_EQ(b[1].find("c")->mark().line, 3);
}

TEST(Tree, SecondYamlDocumentIsRefused) {
  try {
    parse_yaml("a: 1\n---\nb: 2\n", "two.yaml");
    FAIL() << "a second document was ignored";
  } catch (const InputError& e) {
    // The second document starts at its "---" marker.
    EXPECT_NE(std::string(e.what()).find("two.yaml:2:1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("more than one YAML document"), std::string::npos) << e.what();
  }
}

TEST(Tree, AliasBombIsRefusedNotExpanded) {
  // Nine levels of nine aliases: 9^9 = 387 million values if expanded.
  std::string y = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    y += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) y += (k ? ", *a" : "*a") + std::to_string(i - 1);
    y += "]\n";
  }
  try {
    parse_yaml(y, "bomb.yaml");
    FAIL() << "the aliases were expanded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bomb.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("more than"), std::string::npos) << e.what();
  }
}

TEST(Tree, ManyKeysAreCheckedForDuplicatesQuickly) {
  std::string y;
  for (int i = 0; i < 20000; ++i) y += "k" + std::to_string(i) + ": 1\n";
  const Tree t = parse_yaml(y + "k17: 2\n", "keys.yaml");
  try {
    entries_of(t, Where{"keys.yaml", ""});
    FAIL() << "a repeated key passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k17: the key is given twice (first at line 18)"), std::string::npos)
        << e.what();
  }
}
