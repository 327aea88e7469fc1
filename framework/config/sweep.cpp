#include "framework/config/sweep.hpp"

#include "framework/config/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "framework/config/schema.hpp"

namespace poltrack {

bool SweepContext::is_sweep(const Tree& n) {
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

SweepAxis make_axis(const Tree& n, const Where& w) {
  SweepAxis a;
  a.path = w.path;
  a.mark = n.mark();
  const Where plain{w.file, w.path};  // the range's own keys are not sweepable
  if (n.is_sequence()) {
    if (n.size() == 0) w.fail(n, "an empty list: a sweep needs at least one value");
    for (std::size_t i = 0; i < n.size(); ++i) {
      const Tree v = n[i];
      if (!v.is_scalar()) plain.index(i).fail(v, "a sweep list holds single values");
      a.values.push_back(v);
      a.texts.push_back(v.text());
    }
    return a;
  }
  const Entries e = entries_of(n, plain);
  check_keys(e, {"from", "to", "steps", "scale"}, plain, "a range");
  auto need = [&](const char* key) -> const Tree& {
    const Tree* x = find_entry(e, key);
    if (!x) plain.child(key).fail(n, "missing required key in a range {from, to, steps, scale}");
    return *x;
  };
  // The ends may carry a unit, the same for both: each value is then written with it,
  // for the option's schema to read (and to record in its own unit).
  std::string unit;
  const auto end = [&](const char* key) {
    const Tree& x = need(key);
    const bool to = std::string_view(key) == "to";
    const std::optional<WrittenQuantity> q = x.is_scalar() ? split_quantity(x.text()) : std::nullopt;
    if (to && (q ? q->unit : std::string()) != unit)
      plain.child(key).fail(
          x, fmt::format("give from and to in one unit (from is in '{}')", unit.empty() ? "its option's unit" : unit));
    if (!q) return parse_number(x, plain.child(key), any_finite());
    unit = q->unit;
    return q->number;
  };
  const double from = end("from");
  const double to = end("to");
  const std::int64_t steps = parse_integer(need("steps"), plain.child("steps"), between(1, 100000));
  std::string scale = "linear";
  if (const Tree* s = find_entry(e, "scale")) {
    scale = parse_text(*s, plain.child("scale"));
    if (scale != "linear" && scale != "log")
      plain.child("scale").fail(*s, fmt::format("unknown value '{}'; valid: linear, log", scale));
    if (scale == "log" && !(from > 0 && to > 0)) plain.child("scale").fail(*s, "a log range needs from > 0 and to > 0");
  }
  a.scale = scale;
  for (std::int64_t i = 0; i < steps; ++i) {
    const double v = range_value(from, to, steps, i, scale == "log");
    const std::string text = unit.empty() ? fmt::format("{}", v) : fmt::format("{} {}", v, unit);
    a.values.push_back(Tree::text(text));
    a.texts.push_back(text);
  }
  return a;
}

}  // namespace

Tree SweepContext::pick(const Tree& n, const Where& w, Mark& mark) {
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].path != w.path) continue;
    const std::size_t k = assigning_ ? choice_[i] : 0;
    const Tree v = axes_[i].values[k];
    mark = v.mark().known() ? v.mark() : axes_[i].mark;
    return v;
  }
  if (assigning_) w.fail(n, "internal error: a sweep axis appeared after discovery");
  axes_.push_back(make_axis(n, w));
  const Tree v = axes_.back().values.front();
  mark = v.mark().known() ? v.mark() : axes_.back().mark;
  return v;
}

void SweepContext::note_unit(const std::string& path, const std::string& unit) {
  for (auto& a : axes_)
    if (a.path == path) a.unit = unit;
}

void SweepContext::note_value(const std::string& path, const std::string& text) {
  for (std::size_t i = 0; i < axes_.size(); ++i)
    if (axes_[i].path == path) axes_[i].texts[assigning_ ? choice_[i] : 0] = text;
}

void SweepContext::assign(const std::vector<std::size_t>& choice) {
  choice_ = choice;
  assigning_ = true;
}

std::size_t SweepContext::combinations() const {
  // Saturates instead of wrapping, so a limit check on the result is never fooled.
  std::size_t n = 1;
  for (const auto& a : axes_) {
    const std::size_t m = a.values.size();
    n = m != 0 && n > std::numeric_limits<std::size_t>::max() / m ? std::numeric_limits<std::size_t>::max() : n * m;
  }
  return n;
}

std::vector<std::size_t> SweepContext::combination(std::size_t k) const {
  std::vector<std::size_t> c(axes_.size());
  for (std::size_t i = axes_.size(); i-- > 0;) {
    c[i] = k % axes_[i].values.size();
    k /= axes_[i].values.size();
  }
  return c;
}

}  // namespace poltrack
