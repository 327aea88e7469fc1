// OSMesa and the GL entry points the sphere figure calls, loaded with dlopen at the
// first sphere (thread-safe, once). A run that draws no sphere never maps OSMesa and
// the LLVM it pulls in: linked, they would be 45 MB of every poltrack process's resident
// memory and their relocation a share of every start-up (bench/README.md).
// The headers give the types; nothing here links against the library.
#pragma once

#include <GL/osmesa.h>

namespace poltrack::render {

struct OsMesaApi {
  decltype(&::OSMesaCreateContextExt) CreateContextExt;
  decltype(&::OSMesaMakeCurrent) MakeCurrent;
  decltype(&::OSMesaDestroyContext) DestroyContext;
  decltype(&::glViewport) Viewport;
  decltype(&::glMatrixMode) MatrixMode;
  decltype(&::glLoadIdentity) LoadIdentity;
  decltype(&::glOrtho) Ortho;
  decltype(&::glDisable) Disable;
  decltype(&::glEnable) Enable;
  decltype(&::glDepthMask) DepthMask;
  decltype(&::glDepthFunc) DepthFunc;
  decltype(&::glShadeModel) ShadeModel;
  decltype(&::glClearColor) ClearColor;
  decltype(&::glClearDepth) ClearDepth;
  decltype(&::glClear) Clear;
  decltype(&::glEnableClientState) EnableClientState;
  decltype(&::glBlendFunc) BlendFunc;
  decltype(&::glVertexPointer) VertexPointer;
  decltype(&::glColorPointer) ColorPointer;
  decltype(&::glDrawArrays) DrawArrays;
  decltype(&::glFinish) Finish;
  decltype(&::glGetError) GetError;
};

// The loaded library's entry points. Throws poltrack::Error (internal) naming the
// library and the missing symbol when it cannot be loaded; every later call throws
// the same.
const OsMesaApi& osmesa();

// The OSMesa library the build was configured with (its real file): loaded from there,
// or by its Debian soname, at the first sphere.
const char* osmesa_library();

}  // namespace poltrack::render
