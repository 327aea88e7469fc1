// Schema<Options>: one description of an options struct that parses it from a
// configuration tree (config/tree.hpp — whatever the source format: unknown keys,
// types, ranges, choices, required keys), lists it for `poltrack list` and the
// command line, and writes it back as a normalized tree for manifests.
//
//   struct HybridOptions { double eps = 0.1; };
//   Schema<HybridOptions> s;
//   s.number("eps", &HybridOptions::eps, "1", "switch to rotation above this chord", at_least(0));
//
// Options keep their defaults from the struct's member initializers. After all
// keys are applied, Options::validate(), if the struct has one (empty string =
// fine), checks relations between fields. A Schema is immutable after
// construction; thread-safe to use.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "framework/config/input_error.hpp"
#include "framework/config/sweep.hpp"
#include "framework/config/units.hpp"
#include "framework/core/range.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

// A mapping's entries as (key node, value node), so overlays keep line numbers.
// `layer` counts overlays: an entry from a variant outranks one from the base,
// also when the two spell the same option differently (noise vs noise_deg).
struct Entry {
  Tree first, second;
  int layer = 0;
};
using Entries = std::vector<Entry>;

// A key given twice is an error naming both places.
Entries entries_of(const Tree& map, const Where& where);

// base with every key of patch replacing or adding to it.
inline Entries overlay(Entries base, const Entries& patch) {
  int layer = 0;
  for (const auto& b : base) layer = std::max(layer, b.layer + 1);
  for (const auto& p : patch) {
    bool replaced = false;
    for (auto& b : base)
      if (b.first.text() == p.first.text()) {
        b = {p.first, p.second, layer};
        replaced = true;
      }
    if (!replaced) base.push_back({p.first, p.second, layer});
  }
  return base;
}

inline const Tree* find_entry(const Entries& e, std::string_view key) {
  for (const auto& x : e)
    if (x.first.text() == key) return &x.second;
  return nullptr;
}

// [s1, s2, s3] as a sequence of numbers.
Tree sop_tree(const Stokes& s);
// A normalized value as `poltrack list` shows defaults (JSON-like: 0.1, "sgd", [1, 0, 0]).
std::string describe_value(const Tree& t);

// One option as `poltrack list` and the command line see it.
struct ParamInfo {
  enum class Kind { number, integer, flag, text, choice, choices, sop, sops };
  std::string name, type, default_value, unit, doc;
  Kind kind = Kind::text;
  Range range;                       // numbers and integers, in the option's own unit
  std::vector<std::string> choices;  // choice and choices
  bool alias = false;                // another spelling (unit) of an earlier option
  bool required = false;
  bool default_flag = false;  // a flag's default
  std::string cli;            // its command-line name when not its own (e.g. metric for metrics)
  std::string plausible;      // the range a value is expected in ("" = any the type allows)
};

// Checks one value given as text (a command-line argument) as the schema would
// check it in a file: "" when it is fine, else what is wrong with it.
std::string check_value(const ParamInfo& p, const std::string& text);

// Parsing of single scalars with located errors.
double parse_number(const Tree& n, const Where& w, const Range& r);
std::int64_t parse_integer(const Tree& n, const Where& w, const Range& r);
// A number in `unit`, written plain or with any unit of its dimension (units.hpp);
// `r` is in `unit`. Outside `plausible` it is a warning (ConfigWarnings).
double parse_quantity(const Tree& n, const Where& w, const Range& r, std::string_view unit,
                      const std::optional<Plausible>& plausible = std::nullopt);
std::int64_t parse_integer_quantity(const Tree& n, const Where& w, const Range& r, std::string_view unit);
// "0.1745 (10 deg)"-style text of a plausible range, in `unit`.
std::string describe_plausible(const Plausible& p, std::string_view unit);
bool parse_flag(const Tree& n, const Where& w);
std::string parse_text(const Tree& n, const Where& w);
std::string parse_choice(const Tree& n, const Where& w, const std::vector<std::string>& choices);
Stokes parse_sop(const Tree& n, const Where& w);
std::vector<double> parse_numbers(const Tree& n, const Where& w, const Range& r);
// A non-empty list of SOPs.
std::vector<Stokes> parse_sops(const Tree& n, const Where& w);
// A name or a non-empty list of names, each one of `choices` (any name when there are none).
std::vector<std::string> parse_names(const Tree& n, const Where& w, const std::vector<std::string>& choices);

