#include "framework/config/schema.hpp"

#include <numbers>
#include <unordered_map>

#include "framework/config/sweep.hpp"
#include "framework/config/tree_json.hpp"

namespace poltrack {

Entries entries_of(const Tree& map, const Where& where) {
  Entries out;
  if (!map.defined() || map.is_null()) return out;
  if (!map.is_mapping()) where.fail(map, "expected a mapping of keys to values");
  out.reserve(map.size());
  std::unordered_map<std::string, std::size_t> first;  // key text -> entry
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Tree& k = map.key(i);
    if (k.is_scalar()) {
      const auto [it, fresh] = first.emplace(k.text(), i);
      if (!fresh)
        where.child(k.text()).fail(
            k, fmt::format("the key is given twice (first at line {})", map.key(it->second).mark().line + 1));
    }
    out.push_back({k, map[i], 0});
  }
  return out;
}

Tree sop_tree(const Stokes& s) {
  Tree t = Tree::sequence();
  for (int i = 0; i < 3; ++i) t.push_back(Tree::number(s[i]));
  return t;
}

std::string describe_value(const Tree& t) {
  return to_json(t).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string check_value(const ParamInfo& p, const std::string& text) {
  using K = ParamInfo::Kind;
  const Tree v = Tree::text(text);
  const Where w{"", ""};
  try {
    switch (p.kind) {
      case K::number:
        parse_quantity(v, w, p.range, p.unit);
        break;
      case K::integer:
        parse_integer_quantity(v, w, p.range, p.unit);
        break;
      case K::flag:
        parse_flag(v, w);
        break;
      case K::choice:
      case K::choices:
        if (!p.choices.empty()) parse_choice(v, w, p.choices);
        break;
      case K::text:
        break;
      case K::sop:
      case K::sops:
        return "an SOP cannot be given on the command line";
    }
  } catch (const InputError& e) {
    // Where{"", ""} puts ": " before the message.
    const std::string m = e.what();
    return m.rfind(": ", 0) == 0 ? m.substr(2) : m;
  }
  return "";
}

namespace {

// The scalar to parse at `n`: while sweeps are discovered, a list's or range's first
// value. `mark` tells where errors about it point.
Tree resolve(const Tree& n, const Where& w, std::string_view expected, Mark& mark) {
  mark = n.defined() ? n.mark() : Mark{};
  if (!n.defined() || n.is_null()) w.fail(mark, fmt::format("missing value: expected {}", expected));
  if (n.is_scalar()) return n;
  if (SweepDiscovery* d = SweepDiscovery::active(); d && is_sweep(n)) return d->first_value(n, w, mark);
  if (is_sweep(n)) w.fail(mark, fmt::format("expected {}; this value cannot be swept (a list or range)", expected));
  w.fail(mark, fmt::format("expected {}", expected));
}

}  // namespace

double parse_number(const Tree& node, const Where& w, const Range& r) {
  Mark at;
  const Tree n = resolve(node, w, "a number", at);
  double x;
  if (!scalar_to_double(n.scalar(), x)) w.fail(at, fmt::format("expected a number, got '{}'", n.text()));
  if (!std::isfinite(x)) w.fail(at, fmt::format("must be finite, got '{}'", n.text()));
  if (!r.contains(x)) w.fail(at, fmt::format("must be {}, got {}", r.describe(), n.text()));
  return x;
}

namespace {

// The value of `n` in `unit`: its plain number, or its number times the factor of the
// unit it is written in. `written` tells which.
double quantity_of(const Tree& n, const Mark& at, const Where& w, std::string_view unit, std::string_view expected,
                   bool& written) {
  double x;
  written = false;
  if (scalar_to_double(n.scalar(), x)) return x;
  const std::optional<WrittenQuantity> q = split_quantity(n.text());
  const std::vector<UnitFactor> units = units_for(unit);
  if (!q || units.empty())
    w.fail(at, units.size() <= 1 ? fmt::format("expected {}, got '{}'", expected, n.text())
                                 : fmt::format("expected {}, plain (in {}) or with a unit ({}), got '{}'", expected,
                                               unit, accepted_units(unit), n.text()));
  if (const std::optional<double> f = factor_to(unit, q->unit)) {
    written = true;
    return q->number * *f;
  }
  w.fail(at, fmt::format("unknown unit '{}' for a value in {}; accepted: {}", q->unit, unit, accepted_units(unit)));
}

void warn_if_implausible(double x, const Tree& n, const Mark& at, const Where& w, std::string_view unit,
                         const Plausible& p) {
  if (x >= p.lo && x <= p.hi) return;
  std::string hint;
  if (!p.meant_unit.empty()) {
    double plain;
    if (scalar_to_double(n.scalar(), plain)) hint = fmt::format("; did you mean {} {}?", n.text(), p.meant_unit);
  }
  ConfigWarnings::add(w.located(at, fmt::format("{} {} is outside the plausible range {}{}", fmt::format("{:g}", x),
                                                unit, describe_plausible(p, unit), hint)));
}

}  // namespace

double parse_quantity(const Tree& node, const Where& w, const Range& r, std::string_view unit,
                      const std::optional<Plausible>& plausible) {
  Mark at;
  const Tree n = resolve(node, w, "a number", at);
  bool written = false;
  const double x = quantity_of(n, at, w, unit, "a number", written);
  if (!std::isfinite(x)) w.fail(at, fmt::format("must be finite, got '{}'", n.text()));
  if (!r.contains(x))
    w.fail(at, written ? fmt::format("must be {} (in {}), got {} = {:g} {}", r.describe(), unit, n.text(), x, unit)
                       : fmt::format("must be {}, got {}", r.describe(), n.text()));
  if (plausible) warn_if_implausible(x, n, at, w, unit, *plausible);
  // Beyond pi/2 rad a period the samples no longer show the motion (it aliases above pi)
  // and a held setting is a quarter turn off by the hold's end.
  if (const double T = ConfigWarnings::period(); unit == "rad/s" && T > 0.0 && std::abs(x) * T > std::numbers::pi / 2.0)
    ConfigWarnings::add(w.located(at, fmt::format("{:g} rad/s turns the SOP by {:.3g} rad in a loop period of {:g} s: "
                                                  "above pi/2 per period its sampled metrics alias",
                                                  x, std::abs(x) * T, T)));
  return x;
}

std::int64_t parse_integer_quantity(const Tree& node, const Where& w, const Range& r, std::string_view unit) {
  Mark at;
  const Tree n = resolve(node, w, "an integer", at);
  bool written = false;
  const double x = quantity_of(n, at, w, unit, "an integer", written);
  if (!std::isfinite(x) || x != std::floor(x) || std::abs(x) > 9.007199254740992e15)
    w.fail(at, fmt::format("expected an integer, got '{}'", n.text()));
  if (!r.contains(x)) w.fail(at, fmt::format("must be {}, got {}", r.describe(), n.text()));
  return static_cast<std::int64_t>(x);
}

std::string describe_plausible(const Plausible& p, std::string_view unit) {
  const std::string u = unit.empty() || unit == "1" ? "" : " " + std::string(unit);
  if (p.lo <= 0.0 && p.lo >= 0.0) return fmt::format("<= {:g}{}", p.hi, u);
  return fmt::format("{:g} to {:g}{}", p.lo, p.hi, u);
}

std::int64_t parse_integer(const Tree& node, const Where& w, const Range& r) {
  Mark at;
  const Tree n = resolve(node, w, "an integer", at);
  double x;
  if (!scalar_to_double(n.scalar(), x) || !std::isfinite(x) || x != std::floor(x) || std::abs(x) > 9.007199254740992e15)
    w.fail(at, fmt::format("expected an integer, got '{}'", n.text()));
  if (!r.contains(x)) w.fail(at, fmt::format("must be {}, got {}", r.describe(), n.text()));
  return static_cast<std::int64_t>(x);
}

bool parse_flag(const Tree& node, const Where& w) {
  Mark at;
  const Tree n = resolve(node, w, "true or false", at);
  bool b;
  if (!scalar_to_flag(n.scalar(), b)) w.fail(at, fmt::format("expected true or false, got '{}'", n.text()));
  return b;
}

std::string parse_text(const Tree& node, const Where& w) {
  Mark at;
  return resolve(node, w, "a text value", at).text();
}

std::string parse_choice(const Tree& node, const Where& w, const std::vector<std::string>& choices) {
  Mark at;
  const std::string x = resolve(node, w, "a text value", at).text();
  if (std::find(choices.begin(), choices.end(), x) == choices.end()) {
    const std::string near = closest_name(x, choices);
    w.fail(at, fmt::format("unknown value '{}'{}; valid: {}", x, near.empty() ? "" : " (did you mean '" + near + "'?)",
                           join_names(choices)));
  }
  return x;
}

Stokes parse_sop(const Tree& n, const Where& w) {
  if (!n.is_sequence() || n.size() != 3) w.fail(n, "expected an SOP [s1, s2, s3]");
  Stokes s;
  const SweepDiscovery::Pause components;  // an SOP's components are not sweeps
  for (int i = 0; i < 3; ++i) s[i] = parse_number(n[i], w.index(static_cast<std::size_t>(i)), any_finite());
  const double norm = s.norm();
  if (!(norm > 1e-9)) w.fail(n, "an SOP must have non-zero length");
  if (std::abs(norm - 1.0) > 1e-3)
    w.fail(n, fmt::format("an SOP must be a unit Stokes vector, its length is {}", norm));
  return s / norm;
}

std::vector<double> parse_numbers(const Tree& n, const Where& w, const Range& r) {
  if (!n.is_sequence()) w.fail(n, "expected a list of numbers");
  std::vector<double> out;
  const SweepDiscovery::Pause items;  // a list read as a list
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(parse_number(n[i], w.index(i), r));
  return out;
}

std::vector<Stokes> parse_sops(const Tree& n, const Where& w) {
  if (!n.is_sequence() || n.size() == 0) w.fail(n, "expected a non-empty list of SOPs [s1, s2, s3]");
  std::vector<Stokes> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(parse_sop(n[i], w.index(i)));
  return out;
}

std::vector<std::string> parse_names(const Tree& n, const Where& w, const std::vector<std::string>& choices) {
  const SweepDiscovery::Pause names;  // a list of names is read as a list
  const auto name = [&choices](const Tree& x, const Where& at) {
    return choices.empty() ? parse_text(x, at) : parse_choice(x, at, choices);
  };
  if (n.is_scalar()) return {name(n, w)};
  if (!n.is_sequence() || n.size() == 0) w.fail(n, "expected a name or a non-empty list of names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(name(n[i], w.index(i)));
  return out;
}

void check_keys(const Entries& e, const std::vector<std::string>& known, const Where& w, std::string_view what) {
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Tree& k = e[i].first;
    if (!k.is_scalar()) w.fail(k, "keys must be plain names");
    const std::string& name = k.text();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      if (known.empty()) w.child(name).fail(k, fmt::format("unknown key: {} takes no parameters", what));
      const std::string near = closest_name(name, known);
      w.child(name).fail(k, fmt::format("unknown key in {}{}; valid keys: {}", what,
                                        near.empty() ? "" : " (did you mean '" + near + "'?)", join_names(known)));
    }
  }
}

}  // namespace poltrack
