#include "render/gl_context.hpp"

#include <fmt/format.h>

#include <memory>

#include "framework/core/error.hpp"
#include "render/gl_backend.hpp"

namespace poltrack::render {

std::string gl_backend_problem(GlBackend b) { return b == GlBackend::osmesa ? osmesa_problem() : egl_problem(); }

const char* gl_backend_library(GlBackend b) { return b == GlBackend::osmesa ? osmesa_library() : egl_library(); }

GlBackend choose_gl_backend(std::string_view choice) {
  for (std::size_t k = 0; k < kGlBackends.size(); ++k)
    if (choice == kGlBackends[k]) return static_cast<GlBackend>(k);
  if (choice != "auto")
    throw Error(ErrorCategory::bad_input, fmt::format("unknown renderer '{}' (auto, osmesa or egl)", choice));
  std::string problems;
  for (std::size_t k = 0; k < kGlBackends.size(); ++k) {
    const std::string p = gl_backend_problem(static_cast<GlBackend>(k));
    if (p.empty()) return static_cast<GlBackend>(k);
    problems += (problems.empty() ? "" : "; ") + p;
  }
  throw Error(ErrorCategory::internal, "no off-screen OpenGL for the sphere figure: " + problems);
}

namespace {

// This thread's context of each backend, made at its first frame.
Context& context_of(GlBackend b) {
  thread_local std::unique_ptr<Context> contexts[kGlBackends.size()];
  std::unique_ptr<Context>& c = contexts[static_cast<std::size_t>(b)];
  if (!c) c = b == GlBackend::osmesa ? make_osmesa_context() : make_egl_context();
  return *c;
}

}  // namespace

GlFrame::GlFrame(GlBackend backend, int width, int height)
    : context_(&context_of(backend)), width_(width), height_(height) {
  context_->bind(width, height);
}

// Released on every way out of a drawing, so a thread never keeps a framebuffer bound
// to memory it may reallocate.
GlFrame::~GlFrame() { context_->release(); }

const GlApi& GlFrame::gl() const { return context_->gl(); }

const std::uint8_t* GlFrame::pixels() { return context_->pixels(width_, height_); }

}  // namespace poltrack::render
