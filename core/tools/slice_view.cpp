#include "core/tools/slice_view.h"

#include <algorithm>

namespace trusmesh {

SliceGrid SliceView::pixel_grid() const {
  SliceGrid g;
  g.width = width;
  g.height = height;
  g.spacing = mm_per_px;
  g.origin = screen_to_plane(Eigen::Vector2d(0.5, height - 0.5));
  return g;
}

void SliceView::zoom(double factor, const Eigen::Vector2d& about) {
  if (!(factor > 0)) return;
  const Eigen::Vector2d fixed = screen_to_plane(about);
  mm_per_px *= factor;
  center += fixed - screen_to_plane(about);
}

void SliceView::fit(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) {
  const Eigen::Vector2d size = (hi - lo).cwiseMax(Eigen::Vector2d(1e-6, 1e-6)) * (1 + 2 * margin);
  center = 0.5 * (lo + hi);
  mm_per_px = std::max(size.x() / width, size.y() / height);
}

void SliceView::fit(const std::vector<Eigen::Vector2d>& polygon, double margin) {
  if (polygon.empty()) return;
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  fit(lo, hi, margin);
}

}  // namespace trusmesh
