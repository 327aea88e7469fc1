// The OSMesa backend (gl_context.hpp): OSMesa's own three calls, declared here so that
// a build needs no OSMesa headers (Mesa no longer ships them), and the GL entry points
// from the same library.
#include <dlfcn.h>
#include <fmt/format.h>

#include <string>
#include <vector>

#include "framework/core/error.hpp"
#include "render/gl_backend.hpp"

namespace poltrack::render {
namespace {

// OSMesa's ABI (GL/osmesa.h): an opaque context; OSMESA_RGBA is GL_RGBA.
using OSMesaContext = struct osmesa_context*;
using CreateContextExtFn = OSMesaContext (*)(GLenum format, GLint depth, GLint stencil, GLint accum, OSMesaContext);
using MakeCurrentFn = GLboolean (*)(OSMesaContext, void* buffer, GLenum type, GLsizei width, GLsizei height);
using DestroyContextFn = void (*)(OSMesaContext);
constexpr GLenum kOsMesaRgba = GL_RGBA;

// The library found at configure time (its real file) when there was one, then its Debian soname.
#ifdef POLTRACK_OSMESA_LIBRARY
constexpr const char* kLibraries[] = {POLTRACK_OSMESA_LIBRARY, "libOSMesa.so.8"};
#else
constexpr const char* kLibraries[] = {"libOSMesa.so.8"};
#endif

struct Loaded {
  CreateContextExtFn create = nullptr;
  MakeCurrentFn make_current = nullptr;
  DestroyContextFn destroy = nullptr;
  GlApi gl;
  std::string error;  // empty once loaded
};

Loaded load() {
  Loaded l;
  void* handle = nullptr;
  for (const char* lib : kLibraries)
    if ((handle = dlopen(lib, RTLD_NOW | RTLD_LOCAL)) != nullptr) break;
  if (!handle) {
    const char* why = dlerror();
    l.error = fmt::format("cannot load OSMesa ({}): {}", kLibraries[0], why ? why : "not found");
    return l;
  }
  // Never closed: the per-thread contexts live to the process's end.
  l.create = reinterpret_cast<CreateContextExtFn>(dlsym(handle, "OSMesaCreateContextExt"));
  l.make_current = reinterpret_cast<MakeCurrentFn>(dlsym(handle, "OSMesaMakeCurrent"));
  l.destroy = reinterpret_cast<DestroyContextFn>(dlsym(handle, "OSMesaDestroyContext"));
  std::string missing = !l.create         ? "OSMesaCreateContextExt"
                        : !l.make_current ? "OSMesaMakeCurrent"
                        : !l.destroy      ? "OSMesaDestroyContext"
                                          : "";
  if (missing.empty()) missing = resolve_gl(l.gl, [&](const char* name) { return dlsym(handle, name); });
  if (!missing.empty()) l.error = fmt::format("{} has no {}", kLibraries[0], missing);
  return l;
}

const Loaded& loaded() {
  static const Loaded l = load();  // thread-safe initialization, once
  return l;
}

// OSMesa draws into memory of ours: the framebuffer is a buffer kept between calls
// (fit_framebuffer).
class OsMesaContext final : public Context {
 public:
  explicit OsMesaContext(const Loaded& l) : l_(l) {
    ctx_ = l_.create(kOsMesaRgba, 24, 0, 0, nullptr);
    if (!ctx_) throw Error(ErrorCategory::internal, "the sphere figure: OSMesaCreateContextExt failed");
  }
  ~OsMesaContext() override { l_.destroy(ctx_); }
  const GlApi& gl() const override { return l_.gl; }
  void bind(int width, int height) override {
    fit_framebuffer(fb_, width, height);
    if (!l_.make_current(ctx_, fb_.data(), GL_UNSIGNED_BYTE, width, height))
      throw Error(ErrorCategory::internal, "the sphere figure: OSMesaMakeCurrent failed");
  }
  const std::uint8_t* pixels(int, int) override { return fb_.data(); }
  void release() override { l_.make_current(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }

 private:
  const Loaded& l_;
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> fb_;
};

}  // namespace

const char* osmesa_library() { return kLibraries[0]; }

std::string osmesa_problem() { return loaded().error; }

std::unique_ptr<Context> make_osmesa_context() {
  const Loaded& l = loaded();
  if (!l.error.empty()) throw Error(ErrorCategory::internal, l.error);
  return std::make_unique<OsMesaContext>(l);
}

}  // namespace poltrack::render
