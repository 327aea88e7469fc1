// The EGL backend (gl_context.hpp): Mesa's surfaceless platform, a desktop-GL context
// per thread and a pbuffer of the frame's size, read back with glReadPixels.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>
#include <fmt/format.h>

#include <string>
#include <string_view>
#include <vector>

#include "framework/core/error.hpp"
#include "render/gl_backend.hpp"

namespace poltrack::render {
namespace {

constexpr const char* kLibrary = "libEGL.so.1";

struct Egl {
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLQUERYSTRINGPROC QueryString = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;
  PFNEGLINITIALIZEPROC Initialize = nullptr;
  PFNEGLBINDAPIPROC BindAPI = nullptr;
  PFNEGLCHOOSECONFIGPROC ChooseConfig = nullptr;
  PFNEGLCREATECONTEXTPROC CreateContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC DestroyContext = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC CreatePbufferSurface = nullptr;
  PFNEGLDESTROYSURFACEPROC DestroySurface = nullptr;
  PFNEGLMAKECURRENTPROC MakeCurrent = nullptr;
  PFNEGLGETERRORPROC GetError = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
  GlApi gl;
  std::string error;  // empty once the display is up
};

template <class F>
void symbol(void* handle, const char* name, F& f, std::string& missing) {
  f = reinterpret_cast<F>(dlsym(handle, name));
  if (!f && missing.empty()) missing = name;
}

std::string resolve_egl(void* handle, Egl& e) {
  std::string missing;
  symbol(handle, "eglGetProcAddress", e.GetProcAddress, missing);
  symbol(handle, "eglQueryString", e.QueryString, missing);
  symbol(handle, "eglInitialize", e.Initialize, missing);
  symbol(handle, "eglBindAPI", e.BindAPI, missing);
  symbol(handle, "eglChooseConfig", e.ChooseConfig, missing);
  symbol(handle, "eglCreateContext", e.CreateContext, missing);
  symbol(handle, "eglDestroyContext", e.DestroyContext, missing);
  symbol(handle, "eglCreatePbufferSurface", e.CreatePbufferSurface, missing);
  symbol(handle, "eglDestroySurface", e.DestroySurface, missing);
  symbol(handle, "eglMakeCurrent", e.MakeCurrent, missing);
  symbol(handle, "eglGetError", e.GetError, missing);
  return missing;
}

// The surfaceless display and an RGBA8 + depth-24 pbuffer config of desktop GL.
std::string open_display(Egl& e) {
  const char* extensions = e.QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!extensions || std::string_view(extensions).find("EGL_MESA_platform_surfaceless") == std::string_view::npos)
    return "EGL has no EGL_MESA_platform_surfaceless (Mesa's libegl-mesa0 is needed)";
  e.GetPlatformDisplayEXT =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(e.GetProcAddress("eglGetPlatformDisplayEXT"));
  if (!e.GetPlatformDisplayEXT) return "EGL has no eglGetPlatformDisplayEXT";
  e.display = e.GetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (e.display == EGL_NO_DISPLAY || !e.Initialize(e.display, &major, &minor))
    return fmt::format("eglInitialize of the surfaceless display failed (EGL error 0x{:x})", e.GetError());
  if (!e.BindAPI(EGL_OPENGL_API)) return "EGL cannot bind desktop OpenGL";
  const EGLint attributes[] = {EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,
                               EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_ALPHA_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_NONE};
  EGLint found = 0;
  if (!e.ChooseConfig(e.display, attributes, &e.config, 1, &found) || found < 1)
    return "EGL has no RGBA8 pbuffer config with a 24-bit depth buffer";
  return "";
}

Egl load() {
  Egl e;
  void* handle = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    e.error = fmt::format("cannot load EGL ({}): {}", kLibrary, why ? why : "not found");
    return e;
  }
  // Never closed: the per-thread contexts live to the process's end.
  if (const std::string missing = resolve_egl(handle, e); !missing.empty()) {
    e.error = fmt::format("{} has no {}", kLibrary, missing);
    return e;
  }
  if ((e.error = open_display(e)).empty()) {
    // GL's core entry points through EGL (EGL 1.5 returns them for any context).
    const std::string missing = resolve_gl(e.gl, [&](const char* name) { return e.GetProcAddress(name); });
    if (!missing.empty()) e.error = fmt::format("EGL gives no {}", missing);
  }
  return e;
}

const Egl& egl() {
  static const Egl e = load();  // thread-safe initialization, once
  return e;
}

class EglContext final : public Context {
 public:
  explicit EglContext(const Egl& e) : e_(e) {
    // A compatibility-profile context: the figure draws with fixed-function GL.
    ctx_ = e_.CreateContext(e_.display, e_.config, EGL_NO_CONTEXT, nullptr);
    if (ctx_ == EGL_NO_CONTEXT)
      throw Error(ErrorCategory::internal,
                  fmt::format("the sphere figure: eglCreateContext failed (EGL error 0x{:x})", e_.GetError()));
  }
  ~EglContext() override {
    if (surface_ != EGL_NO_SURFACE) e_.DestroySurface(e_.display, surface_);
    e_.DestroyContext(e_.display, ctx_);
  }
  const GlApi& gl() const override { return e_.gl; }
  void bind(int width, int height) override {
    if (surface_ == EGL_NO_SURFACE || width != width_ || height != height_) {
      if (surface_ != EGL_NO_SURFACE) e_.DestroySurface(e_.display, surface_);
      const EGLint size[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
      surface_ = e_.CreatePbufferSurface(e_.display, e_.config, size);
      width_ = width, height_ = height;
      if (surface_ == EGL_NO_SURFACE)
        throw Error(ErrorCategory::internal,
                    fmt::format("the sphere figure: no EGL pbuffer of {} x {} (EGL error 0x{:x})", width, height,
                                e_.GetError()));
    }
    if (!e_.MakeCurrent(e_.display, surface_, surface_, ctx_))
      throw Error(ErrorCategory::internal,
                  fmt::format("the sphere figure: eglMakeCurrent failed (EGL error 0x{:x})", e_.GetError()));
  }
  const std::uint8_t* pixels(int width, int height) override {
    fit_framebuffer(fb_, width, height);
    e_.gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    e_.gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, fb_.data());
    return fb_.data();
  }
  void release() override { e_.MakeCurrent(e_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

 private:
  const Egl& e_;
  EGLContext ctx_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> fb_;
};

}  // namespace

const char* egl_library() { return kLibrary; }

std::string egl_problem() { return egl().error; }

std::unique_ptr<Context> make_egl_context() {
  const Egl& e = egl();
  if (!e.error.empty()) throw Error(ErrorCategory::internal, e.error);
  return std::make_unique<EglContext>(e);
}

}  // namespace poltrack::render
