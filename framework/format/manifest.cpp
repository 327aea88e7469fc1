#include "framework/format/manifest.hpp"
#include "framework/core/error.hpp"
#include "framework/format/names.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <type_traits>

namespace poltrack {
namespace {

using json = nlohmann::json;

// A record: a type with a visit() of its fields.
template <class T>
concept Record = requires(T& t) {
  T::visit(t, [](const char*, auto&, bool = false) {});
};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

// --- writing ------------------------------------------------------------------------

template <class T>
json value_json(const T& v);

template <Record T>
json record_json(const T& r) {
  json j = json::object();
  T::visit(r, [&](const char* key, const auto& v, bool omit_empty = false) {
    if constexpr (IsOptional<std::decay_t<decltype(v)>>::value) {
      if (!v && omit_empty) return;
      j[key] = v ? value_json(*v) : json(nullptr);
    } else {
      if (omit_empty && v == std::decay_t<decltype(v)>{}) return;
      j[key] = value_json(v);
    }
  });
  return j;
}

template <class T>
json value_json(const T& v) {
  if constexpr (std::is_same_v<T, json>) {
    return v;
  } else if constexpr (Record<T>) {
    return record_json(v);
  } else if constexpr (requires { v.begin()->second; }) {  // a map by name
    json j = json::object();
    for (const auto& [k, e] : v) j[k] = value_json(e);
    return j;
  } else if constexpr (requires { v.begin(); } && !std::is_same_v<T, std::string>) {
    json j = json::array();
    for (const auto& e : v) j.push_back(value_json(e));
    return j;
  } else {
    return json(v);
  }
}

// --- reading: a value of another type is not taken ----------------------------------

const json* member(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

// An integer that fits Int, if v is one.
template <class Int>
std::optional<Int> integer_of(const json& v) {
  if (!v.is_number_integer()) return std::nullopt;
  const bool fits =
      v.is_number_unsigned()
          ? v.get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<Int>::max())
          : v.get<std::int64_t>() >= std::int64_t(std::numeric_limits<Int>::min()) &&
                (std::is_unsigned_v<Int> || v.get<std::int64_t>() <= std::int64_t(std::numeric_limits<Int>::max()));
  return fits ? std::optional<Int>(v.get<Int>()) : std::nullopt;
}

template <class T>
bool read_value(const json& j, T& into);

template <Record T>
bool read_record(const json& j, T& into) {
  if (!j.is_object()) return false;
  T::visit(into, [&](const char* key, auto& v, bool = false) {
    if (const json* e = member(j, key)) {
      std::decay_t<decltype(v)> x{};
      if (read_value(*e, x)) v = std::move(x);
    }
  });
  return true;
}

template <class T>
bool read_scalar(const json& j, T& into) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) return false;
    into = j.get<std::string>();
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) return false;
    into = j.get<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) return false;
    into = j.get<T>();
  } else {
    const auto x = integer_of<T>(j);
    if (!x) return false;
    into = *x;
  }
  return true;
}

template <class T>
bool read_container(const json& j, T& into) {
  into.clear();
  if constexpr (requires { into.begin()->second; }) {  // a map by name
    if (!j.is_object()) return false;
    for (const auto& [k, e] : j.items())
      if (typename T::mapped_type x{}; read_value(e, x)) into.emplace(k, std::move(x));
  } else {
    if (!j.is_array()) return false;
    for (const json& e : j)
      if (typename T::value_type x{}; read_value(e, x)) into.push_back(std::move(x));
  }
  return true;
}

template <class T>
bool read_value(const json& j, T& into) {
  if constexpr (std::is_same_v<T, json>) {
    into = j;
    return true;
  } else if constexpr (Record<T>) {
    return read_record(j, into);
  } else if constexpr (IsOptional<T>::value) {
    if (j.is_null()) {
      into.reset();
      return true;
    }
    typename T::value_type x{};
    if (!read_value(j, x)) return false;
    into = std::move(x);
    return true;
  } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    return read_scalar(j, into);
  } else {
    return read_container(j, into);
  }
}

