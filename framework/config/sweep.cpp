#include "framework/config/sweep.hpp"

#include "framework/config/units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "framework/config/schema.hpp"

namespace poltrack {

bool is_sweep(const Tree& n) {
  if (n.is_sequence()) return true;
  if (!n.is_mapping()) return false;
  return n.find("from") || n.find("to") || n.find("steps");
}

namespace {

// Value i of a range. The linear step divides last, so integer endpoints give
// exact integers wherever the range meets one; a log range between integers is
// snapped to an integer it misses by rounding only (1e-12 relative).
double range_value(double from, double to, std::int64_t steps, std::int64_t i, bool log) {
  if (i == 0 || steps == 1) return from;
  if (i == steps - 1) return to;
  const double k = static_cast<double>(i), n = static_cast<double>(steps - 1);
  if (!log) return from + (k * (to - from)) / n;
  const double x = from * std::pow(to / from, k / n);
  const double r = std::round(x);
  const bool integral_ends = from == std::round(from) && to == std::round(to);
  return integral_ends && std::abs(x - r) <= 1e-12 * std::abs(x) ? r : x;
}

// The values of a sweep list, each a single value.
void read_list(const Tree& n, const Where& w, SweepAxis& a) {
  if (n.size() == 0) w.fail(n, "an empty list: a sweep needs at least one value");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Tree v = n[i];
    if (!v.is_scalar()) w.index(i).fail(v, "a sweep list holds single values");
    a.values.push_back(v);
    a.texts.push_back(v.text());
  }
}

// A range {from, to, steps, scale} as written: its ends may carry a unit, the same for
// both, and each value is then written with it for the option's schema to read.
struct WrittenRange {
  double from = 0.0, to = 0.0;
  std::int64_t steps = 1;
  std::string scale = "linear", unit;
};

const Tree* required_key(const Entries& e, const Tree& n, const Where& w, const char* key) {
  const Tree* x = find_entry(e, key);
  if (!x) w.child(key).fail(n, "missing required key in a range {from, to, steps, scale}");
  return x;
}

// One end of a range; `unit` is the unit of the ends read before ("" for none).
double range_end(const Entries& e, const Tree& n, const Where& w, const char* key, std::string& unit) {
  const Tree* x = required_key(e, n, w, key);
  const bool to = std::string_view(key) == "to";
  const std::optional<WrittenQuantity> q = x->is_scalar() ? split_quantity(x->text()) : std::nullopt;
  if (to && (q ? q->unit : std::string()) != unit)
    w.child(key).fail(
        *x, fmt::format("give from and to in one unit (from is in '{}')", unit.empty() ? "its option's unit" : unit));
  if (!q) return parse_number(*x, w.child(key), any_finite());
  unit = q->unit;
  return q->number;
}

WrittenRange read_range(const Tree& n, const Where& w) {
  const Entries e = entries_of(n, w);
  check_keys(e, {"from", "to", "steps", "scale"}, w, "a range");
  WrittenRange r;
  r.from = range_end(e, n, w, "from", r.unit);
  r.to = range_end(e, n, w, "to", r.unit);
  r.steps = parse_integer(*required_key(e, n, w, "steps"), w.child("steps"), between(1, 100000));
  if (const Tree* s = find_entry(e, "scale")) {
    r.scale = parse_text(*s, w.child("scale"));
    if (r.scale != "linear" && r.scale != "log")
      w.child("scale").fail(*s, fmt::format("unknown value '{}'; valid: linear, log", r.scale));
    if (r.scale == "log" && !(r.from > 0 && r.to > 0))
      w.child("scale").fail(*s, "a log range needs from > 0 and to > 0");
  }
  return r;
}

SweepAxis make_axis(const Tree& n, const Where& w) {
  SweepAxis a;
  a.path = w.path;
  a.node = n.id();
  a.mark = n.mark();
  const SweepDiscovery::Pause own_keys;  // a range's own keys are not sweeps
  if (n.is_sequence()) {
    read_list(n, w, a);
    return a;
  }
  const WrittenRange r = read_range(n, w);
  a.scale = r.scale;
  for (std::int64_t i = 0; i < r.steps; ++i) {
    const double v = range_value(r.from, r.to, r.steps, i, r.scale == "log");
    const std::string text = r.unit.empty() ? fmt::format("{}", v) : fmt::format("{} {}", v, r.unit);
    a.values.push_back(Tree::text(text, a.mark));
    a.texts.push_back(text);
  }
  return a;
}

}  // namespace

