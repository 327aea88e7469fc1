#include "render/osmesa_api.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <mutex>
#include <string>

#include "framework/core/error.hpp"

namespace poltrack::render {
namespace {

// The library found at configure time (its real file), then its Debian soname.
constexpr const char* kLibraries[] = {POLTRACK_OSMESA_LIBRARY, "libOSMesa.so.8"};

}  // namespace

const char* osmesa_library() { return kLibraries[0]; }

namespace {

struct Loaded {
  OsMesaApi api{};
  std::string error;  // empty once loaded
};

template <typename F>
void resolve(void* handle, const char* name, F& f, std::string& error) {
  if (!error.empty()) return;
  f = reinterpret_cast<F>(dlsym(handle, name));
  if (!f) error = fmt::format("{} has no {}", kLibraries[0], name);
}

Loaded load() {
  Loaded l;
  void* handle = nullptr;
  for (const char* lib : kLibraries)
    if ((handle = dlopen(lib, RTLD_NOW | RTLD_LOCAL)) != nullptr) break;
  if (!handle) {
    const char* why = dlerror();
    l.error = fmt::format("cannot load OSMesa for the sphere figure ({}): {}", kLibraries[0], why ? why : "not found");
    return l;
  }
  // Never closed: the per-thread contexts live to the process's end.
  OsMesaApi& a = l.api;
  std::string& e = l.error;
  resolve(handle, "OSMesaCreateContextExt", a.CreateContextExt, e);
  resolve(handle, "OSMesaMakeCurrent", a.MakeCurrent, e);
  resolve(handle, "OSMesaDestroyContext", a.DestroyContext, e);
  resolve(handle, "glViewport", a.Viewport, e);
  resolve(handle, "glMatrixMode", a.MatrixMode, e);
  resolve(handle, "glLoadIdentity", a.LoadIdentity, e);
  resolve(handle, "glOrtho", a.Ortho, e);
  resolve(handle, "glDisable", a.Disable, e);
  resolve(handle, "glEnable", a.Enable, e);
  resolve(handle, "glDepthMask", a.DepthMask, e);
  resolve(handle, "glDepthFunc", a.DepthFunc, e);
  resolve(handle, "glShadeModel", a.ShadeModel, e);
  resolve(handle, "glClearColor", a.ClearColor, e);
  resolve(handle, "glClearDepth", a.ClearDepth, e);
  resolve(handle, "glClear", a.Clear, e);
  resolve(handle, "glEnableClientState", a.EnableClientState, e);
  resolve(handle, "glBlendFunc", a.BlendFunc, e);
  resolve(handle, "glVertexPointer", a.VertexPointer, e);
  resolve(handle, "glColorPointer", a.ColorPointer, e);
  resolve(handle, "glDrawArrays", a.DrawArrays, e);
  resolve(handle, "glFinish", a.Finish, e);
  resolve(handle, "glGetError", a.GetError, e);
  return l;
}

}  // namespace

const OsMesaApi& osmesa() {
  static const Loaded loaded = load();  // thread-safe initialization, once
  if (!loaded.error.empty()) throw Error(ErrorCategory::internal, loaded.error);
  return loaded.api;
}

}  // namespace poltrack::render
