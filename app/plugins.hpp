// Plugin libraries: shared libraries of strategies and plants built with
// poltrack_add_plugin() (cmake/PoltrackPlugin.cmake) and loaded into the program's
// registry by `poltrack run` (a configuration's `plugins:` list, --plugin PATH) and
// `poltrack list --plugin PATH`.
//
// A plugin exports two C entry points, generated into it by poltrack_add_plugin():
//   const char* poltrack_plugin_version();              the version it was built for
//   void poltrack_plugin_register(poltrack::Registry*); adds its strategies and plants
// Its calls into the framework resolve against this program (linked with
// -rdynamic and every object of the plugin layers), so it must be built against
// exactly this version: POLTRACK_PLUGIN_VERSION (framework/core/version.hpp, the
// project version plus an ABI tag). The version is read from the file first (a
// marker the entry source holds), then from the entry point once loaded.
//
// Every refusal is an InputError (exit status 2), one line, before anything runs:
// a missing file, a file that is not a poltrack plugin (dlopen's or dlsym's words),
// a plugin of another version (both versions), and a strategy, drift plant or
// target schedule name that is already registered (built in or by another plugin:
// the name and both sources). The same file given twice is loaded once. Loaded
// libraries stay open for the program's life.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/registry.hpp"

namespace poltrack {

// One plugin library to load, and where it was asked for (for messages).
struct PluginRequest {
  std::string given;           // the path as written
  std::filesystem::path path;  // resolved: absolute
  Where where;                 // {config file, "plugins[i]"} or {"command line", "--plugin"}
  Mark mark;                   // its place in the config file, when known
};

// A --plugin PATH given on the command line, resolved against the working directory.
PluginRequest command_line_plugin(const std::string& path);

// The `plugins:` list of the configuration, each entry resolved against the file's
// folder, read before the experiment is so that its strategies and plants can be
// found. Empty when `plugins` is not a list of text values: parse_experiment then
// reports that.
std::vector<PluginRequest> config_plugins(const ConfigDocument& doc);

class PluginLoader {
 public:
  // Every name already in `registry` counts as built in.
  explicit PluginLoader(Registry& registry);

  // Loads one library and adds what it registers; throws InputError on a refusal.
  void load(const PluginRequest& request);
  void load(const std::vector<PluginRequest>& requests) {
    for (const auto& r : requests) load(r);
  }

  // Canonical paths of the libraries loaded, in order.
  const std::vector<std::filesystem::path>& loaded() const { return loaded_; }

 private:
  Registry& registry_;
  // Per kind (Registry::each_kind): name -> the plugin file that registered it ("" for
  // a built-in).
  std::array<std::map<std::string, std::string>, Registry::kKinds> sources_;
  std::vector<std::filesystem::path> loaded_;
  std::set<std::filesystem::path> seen_;
};

}  // namespace poltrack
