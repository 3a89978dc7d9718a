#include "core/tools/drawing_tool.h"

namespace trusmesh {

void DrawingTool::add(const Eigen::Vector2d& p, double min_dist) {
  if (!points_.empty() && (p - points_.back()).norm() <= min_dist) return;
  points_.push_back(p);
}

void DrawingTool::push(const Eigen::Vector2d& p, double /*mm_per_px*/) {
  pressed_ = true;
  dragging_ = false;
  freehand_from_empty_ = points_.empty();
  press_ = p;
  hover_.reset();
}

void DrawingTool::drag(const Eigen::Vector2d& p, double mm_per_px) {
  if (!pressed_) return;
  if (!dragging_) {
    if ((p - press_).norm() <= options.drag_threshold_px * mm_per_px) return;
    dragging_ = true;
    add(press_, 0.0);
  }
  add(p, options.freehand_spacing_px * mm_per_px);
}

std::optional<Stroke> DrawingTool::release(const Eigen::Vector2d& p, double mm_per_px) {
  if (!pressed_) return std::nullopt;
  pressed_ = false;
  if (!dragging_) {  // a click: one polyline point (a repeated click on the last point adds nothing)
    add(p, 0.5 * mm_per_px);
    return std::nullopt;
  }
  dragging_ = false;
  add(p, 1e-9);
  if (freehand_from_empty_) {
    freehand_from_empty_ = false;
    if (points_.size() < 2) return std::nullopt;
    return finish(false, mm_per_px);
  }
  return std::nullopt;
}

Stroke DrawingTool::take(bool closed) {
  Stroke s;
  s.points = std::move(points_);
  s.closed = closed;
  points_.clear();
  hover_.reset();
  return s;
}

std::optional<Stroke> DrawingTool::finish(bool force_close, double mm_per_px) {
  if (!can_finish()) return std::nullopt;
  const double tol = options.close_px * mm_per_px;
  bool closed = false;
  if (points_.size() >= 3 && (points_.back() - points_.front()).norm() <= tol) {
    closed = true;
    if (points_.size() >= 4) points_.pop_back();  // the end point duplicates the start
  } else if (force_close && points_.size() >= 3) {
    closed = true;
  }
  return take(closed);
}

void DrawingTool::drop_last() {
  if (!can_drop_last()) return;
  points_.pop_back();
  if (points_.empty()) hover_.reset();
}

void DrawingTool::cancel() {
  points_.clear();
  hover_.reset();
  pressed_ = dragging_ = freehand_from_empty_ = false;
}

Contour stroke_to_contour(const Stroke& stroke, const SlicePlane& plane, int id) {
  Contour c;
  c.id = id;
  c.closed = stroke.closed;
  c.plane = plane.plane();
  c.points.reserve(stroke.points.size());
  for (const auto& p : stroke.points) c.points.push_back(plane.to_world(p));
  return c;
}

}  // namespace trusmesh