template <class T>
void take(const json& j, const char* key, T& into) {
  if (const json* v = member(j, key)) {
    T x{};
    if (read_value(*v, x)) into = std::move(x);
  }
}

// A positive finite number at j[key], if any.
std::optional<double> positive(const json& j, const char* key) {
  double x = NAN;
  take(j, key, x);
  return x > 0 && std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

std::string value_text(const json& v) {
  return v.is_string()           ? v.get<std::string>()
         : v.is_number_integer() ? v.dump()
         : v.is_number()         ? fmt::format("{}", v.get<double>())
                                 : v.dump();
}

ManifestPoint point_of(const json& p, const json& config) {
  ManifestPoint out;
  take(p, "variant", out.variant);
  for (const auto& [j, key] : {std::pair{&p, "period_s"}, {&p, "period"}, {&config, "period_s"}, {&config, "period"}})
    if ((out.period_s = positive(*j, key))) break;
  if (const json* axes = member(p, "axes"); axes && axes->is_object())
    for (const auto& [axis, v] : axes->items()) out.axes.push_back({axis, value_text(v), ""});
  if (const json* strategies = member(p, "strategies"); strategies && strategies->is_array())
    for (const json& s : *strategies) {
      std::string label;
      take(s, "label", label);
      out.switch_thresholds.emplace_back(label, positive(s, "eps"));
    }
  return out;
}

}  // namespace

bool ManifestStrategy::sweeps(std::string_view axis) const {
  return std::any_of(sweep.begin(), sweep.end(), [&](const SweepValue& v) { return v.axis == axis; });
}

std::string ManifestStrategy::label_without(std::string_view axis) const {
  if (!sweeps(axis)) return label;
  std::vector<std::pair<std::string, std::string>> rest;
  for (const SweepValue& v : sweep)
    if (v.axis != axis) rest.emplace_back(v.param, v.value);
  return swept_label(base, rest);
}

std::vector<std::string> Manifest::axes() const {
  std::vector<std::string> out;
  take(config, "axes", out);
  return out;
}

std::vector<ManifestPoint> Manifest::points() const {
  std::vector<ManifestPoint> out;
  if (const json* p = member(config, "points"); p && p->is_array())
    for (const json& e : *p) out.push_back(point_of(e, config));
  return out;
}

std::optional<ManifestPoint> Manifest::point(std::int64_t p) const {
  std::vector<ManifestPoint> all = points();
  if (p < 0 || static_cast<std::size_t>(p) >= all.size()) return std::nullopt;
  return std::move(all[static_cast<std::size_t>(p)]);
}

std::optional<double> Manifest::period_s(std::int64_t p) const {
  if (const std::optional<ManifestPoint> at = point(p)) return at->period_s;
  for (const char* key : {"period_s", "period"})
    if (const auto t = positive(config, key)) return t;
  return std::nullopt;
}

const ManifestStrategy* Manifest::strategy(std::int64_t point, std::string_view label) const {
  for (const ManifestStrategy& s : strategies)
    if (s.point == point && s.label == label) return &s;
  return nullptr;
}

bool Manifest::lists(std::string_view file) const { return std::find(files.begin(), files.end(), file) != files.end(); }

nlohmann::json to_json(const Manifest& m) {
  json j = record_json(m);
  j["tool"] = "poltrack";
  return j;
}

Manifest manifest_from_json(const nlohmann::json& j, const std::string& file) {
  const json* files = member(j, "files");
  if (!files || !files->is_array())
    throw Error(ErrorCategory::bad_input, fmt::format("{}: not a poltrack manifest (no list of files)", file));
  Manifest m;
  read_record(j, m);
  return m;
}

Manifest parse_manifest(std::string_view text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(ErrorCategory::bad_input, fmt::format("{}: corrupt manifest: {}", file, e.what()));
  }
  return manifest_from_json(j, file);
}

}  // namespace poltrack
