#include "app/studio/views/render_setup.h"

#include "core/session/text.h"

#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <vtkOpenGLRenderWindow.h>

#include <algorithm>
#include <cctype>
#include <optional>

namespace trusmesh::studio {

bool is_software_renderer(const std::string& gl_renderer) {
  const std::string r = to_lower(gl_renderer);
  for (const char* s : {"llvmpipe", "softpipe", "swrast", "swr", "software rasterizer"})
    if (r.find(s) != std::string::npos) return true;
  return false;
}

const GlRenderer& gl_renderer() {
  static const GlRenderer info = [] {
    GlRenderer g;
    QOffscreenSurface surface;
    surface.create();
    QOpenGLContext context;
    if (!surface.isValid() || !context.create() || !context.makeCurrent(&surface)) return g;
    if (const auto* s = reinterpret_cast<const char*>(context.functions()->glGetString(GL_RENDERER))) g.name = s;
    context.doneCurrent();
    g.software = is_software_renderer(g.name);
    return g;
  }();
  return info;
}

int configure_multisampling(int samples) {
  static std::optional<int> decided;
  if (decided) return *decided;
  if (samples < 0 && gl_renderer().software) samples = 0;
  if (samples >= 0) vtkOpenGLRenderWindow::SetGlobalMaximumNumberOfMultiSamples(samples);
  decided = samples;
  return samples;
}

}  // namespace trusmesh::studio
