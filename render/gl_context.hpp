// Off-screen OpenGL for the sphere figure, from one of two backends, each loaded with
// dlopen at the first sphere (a run that draws none maps neither, nor the LLVM behind
// them: linked, they were 45 MB of every process's resident memory):
// - OSMesa, Mesa's off-screen library (libOSMesa.so.8): what the committed figures were
//   drawn with, gone from Mesa since 25.1;
// - EGL on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless, libEGL.so.1): a
//   desktop-GL context and a pbuffer with no display, no window system and no GPU
//   (llvmpipe, as OSMesa).
// Both draw with llvmpipe, so the two give the same pixels but for rounding in the
// blending of the translucent sphere (docs/design.md states the tolerance the tests
// hold them to). Nothing here links against either library; the headers give the types.
#pragma once

#include <GL/gl.h>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "framework/format/figure_options.hpp"

// Every GL entry point the sphere figure calls, written once: the API table below and
// each backend's loader are made from it.
// clang-format off
#define POLTRACK_GL_FUNCTIONS(X)                                                          \
  X(Viewport) X(MatrixMode) X(LoadIdentity) X(Ortho) X(Disable) X(Enable) X(DepthMask)    \
  X(DepthFunc) X(ShadeModel) X(ClearColor) X(ClearDepth) X(Clear) X(EnableClientState)    \
  X(BlendFunc) X(VertexPointer) X(ColorPointer) X(DrawArrays) X(Finish) X(GetError)       \
  X(ReadPixels) X(PixelStorei)
// clang-format on

namespace poltrack::render {

struct GlApi {
#define POLTRACK_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
  POLTRACK_GL_FUNCTIONS(POLTRACK_GL_MEMBER)
#undef POLTRACK_GL_MEMBER
};

enum class GlBackend { osmesa, egl };
// The backends' names as the render: section's `renderer` and --version spell them,
// in the order `auto` tries them (GlBackend's order).
inline constexpr auto kGlBackends = kGlRenderers;
constexpr std::string_view name_of(GlBackend b) { return kGlBackends[static_cast<std::size_t>(b)]; }

// "" when the backend's library loads with every entry point and can make a context;
// else why not (loaded and tried once per process).
std::string gl_backend_problem(GlBackend b);
// The library the backend loads.
const char* gl_backend_library(GlBackend b);
// The backend `choice` ("auto", "osmesa" or "egl") names: `auto` takes the first of
// kGlBackends that works. Throws poltrack::Error (internal) with the problems of what
// it tried when none works.
GlBackend choose_gl_backend(std::string_view choice);

// This thread's context of a backend with a W x H RGBA framebuffer current for as
// long as the frame lives (contents undefined until drawn; every GL state the drawing
// needs is its own to set). The context is kept between frames: making one costs
// llvmpipe a shader compile. Throws poltrack::Error (internal) when the backend cannot
// make the context or the framebuffer.
class GlFrame {
 public:
  GlFrame(GlBackend backend, int width, int height);
  ~GlFrame();
  GlFrame(const GlFrame&) = delete;
  GlFrame& operator=(const GlFrame&) = delete;
  const GlApi& gl() const;
  // The framebuffer's rows, bottom-up, RGBA, after the drawing (glFinish'ed).
  const std::uint8_t* pixels();

 private:
  class Context* context_;
  int width_, height_;
};

}  // namespace poltrack::render
