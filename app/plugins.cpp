#include "app/plugins.hpp"

#include <dlfcn.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>
#include <utility>

#include "framework/core/version.hpp"

namespace poltrack {

namespace fs = std::filesystem;

namespace {

using VersionFn = const char* (*)();
using RegisterFn = void (*)(Registry*);

[[noreturn]] void refuse(const PluginRequest& r, const std::string& message) { r.where.fail(r.mark, message); }

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string dl_error() {
  const char* e = ::dlerror();
  return e ? one_line(e) : "unknown error";
}

// The plugin as messages name it: the path as given, and where it resolved to when
// that says more.
std::string named(const PluginRequest& r) {
  const std::string resolved = r.path.string();
  return r.given == resolved ? "'" + r.given + "'" : fmt::format("'{}' ({})", r.given, resolved);
}

// The version in the file's marker (framework/core/version.hpp), or "" without one
// (or for a file too large to be a plugin: dlopen then has its say).
std::string marker_version(const fs::path& p) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec || size > (std::uintmax_t{1} << 30)) return {};
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string_view marker = POLTRACK_PLUGIN_MARKER;
  for (std::size_t pos = bytes.find(marker); pos != std::string::npos; pos = bytes.find(marker, pos + 1)) {
    const std::size_t from = pos + marker.size();
    const std::size_t end = bytes.find('\0', from);
    if (end == std::string::npos) break;
    const std::string v = bytes.substr(from, end - from);
    bool printable = !v.empty() && v.size() <= 100;
    for (char c : v) printable = printable && c > ' ' && c < 127;
    if (printable) return v;
  }
  return {};
}

template <class Product>
void check_clashes(const PluginRegistry<Product>& added, const std::map<std::string, std::string>& sources,
                   const PluginRequest& r) {
  for (const auto& [name, plugin] : added.all()) {
    const auto it = sources.find(name);
    if (it == sources.end()) continue;
    const std::string by = it->second.empty() ? fmt::format("is already a built-in {}", added.kind())
                                              : fmt::format("plugin {} already registered", it->second);
    refuse(r, fmt::format("plugin {} registers the {} '{}', which {}: rename it", named(r), added.kind(), name, by));
  }
}

}  // namespace

PluginRequest command_line_plugin(const std::string& path) {
  PluginRequest r;
  r.given = path;
  std::error_code ec;  // "" has no absolute path: load() refuses it by name
  r.path = path.empty() ? fs::path() : fs::absolute(fs::path(path), ec).lexically_normal();
  r.where = Where{"command line", "--plugin"};
  return r;
}

std::vector<PluginRequest> config_plugins(const ConfigDocument& config) {
  const Tree& doc = config.tree;
  if (!doc.is_mapping()) return {};
  const Tree* list = doc.find("plugins");
  if (!list || !list->is_sequence()) return {};
  const fs::path folder = fs::absolute(fs::path(config.path)).parent_path();
  const Where w = Where{config.file, ""}.child("plugins");
  std::vector<PluginRequest> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Tree& item = (*list)[i];
    if (!item.is_scalar() || item.text().empty()) return {};
    PluginRequest r;
    r.given = item.text();
    const fs::path p(r.given);
    r.path = (p.is_absolute() ? p : folder / p).lexically_normal();
    r.where = w.index(i);
    r.mark = item.mark();
    out.push_back(std::move(r));
  }
  return out;
}

PluginLoader::PluginLoader(Registry& registry) : registry_(registry) {
  auto builtin = [](const auto& reg, std::map<std::string, std::string>& sources) {
    for (const auto& name : reg.names()) sources[name] = "";
  };
  Registry::each_kind([&](int i, auto kind) { builtin(registry_.*kind, sources_[static_cast<std::size_t>(i)]); });
}

void PluginLoader::load(const PluginRequest& r) {
  if (r.given.empty()) refuse(r, "an empty path: give a plugin library file");
  std::error_code ec;
  const fs::file_status st = fs::status(r.path, ec);
  if (!fs::exists(st)) refuse(r, fmt::format("no such plugin file {}", named(r)));
  if (fs::is_directory(st)) refuse(r, fmt::format("plugin {} is a directory, not a plugin library", named(r)));
  // Before anything reads it: dlopen (and the version marker's read) would wait on a FIFO.
  if (!fs::is_regular_file(st))
    refuse(r, fmt::format("plugin {} is not a regular file (a FIFO, a device or a socket?)", named(r)));
  const fs::path canonical = fs::canonical(r.path, ec);
  const fs::path file = ec ? r.path : canonical;
  if (seen_.count(file)) return;  // the same library asked for twice

  const std::string ours = POLTRACK_PLUGIN_VERSION;
  auto another_version = [&](const std::string& theirs) {
    refuse(r, fmt::format("plugin {} was built for poltrack {}, this is poltrack {}: rebuild it against this version",
                          named(r), theirs, ours));
  };
  // Read first: a plugin of another version may not even load (symbols it needs
  // may be gone), and its version is the clearer reason.
  const std::string marked = marker_version(file);
  if (!marked.empty() && marked != ours) another_version(marked);

  ::dlerror();
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    if (marked.empty()) refuse(r, fmt::format("{} is not a poltrack plugin: {}", named(r), dl_error()));
    refuse(r, fmt::format("cannot load plugin {}: {}", named(r), dl_error()));
  }
  // The handle stays open for the program's life: what the plugin registers runs its code.
  auto symbol = [&](const char* name) {
    ::dlerror();
    void* s = ::dlsym(handle, name);
    if (!s) refuse(r, fmt::format("{} is not a poltrack plugin: {}", named(r), dl_error()));
    return s;
  };
  const auto version = reinterpret_cast<VersionFn>(symbol("poltrack_plugin_version"));
  const char* theirs = version();
  if (!theirs || ours != theirs) another_version(theirs ? theirs : "(none)");
  const auto register_fn = reinterpret_cast<RegisterFn>(symbol("poltrack_plugin_register"));

  Registry added;
  try {
    register_fn(&added);
  } catch (const std::exception& e) {
    refuse(r, fmt::format("plugin {} failed to register its plugins: {}", named(r), one_line(e.what())));
  } catch (...) {
    refuse(r, fmt::format("plugin {} failed to register its plugins: it threw something that is not a "
                          "std::exception",
                          named(r)));
  }
  Registry::each_kind([&](int i, auto kind) { check_clashes(added.*kind, sources_[static_cast<std::size_t>(i)], r); });
  Registry::each_kind([&](int i, auto kind) {
    for (const auto& [name, p] : (added.*kind).all()) {
      sources_[static_cast<std::size_t>(i)][name] = file.string();
      (registry_.*kind).add(p);
    }
  });
  seen_.insert(file);
  loaded_.push_back(file);
}

}  // namespace poltrack
