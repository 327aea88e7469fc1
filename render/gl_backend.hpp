// What gl_context.cpp asks of each backend (osmesa_context.cpp, egl_context.cpp).
// Internal to render.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/gl_context.hpp"

namespace poltrack::render {

// One thread's off-screen context of a backend.
class Context {
 public:
  virtual ~Context() = default;
  virtual const GlApi& gl() const = 0;
  // Makes the context current on a W x H RGBA framebuffer.
  virtual void bind(int width, int height) = 0;
  virtual const std::uint8_t* pixels(int width, int height) = 0;  // rows bottom-up, after glFinish
  virtual void release() = 0;                                     // current no longer
};

// "" when the library loads with every entry point; else why not.
std::string osmesa_problem();
std::string egl_problem();
const char* osmesa_library();
const char* egl_library();
// Throw poltrack::Error (internal) when the library does not load.
std::unique_ptr<Context> make_osmesa_context();
std::unique_ptr<Context> make_egl_context();

// Makes `fb` hold a width x height RGBA framebuffer, kept between frames (a fresh one
// of up to (8 x 8192)^2 pixels costs page faults and zero-filling, which dominated an
// animation's frames) but shrunk when far bigger than needed (one huge figure must not
// pin its memory).
inline void fit_framebuffer(std::vector<std::uint8_t>& fb, int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4;
  if (fb.size() < n || fb.size() > 4 * n) std::vector<std::uint8_t>(n).swap(fb);
}

// Resolves every GL entry point with `lookup(name)` (e.g. "glViewport"); the first
// missing one's name, "" when none is missing.
template <class F, class Lookup>
void resolve_one(F& f, const char* name, Lookup& lookup, std::string& missing) {
  f = reinterpret_cast<F>(lookup(name));
  if (!f && missing.empty()) missing = name;
}

template <class Lookup>
std::string resolve_gl(GlApi& api, Lookup&& lookup) {
  std::string missing;
#define POLTRACK_GL_RESOLVE(name) resolve_one(api.name, "gl" #name, lookup, missing);
  POLTRACK_GL_FUNCTIONS(POLTRACK_GL_RESOLVE)
#undef POLTRACK_GL_RESOLVE
  return missing;
}

}  // namespace poltrack::render