namespace {
thread_local SweepDiscovery* active_discovery = nullptr;
}  // namespace

SweepDiscovery::SweepDiscovery() : outer_(active_discovery) { active_discovery = this; }
SweepDiscovery::~SweepDiscovery() { active_discovery = outer_; }
SweepDiscovery* SweepDiscovery::active() { return active_discovery; }

SweepDiscovery::Pause::Pause() : paused_(active_discovery) { active_discovery = nullptr; }
SweepDiscovery::Pause::~Pause() { active_discovery = paused_; }

Tree SweepDiscovery::first_value(const Tree& n, const Where& w, Mark& mark) {
  auto axis = std::find_if(axes_.begin(), axes_.end(), [&](const SweepAxis& a) { return a.node == n.id(); });
  if (axis == axes_.end()) {
    axes_.push_back(make_axis(n, w));
    axis = axes_.end() - 1;
  }
  const Tree& v = axis->values.front();
  mark = v.mark().known() ? v.mark() : axis->mark;
  return v;
}

namespace {

// `text` in `unit` when it is written with another unit of its dimension, else nullopt.
std::optional<double> in_own_unit(const Tree& value, const std::string& unit) {
  double plain;
  if (scalar_to_double(value.scalar(), plain)) return std::nullopt;
  const std::optional<WrittenQuantity> q = split_quantity(value.text());
  if (!q) return std::nullopt;
  const std::optional<double> f = factor_to(unit, q->unit);
  return f ? std::optional<double>(q->number * *f) : std::nullopt;
}

}  // namespace

void SweepDiscovery::note_unit(const Tree& n, const std::string& unit, bool integer) {
  for (SweepAxis& a : axes_) {
    if (a.node != n.id()) continue;
    a.unit = unit;
    for (std::size_t i = 0; i < a.values.size(); ++i)
      if (const std::optional<double> x = in_own_unit(a.values[i], unit))
        a.texts[i] = integer ? fmt::format("{}", static_cast<std::int64_t>(*x)) : fmt::format("{}", *x);
  }
}

std::size_t combinations(const std::vector<SweepAxis>& axes) {
  // Saturates instead of wrapping, so a limit check on the result is never fooled.
  std::size_t n = 1;
  for (const auto& a : axes) {
    const std::size_t m = a.values.size();
    n = m != 0 && n > std::numeric_limits<std::size_t>::max() / m ? std::numeric_limits<std::size_t>::max() : n * m;
  }
  return n;
}

std::vector<std::size_t> combination(const std::vector<SweepAxis>& axes, std::size_t k) {
  std::vector<std::size_t> c(axes.size());
  for (std::size_t i = axes.size(); i-- > 0;) {
    c[i] = k % axes[i].values.size();
    k /= axes[i].values.size();
  }
  return c;
}

std::vector<SweepAssignment> assignments(const std::vector<SweepAxis>& axes, const std::vector<std::size_t>& choice) {
  std::vector<SweepAssignment> out;
  for (std::size_t i = 0; i < axes.size(); ++i) out.push_back({axes[i].node, axes[i].values[choice[i]]});
  return out;
}

Tree assigned(const Tree& t, const std::vector<SweepAssignment>& values) {
  if (t.is_scalar() || !t.defined() || t.is_null()) return t;
  for (const SweepAssignment& a : values)
    if (a.node == t.id()) return a.value;
  Tree out = t.is_sequence() ? Tree::sequence(t.mark()) : Tree::mapping(t.mark());
  for (std::size_t i = 0; i < t.size(); ++i)
    t.is_sequence() ? out.push_back(assigned(t[i], values)) : out.add(t.key(i), assigned(t[i], values));
  return out;
}

Entries assigned(const Entries& entries, const std::vector<SweepAssignment>& values) {
  Entries out = entries;
  for (Entry& e : out) e.second = assigned(e.second, values);
  return out;
}

}  // namespace poltrack
