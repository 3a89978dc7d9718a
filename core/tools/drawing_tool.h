// core/tools/drawing_tool.h — the contour drawing tool as a Qt-free state machine
// (push / drag / release from the view's event handler, plus the keyboard
// actions). Points are plane coordinates (mm, core/geometry/slice_plane.h); pixel
// tolerances are converted with the view's mm_per_px given on each call.
//
//   - A left-drag that starts with no stroke in progress draws a freehand
//     stroke, finished on release (closed if released near its start).
//   - Clicks add polyline points; a drag while a polyline is in progress
//     appends a freehand stretch to it.
//   - finish() (double-click / Enter) ends the stroke: closed if the last
//     point is near the first (or when asked, Shift+Enter).
//   - drop_last() (Backspace) removes the last point; cancel() (Esc) drops it all.
#pragma once

#include "core/session/session.h"
#include "core/geometry/slice_plane.h"

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace trusmesh {

/// A finished stroke in plane coordinates (mm).
struct Stroke {
  std::vector<Eigen::Vector2d> points;
  bool closed = false;
};

/// Tolerances of the drawing tool, in screen pixels.
struct DrawingOptions {
  double drag_threshold_px = 3;    ///< a press that moves further than this is a drag, not a click
  double freehand_spacing_px = 2;  ///< a freehand stroke records a point every this many pixels
  double close_px = 12;            ///< finishing within this distance of the first point closes the loop
};

class DrawingTool {
 public:
  DrawingOptions options;

  /// Left button pressed at plane point `p`.
  void push(const Eigen::Vector2d& p, double mm_per_px);
  /// Pointer moved to `p` with the button held.
  void drag(const Eigen::Vector2d& p, double mm_per_px);
  /// Button released at `p`. Returns the stroke if this finished one (a
  /// freehand stroke started from nothing).
  std::optional<Stroke> release(const Eigen::Vector2d& p, double mm_per_px);
  /// Pointer moved to `p` with no button (the rubber band to the next point).
  void hover(const Eigen::Vector2d& p) { hover_ = p; }
  /// Finishes the stroke (double-click, Enter; `force_close` for Shift+Enter).
  /// Needs can_finish(); otherwise returns nothing and changes nothing.
  std::optional<Stroke> finish(bool force_close, double mm_per_px);
  /// Removes the last point (Backspace); the stroke ends when none is left.
  void drop_last();
  /// Drops the stroke in progress (Esc).
  void cancel();

  bool active() const { return !points_.empty() || pressed_; }  ///< a stroke is in progress
  bool pressed() const { return pressed_; }
  bool can_finish() const { return points_.size() >= 2 && !pressed_; }
  bool can_close() const { return points_.size() >= 3 && !pressed_; }
  bool can_drop_last() const { return !points_.empty() && !pressed_; }
  bool can_cancel() const { return active(); }
  /// The stroke in progress (plane mm), and the hover point if any.
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::optional<Eigen::Vector2d>& hover_point() const { return hover_; }

 private:
  void add(const Eigen::Vector2d& p, double min_dist);
  Stroke take(bool closed);

  std::vector<Eigen::Vector2d> points_;
  std::optional<Eigen::Vector2d> hover_;
  bool pressed_ = false;
  bool dragging_ = false;
  bool freehand_from_empty_ = false;
  Eigen::Vector2d press_ = Eigen::Vector2d::Zero();
};

/// The contour a stroke becomes: its points on `plane` in world mm, the plane
/// stored with it, and the given id.
Contour stroke_to_contour(const Stroke& stroke, const SlicePlane& plane, int id);

}  // namespace trusmesh
