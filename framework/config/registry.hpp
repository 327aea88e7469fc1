// Registries of strategies, plants, calibrations and device models by name. The config loader validates
// against them and `poltrack list` prints them, so the two never disagree.
//
// A plugin is a name, a line of documentation, its parameters, and a build
// function that validates a config section and returns a factory that makes a
// fresh instance per trial. Registries are filled once at start-up and then
// only read; reading is thread-safe.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "framework/config/schema.hpp"
#include "framework/hardware/device_model.hpp"
#include "framework/loop/calibration.hpp"
#include "framework/loop/plant.hpp"
#include "framework/loop/strategy.hpp"

namespace poltrack {

// What a plugin is made from per trial: a TrialContext, or for a calibration its own.
template <class Product>
struct ContextOf {
  using type = TrialContext;
};
template <>
struct ContextOf<Calibration> {
  using type = CalibrationContext;
};
template <>
struct ContextOf<DeviceModel> {
  using type = DeviceModelContext;
};

template <class Product>
struct Built {
  std::function<std::unique_ptr<Product>(const typename ContextOf<Product>::type&)> make;
  Tree params;                           // normalized parameters, for manifests
  bool oracle = false;                   // reads true state (oracle strategy or oracle gradient)
  std::vector<PropertyInfo> properties;  // what the product reports per trial
};

template <class Product>
struct Plugin {
  std::string name;
  std::string doc;
  std::vector<ParamInfo> params;
  std::function<Built<Product>(const Entries&, const Where&, const Mark&)> build;
  // The per-trial properties its products report (loop/properties.hpp); set before add().
  std::vector<PropertyInfo> properties;
  // Strategies: the most stages it can drive (0 = any number); set before add().
  int max_stages = 0;
};

// A plugin from a Schema and a maker(options, context). `oracle_of` tells from the
// options whether the product reads true state.
template <class Product, class Opt, class Maker>
Plugin<Product> make_plugin(std::string name, std::string doc, Schema<Opt> schema, Maker maker,
                            std::function<bool(const Opt&)> oracle_of = {}) {
  Plugin<Product> p;
  p.name = name;
  p.doc = std::move(doc);
  p.params = schema.describe();
  p.build = [schema, maker, oracle_of, name](const Entries& e, const Where& w, const Mark& at) {
    Opt opt{};
    schema.apply(e, w, at, opt, "'" + name + "'");
    Built<Product> b;
    b.params = schema.to_tree(opt);
    b.oracle = oracle_of ? oracle_of(opt) : false;
    b.make = [opt, maker](const typename ContextOf<Product>::type& ctx) -> std::unique_ptr<Product> {
      return maker(opt, ctx);
    };
    return b;
  };
  return p;
}

template <class Product>
class PluginRegistry {
 public:
  explicit PluginRegistry(std::string kind) : kind_(std::move(kind)) {}

  // Registers `p`; what it builds carries its declared properties. A name already
  // registered, or a property name that is not lower-case letters, digits and '_' or
  // is declared twice, is a plugin's mistake: Error (internal).
  void add(Plugin<Product> p) {
    for (std::size_t i = 0; i < p.properties.size(); ++i) {
      const std::string& n = p.properties[i].name;
      bool ok = !n.empty();
      for (char c : n) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
      for (std::size_t j = 0; j < i; ++j) ok = ok && p.properties[j].name != n;
      const std::string& by = p.properties[i].censored_by;
      bool indicator = by.empty();
      for (const PropertyInfo& q : p.properties) indicator = indicator || (q.name == by && by != n);
      if (!indicator)
        throw Error(
            ErrorCategory::internal,
            fmt::format("{} '{}' declares '{}' censored by '{}', which it does not declare", kind_, p.name, n, by));
      if (!ok)
        throw Error(ErrorCategory::internal,
                    fmt::format("{} '{}' declares the property '{}': names are unique and made of a-z, 0-9 and '_'",
                                kind_, p.name, n));
    }
    p.build = [inner = std::move(p.build), props = p.properties](const Entries& e, const Where& w, const Mark& m) {
      Built<Product> b = inner(e, w, m);
      b.properties = props;
      return b;
    };
    if (plugins_.count(p.name))
      throw Error(ErrorCategory::internal, fmt::format("the {} '{}' is registered twice", kind_, p.name));
    const std::string name = p.name;
    plugins_.emplace(name, std::move(p));
  }

  // The plugin called `name`, or an InputError listing the valid names.
  const Plugin<Product>& find(const std::string& name, const Where& w, const Tree& at) const {
    auto it = plugins_.find(name);
    if (it == plugins_.end()) {
      const std::string near = closest_name(name, names());
      w.fail(at, fmt::format("unknown {} '{}'{}; valid: {}", kind_, name,
                             near.empty() ? "" : " (did you mean '" + near + "'?)", join_names(names())));
    }
    return it->second;
  }

  // The plugin `name` built from a mapping of its parameters (a missing or null tree
  // means all defaults): what front ends, tests and benchmarks use.
  Built<Product> build(const std::string& name, const Tree& params, const Where& w) const {
    return find(name, w, params).build(entries_of(params, w), w, params.mark());
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [n, _] : plugins_) out.push_back(n);
    return out;
  }
  const std::map<std::string, Plugin<Product>>& all() const { return plugins_; }
  const std::string& kind() const { return kind_; }

 private:
  std::string kind_;
  std::map<std::string, Plugin<Product>> plugins_;
};

struct Registry {
  PluginRegistry<Strategy> strategies{"strategy"};
  PluginRegistry<Drift> drifts{"drift plant"};
  PluginRegistry<TargetSchedule> targets{"target schedule"};
  PluginRegistry<Calibration> calibrations{"calibration"};
  PluginRegistry<DeviceModel> devices{"device model"};

  static constexpr int kKinds = 5;
  // f(i, &Registry::member) for each kind of plugin, i = 0 .. kKinds-1 in a fixed order.
  template <class F>
  static void each_kind(F&& f) {
    f(0, &Registry::strategies), f(1, &Registry::drifts), f(2, &Registry::targets), f(3, &Registry::calibrations),
        f(4, &Registry::devices);
  }
};

}  // namespace poltrack
