#include "framework/config/tree.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

namespace poltrack {

Tree Tree::null(Mark m) {
  Tree t;
  t.kind_ = Kind::null;
  t.mark_ = m;
  return t;
}

namespace {
Tree::Scalar scalar_text(std::string s) { return Tree::Scalar(std::in_place_index<0>, std::move(s)); }
}  // namespace

Tree Tree::text(std::string s, Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::scalar;
  t.scalar_ = scalar_text(std::move(s));
  return t;
}

Tree Tree::number(double x, Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::scalar;
  t.scalar_ = x;
  return t;
}

Tree Tree::integer(std::int64_t x, Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::scalar;
  t.scalar_ = x;
  return t;
}

Tree Tree::flag(bool b, Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::scalar;
  t.scalar_ = b;
  return t;
}

namespace {
std::uint64_t next_id() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}
}  // namespace

Tree Tree::sequence(Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::sequence;
  t.id_ = next_id();
  return t;
}

Tree Tree::mapping(Mark m) {
  Tree t = null(m);
  t.kind_ = Kind::mapping;
  t.id_ = next_id();
  return t;
}

Tree& Tree::push_back(Tree item) {
  items_.push_back(std::move(item));
  return *this;
}

Tree& Tree::add(Tree key, Tree value) {
  keys_.push_back(std::move(key));
  items_.push_back(std::move(value));
  return *this;
}

std::string Tree::text() const {
  if (kind_ != Kind::scalar) return "";
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::string>)
          return x;
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else
          return fmt::format("{}", x);
      },
      scalar_);
}

const Tree* Tree::find(std::string_view k) const {
  if (kind_ != Kind::mapping) return nullptr;
  for (std::size_t i = 0; i < keys_.size(); ++i)
    if (keys_[i].is_scalar() && keys_[i].text() == k) return &items_[i];
  return nullptr;
}

namespace {

// The YAML 1.2 core-schema readings of a plain scalar, as yaml-cpp 0.7 decodes them
// (so a configuration reads the same whether or not it went through yaml-cpp).
bool text_to_double(const std::string& input, double& out) {
  std::stringstream stream(input);
  stream.unsetf(std::ios::dec);
  if ((stream >> std::noskipws >> out) && (stream >> std::ws).eof()) return true;
  if (input == ".inf" || input == ".Inf" || input == ".INF" || input == "+.inf" || input == "+.Inf" ||
      input == "+.INF") {
    out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (input == "-.inf" || input == "-.Inf" || input == "-.INF") {
    out = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (input == ".nan" || input == ".NaN" || input == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return false;
}

bool is_lower(char c) { return 'a' <= c && c <= 'z'; }
bool is_upper(char c) { return 'A' <= c && c <= 'Z'; }

// lowercase, UPPERCASE or Capitalized
bool flexible_case(const std::string& s) {
  if (s.empty() || std::all_of(s.begin(), s.end(), is_lower)) return true;
  const bool caps = is_upper(s[0]);
  const auto rest = s.begin() + 1;
  return caps && (std::all_of(rest, s.end(), is_lower) || std::all_of(rest, s.end(), is_upper));
}

bool text_to_flag(const std::string& s, bool& out) {
  if (!flexible_case(s)) return false;
  std::string low = s;
  for (char& c : low)
    if (is_upper(c)) c = static_cast<char>(c - 'A' + 'a');
  for (const auto& [yes, no] : {std::pair{"y", "n"}, {"yes", "no"}, {"true", "false"}, {"on", "off"}}) {
    if (low == yes) return out = true, true;
    if (low == no) return out = false, true;
  }
  return false;
}

}  // namespace

bool scalar_to_double(const Tree::Scalar& s, double& out) {
  if (const auto* t = std::get_if<std::string>(&s)) return text_to_double(*t, out);
  if (const auto* d = std::get_if<double>(&s)) return out = *d, true;
  if (const auto* i = std::get_if<std::int64_t>(&s)) return out = static_cast<double>(*i), true;
  return false;
}

bool scalar_to_flag(const Tree::Scalar& s, bool& out) {
  if (const auto* t = std::get_if<std::string>(&s)) return text_to_flag(*t, out);
  if (const auto* b = std::get_if<bool>(&s)) return out = *b, true;
  return false;
}

}  // namespace poltrack
