#include "schema.hpp"

namespace poltrack {
namespace {

void need_scalar(const YAML::Node& n, const Where& w, std::string_view expected) {
  if (!n.IsDefined() || n.IsNull()) w.fail(n, fmt::format("missing value: expected {}", expected));
  if (!n.IsScalar()) w.fail(n, fmt::format("expected {}", expected));
}

}  // namespace

double parse_number(const YAML::Node& n, const Where& w, const Range& r) {
  need_scalar(n, w, "a number");
  double x;
  if (!YAML::convert<double>::decode(n, x)) w.fail(n, fmt::format("expected a number, got '{}'", n.Scalar()));
  if (!std::isfinite(x)) w.fail(n, fmt::format("must be finite, got '{}'", n.Scalar()));
  if (!r.contains(x)) w.fail(n, fmt::format("must be {}, got {}", r.describe(), n.Scalar()));
  return x;
}

std::int64_t parse_integer(const YAML::Node& n, const Where& w, const Range& r) {
  need_scalar(n, w, "an integer");
  double x;
  if (!YAML::convert<double>::decode(n, x) || !std::isfinite(x) || x != std::floor(x) ||
      std::abs(x) > 9.007199254740992e15)
    w.fail(n, fmt::format("expected an integer, got '{}'", n.Scalar()));
  if (!r.contains(x)) w.fail(n, fmt::format("must be {}, got {}", r.describe(), n.Scalar()));
  return static_cast<std::int64_t>(x);
}

bool parse_flag(const YAML::Node& n, const Where& w) {
  need_scalar(n, w, "true or false");
  bool b;
  if (!YAML::convert<bool>::decode(n, b))
    w.fail(n, fmt::format("expected true or false, got '{}'", n.Scalar()));
  return b;
}

std::string parse_text(const YAML::Node& n, const Where& w) {
  need_scalar(n, w, "a text value");
  return n.Scalar();
}

Stokes parse_sop(const YAML::Node& n, const Where& w) {
  if (!n.IsSequence() || n.size() != 3) w.fail(n, "expected an SOP [s1, s2, s3]");
  Stokes s;
  for (int i = 0; i < 3; ++i) s[i] = parse_number(n[i], w.index(static_cast<std::size_t>(i)), any_finite());
  const double norm = s.norm();
  if (!(norm > 1e-9)) w.fail(n, "an SOP must have non-zero length");
  if (std::abs(norm - 1.0) > 1e-6)
    w.fail(n, fmt::format("an SOP must be a unit Stokes vector, its length is {}", norm));
  return s / norm;
}

std::vector<double> parse_numbers(const YAML::Node& n, const Where& w, const Range& r) {
  if (!n.IsSequence()) w.fail(n, "expected a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(parse_number(n[i], w.index(i), r));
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
