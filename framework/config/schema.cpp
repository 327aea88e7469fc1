#include "framework/config/schema.hpp"

#include "framework/config/sweep.hpp"

namespace poltrack {
namespace {

// The scalar to parse at `n`: a sweep's current value when `n` is a list or range
// and sweeps are allowed here. `mark` tells where errors about it point.
YAML::Node resolve(const YAML::Node& n, const Where& w, std::string_view expected, YAML::Mark& mark) {
  mark = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
  if (!n.IsDefined() || n.IsNull()) w.fail(mark, fmt::format("missing value: expected {}", expected));
  if (n.IsScalar()) return n;
  if (w.sweep && SweepContext::is_sweep(n)) return w.sweep->pick(n, w, mark);
  if (SweepContext::is_sweep(n))
    w.fail(mark, fmt::format("expected {}; this value cannot be swept (a list or range)", expected));
  w.fail(mark, fmt::format("expected {}", expected));
}

}  // namespace

double parse_number(const YAML::Node& node, const Where& w, const Range& r) {
  YAML::Mark at;
  const YAML::Node n = resolve(node, w, "a number", at);
  double x;
  if (!YAML::convert<double>::decode(n, x)) w.fail(at, fmt::format("expected a number, got '{}'", n.Scalar()));
  if (!std::isfinite(x)) w.fail(at, fmt::format("must be finite, got '{}'", n.Scalar()));
  if (!r.contains(x)) w.fail(at, fmt::format("must be {}, got {}", r.describe(), n.Scalar()));
  return x;
}

std::int64_t parse_integer(const YAML::Node& node, const Where& w, const Range& r) {
  YAML::Mark at;
  const YAML::Node n = resolve(node, w, "an integer", at);
  double x;
  if (!YAML::convert<double>::decode(n, x) || !std::isfinite(x) || x != std::floor(x) ||
      std::abs(x) > 9.007199254740992e15)
    w.fail(at, fmt::format("expected an integer, got '{}'", n.Scalar()));
  if (!r.contains(x)) w.fail(at, fmt::format("must be {}, got {}", r.describe(), n.Scalar()));
  return static_cast<std::int64_t>(x);
}

bool parse_flag(const YAML::Node& node, const Where& w) {
  YAML::Mark at;
  const YAML::Node n = resolve(node, w, "true or false", at);
  bool b;
  if (!YAML::convert<bool>::decode(n, b)) w.fail(at, fmt::format("expected true or false, got '{}'", n.Scalar()));
  return b;
}

std::string parse_text(const YAML::Node& node, const Where& w) {
  YAML::Mark at;
  return resolve(node, w, "a text value", at).Scalar();
}

std::string parse_choice(const YAML::Node& node, const Where& w, const std::vector<std::string>& choices) {
  YAML::Mark at;
  const std::string x = resolve(node, w, "a text value", at).Scalar();
  if (std::find(choices.begin(), choices.end(), x) == choices.end()) {
    const std::string near = closest_name(x, choices);
    w.fail(at, fmt::format("unknown value '{}'{}; valid: {}", x, near.empty() ? "" : " (did you mean '" + near + "'?)",
                           join_names(choices)));
  }
  return x;
}

Stokes parse_sop(const YAML::Node& n, const Where& w) {
  if (!n.IsSequence() || n.size() != 3) w.fail(n, "expected an SOP [s1, s2, s3]");
  Stokes s;
  const Where plain{w.file, w.path};  // an SOP's components are not sweep axes
  for (int i = 0; i < 3; ++i) s[i] = parse_number(n[i], plain.index(static_cast<std::size_t>(i)), any_finite());
  const double norm = s.norm();
  if (!(norm > 1e-9)) w.fail(n, "an SOP must have non-zero length");
  if (std::abs(norm - 1.0) > 1e-3)
    w.fail(n, fmt::format("an SOP must be a unit Stokes vector, its length is {}", norm));
  return s / norm;
}

std::vector<double> parse_numbers(const YAML::Node& n, const Where& w, const Range& r) {
  if (!n.IsSequence()) w.fail(n, "expected a list of numbers");
  std::vector<double> out;
  const Where plain{w.file, w.path};
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(parse_number(n[i], plain.index(i), r));
  return out;
}

void check_keys(const Entries& e, const std::vector<std::string>& known, const Where& w,
                std::string_view what) {
  for (std::size_t i = 0; i < e.size(); ++i) {
    const YAML::Node& k = e[i].first;
    if (!k.IsScalar()) w.fail(k, "keys must be plain names");
    const std::string& name = k.Scalar();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      if (known.empty()) w.child(name).fail(k, fmt::format("unknown key: {} takes no parameters", what));
      const std::string near = closest_name(name, known);
      w.child(name).fail(k, fmt::format("unknown key in {}{}; valid keys: {}", what,
                                        near.empty() ? "" : " (did you mean '" + near + "'?)",
                                        join_names(known)));
    }
  }
}

}  // namespace poltrack