// Rejects keys outside `known` with a "did you mean".
void check_keys(const Entries& e, const std::vector<std::string>& known, const Where& w, std::string_view what);

template <class Opt>
class Schema {
 public:
  using Member = std::variant<double Opt::*, std::int64_t Opt::*, bool Opt::*, std::string Opt::*, Stokes Opt::*,
                              std::vector<Stokes> Opt::*, std::vector<std::string> Opt::*>;
  struct Field {
    std::string name;
    Member member;
    std::string unit;
    std::string doc;
    Range range;
    std::vector<std::string> choices;
    double scale = 1.0;  // value in the struct = value in the config * scale
    bool alias = false;  // another spelling (unit) of an earlier field; not written back
    bool required = false;
    std::string cli;  // command-line name, when not `name`
    std::optional<Plausible> plausible;

    Field(std::string n, Member m, std::string u, std::string d, Range r = any_finite())
        : name(std::move(n)), member(m), unit(std::move(u)), doc(std::move(d)), range(r) {}
  };

  Schema& number(std::string name, double Opt::*m, std::string unit, std::string doc, Range r = any_finite()) {
    return add({std::move(name), m, std::move(unit), std::move(doc), r});
  }
  // The same member in another unit: config value * scale is stored; the range is
  // stated in the alias's own unit.
  Schema& number_alias(std::string name, double Opt::*m, std::string unit, double scale, std::string doc,
                       Range r = any_finite()) {
    Field f{std::move(name), m, std::move(unit), std::move(doc), r};
    f.scale = scale;
    f.alias = true;
    return add(std::move(f));
  }
  Schema& integer(std::string name, std::int64_t Opt::*m, std::string unit, std::string doc, Range r = any_finite()) {
    return add({std::move(name), m, std::move(unit), std::move(doc), r});
  }
  Schema& flag(std::string name, bool Opt::*m, std::string doc) {
    return add({std::move(name), m, "", std::move(doc)});
  }
  Schema& choice(std::string name, std::string Opt::*m, std::vector<std::string> choices, std::string doc) {
    Field f{std::move(name), m, "", std::move(doc)};
    f.choices = std::move(choices);
    return add(std::move(f));
  }
  // A non-empty list of names, each one of `choices` (a single name is a list of one);
  // with no choices, any names (checked by the caller, e.g. against an experiment's metrics).
  Schema& choices(std::string name, std::vector<std::string> Opt::*m, std::vector<std::string> choices,
                  std::string doc) {
    Field f{std::move(name), m, "", std::move(doc)};
    f.choices = std::move(choices);
    return add(std::move(f));
  }
  Schema& text(std::string name, std::string Opt::*m, std::string doc) {
    return add({std::move(name), m, "", std::move(doc)});
  }
  Schema& sop(std::string name, Stokes Opt::*m, std::string doc) {
    return add({std::move(name), m, "", std::move(doc)});
  }
  Schema& sops(std::string name, std::vector<Stokes> Opt::*m, std::string doc) {
    return add({std::move(name), m, "", std::move(doc)});
  }
  // The option's name on the command line, when not its own.
  Schema& cli_name(std::string_view name, std::string cli) {
    for (auto& f : fields_)
      if (f.name == name) f.cli = cli;
    return *this;
  }
  // Values of `name` outside [lo, hi] (in its own unit) are allowed but warned of,
  // naming `meant_unit` as the likely mistake ("did you mean 1 deg?").
  Schema& plausible(std::string_view name, double lo, double hi, std::string_view meant_unit = "") {
    for (auto& f : fields_)
      if (f.name == name) f.plausible = Plausible{lo, hi, meant_unit};
    return *this;
  }
  Schema& require(std::string_view name) {
    for (auto& f : fields_)
      if (f.name == name) f.required = true;
    return *this;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& f : fields_) out.push_back(f.name);
    return out;
  }

  // Applies every entry to `opt`; `what` names the section in messages. With
  // `partial` (values that overlay a complete section, e.g. from the command line)
  // required keys may be missing.
  void apply(const Entries& entries, const Where& where, const Mark& section, Opt& opt, std::string_view what,
             const std::vector<std::string>& also_known = {}, bool partial = false) const {
    std::vector<std::string> known = names();
    for (const auto& k : also_known)
      if (std::find(known.begin(), known.end(), k) == known.end()) known.push_back(k);
    check_keys(entries, known, where, what);
    std::vector<std::pair<const Field*, int>> seen;  // field set, and from which layer
    for (const auto& [k, v, layer] : entries) {
      const Field* f = field(k.text());
      if (!f) continue;  // one of also_known, handled by the caller
      const Where w = where.child(f->name);
      bool outranked = false;
      for (const auto& [s, s_layer] : seen)
        if (s->member == f->member) {
          if (s_layer == layer) w.fail(k, fmt::format("sets the same value as '{}'", s->name));
          outranked = outranked || s_layer > layer;
        }
      if (outranked) continue;
      seen.emplace_back(f, layer);
      set(*f, v, w, opt);
    }
    for (const auto& f : fields_)
      if (f.required && !partial && !find_entry(entries, f.name))
        where.child(f.name).fail(section, fmt::format("missing required key in {}", what));
    if constexpr (requires(const Opt& x) { x.validate(); })
      if (const std::string err = opt.validate(); !err.empty()) where.fail(section, err);
  }

  std::vector<ParamInfo> describe() const {
    const Opt defaults{};
    std::vector<ParamInfo> out;
    for (const auto& f : fields_) {
      const Tree default_value = tree_of(f, defaults);
      ParamInfo p;
      p.name = f.name;
      p.type = type_name(f);
      p.default_value = f.alias ? "-" : f.required ? "(required)" : describe_value(default_value);
      p.unit = f.unit;
      p.doc = f.doc;
      p.kind = kind_of(f);
      p.range = f.range;
      p.choices = f.choices;
      p.alias = f.alias;
      p.required = f.required;
      p.cli = f.cli;
      if (f.plausible) p.plausible = describe_plausible(*f.plausible, f.unit);
      if (const bool* b = std::get_if<bool>(&default_value.scalar()); b && p.kind == ParamInfo::Kind::flag)
        p.default_flag = *b;
      if (!f.choices.empty())
        p.type =
            (std::holds_alternative<std::vector<std::string> Opt::*>(f.member) ? "list, each one of " : "one of ") +
            join_names(f.choices);
      if (f.range.describe() != "finite" && (p.type == "number" || p.type == "integer"))
        p.type += ", " + f.range.describe();
      out.push_back(std::move(p));
    }
    return out;
  }

  // The options as a normalized tree: every field but aliases, typed.
  Tree to_tree(const Opt& o) const {
    Tree t = Tree::mapping();
    for (const auto& f : fields_)
      if (!f.alias) t.add(f.name, tree_of(f, o));
    return t;
  }

 private:
  Schema& add(Field f) {
    fields_.push_back(std::move(f));
    return *this;
  }
  const Field* field(std::string_view name) const {
    for (const auto& f : fields_)
      if (f.name == name) return &f;
    return nullptr;
  }

  static ParamInfo::Kind kind_of(const Field& f) {
    using K = ParamInfo::Kind;
    return std::visit(
        [&f](auto m) -> K {
          using T = std::remove_reference_t<decltype(std::declval<Opt>().*m)>;
          if constexpr (std::is_same_v<T, double>)
            return K::number;
          else if constexpr (std::is_same_v<T, std::int64_t>)
            return K::integer;
          else if constexpr (std::is_same_v<T, bool>)
            return K::flag;
          else if constexpr (std::is_same_v<T, std::string>)
            return f.choices.empty() ? K::text : K::choice;
          else if constexpr (std::is_same_v<T, Stokes>)
            return K::sop;
          else if constexpr (std::is_same_v<T, std::vector<std::string>>)
            return K::choices;
          else
            return K::sops;
        },
        f.member);
  }

  static std::string type_name(const Field& f) {
    return std::visit(
        [](auto m) -> std::string {
          using T = std::remove_reference_t<decltype(std::declval<Opt>().*m)>;
          if constexpr (std::is_same_v<T, double>)
            return "number";
          else if constexpr (std::is_same_v<T, std::int64_t>)
            return "integer";
          else if constexpr (std::is_same_v<T, bool>)
            return "boolean";
          else if constexpr (std::is_same_v<T, std::string>)
            return "text";
          else if constexpr (std::is_same_v<T, Stokes>)
            return "SOP [s1, s2, s3]";
          else if constexpr (std::is_same_v<T, std::vector<std::string>>)
            return "list of names";
          else
            return "list of SOPs";
        },
        f.member);
  }

  static Tree tree_of(const Field& f, const Opt& o) {
    return std::visit(
        [&o](auto m) -> Tree {
          const auto& x = o.*m;
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, Stokes>)
            return sop_tree(x);
          else if constexpr (std::is_same_v<T, std::vector<Stokes>>) {
            Tree a = Tree::sequence();
            for (const auto& s : x) a.push_back(sop_tree(s));
            return a;
          } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
            Tree a = Tree::sequence();
            for (const auto& s : x) a.push_back(Tree::text(s));
            return a;
          } else if constexpr (std::is_same_v<T, double>)
            return Tree::number(x);
          else if constexpr (std::is_same_v<T, std::int64_t>)
            return Tree::integer(x);
          else if constexpr (std::is_same_v<T, bool>)
            return Tree::flag(x);
          else
            return Tree::text(x);
        },
        f.member);
  }

  static void read(double& x, const Field& f, const Tree& v, const Where& w) {
    x = parse_quantity(v, w, f.range, f.unit, f.plausible) * f.scale;
  }
  static void read(std::int64_t& x, const Field& f, const Tree& v, const Where& w) {
    x = parse_integer_quantity(v, w, f.range, f.unit);
  }
  static void read(bool& x, const Field&, const Tree& v, const Where& w) { x = parse_flag(v, w); }
  static void read(Stokes& x, const Field&, const Tree& v, const Where& w) { x = parse_sop(v, w); }
  static void read(std::vector<Stokes>& x, const Field&, const Tree& v, const Where& w) { x = parse_sops(v, w); }
  static void read(std::vector<std::string>& x, const Field& f, const Tree& v, const Where& w) {
    x = parse_names(v, w, f.choices);
  }
  static void read(std::string& x, const Field& f, const Tree& v, const Where& w) {
    x = f.choices.empty() ? parse_text(v, w) : parse_choice(v, w, f.choices);
  }

  static void set(const Field& f, const Tree& v, const Where& w, Opt& o) {
    std::visit([&](auto m) { read(o.*m, f, v, w); }, f.member);
    // An axis's unit, for outputs (after parsing: discovery creates the axis).
    const bool integer = std::holds_alternative<std::int64_t Opt::*>(f.member);
    if (SweepDiscovery* d = SweepDiscovery::active(); d && (integer || std::holds_alternative<double Opt::*>(f.member)))
      d->note_unit(v, f.unit, integer);
  }

  std::vector<Field> fields_;
};

// The schema of an options struct that describes its own fields beside itself
// (`template <class S> static void describe(S&)`, calling this class's builders).
template <class Opt>
const Schema<Opt>& schema_of() {
  static const Schema<Opt> s = [] {
    Schema<Opt> x;
    Opt::describe(x);
    return x;
  }();
  return s;
}

}  // namespace poltrack
