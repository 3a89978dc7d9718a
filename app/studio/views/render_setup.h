// app/studio/views/render_setup.h — how the studio's VTK views render, decided once
// before the first view exists.
//
// Multisampling: QVTKOpenGLNativeWidget's render windows ask for 4x MSAA.
// On software OpenGL (Mesa llvmpipe: no GPU, as on the 2-core VM and in CI)
// that doubles the cost of every frame — rendering both views for a fit
// result took 72-73 ms with it and 38-41 ms without (`--benchmark-fit 10
// --multisamples 4` against `auto`, apply_ms; docs/performance.md) — so on a
// software renderer the studio turns it off; on a GPU it keeps VTK's default.
#pragma once

#include <string>

namespace trusmesh::studio {

struct GlRenderer {
  std::string name;      ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"; empty if no context
  bool software = false;  ///< llvmpipe, softpipe, swrast, SWR, "Software Rasterizer"
};

/// Whether a GL_RENDERER string names a software rasterizer.
bool is_software_renderer(const std::string& gl_renderer);

/// The OpenGL renderer, from a throwaway offscreen context (needs a
/// QGuiApplication). Queried once and cached.
const GlRenderer& gl_renderer();

/// Sets the multisampling of every VTK render window created from now on:
/// `samples` >= 0 as given; -1 = automatic (0 on a software renderer, VTK's
/// default otherwise). Only the first call decides; returns the samples in
/// effect (-1: VTK's default).
int configure_multisampling(int samples = -1);

}  // namespace trusmesh::studio
