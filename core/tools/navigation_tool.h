// core/tools/navigation_tool.h — moving through the volume in the 2D slice view, as
// a Qt-free tool with push / drag / release (the view's event handler turns
// mouse events into calls once). The convention of 3D Slicer / ITK-SNAP / MITK:
//   left-drag          tilt the plane about its origin (horizontal motion about
//                      the view's vertical axis, vertical about its horizontal axis)
//   Shift+left-drag    slide the plane within itself (the image follows the mouse)
//   Ctrl+left-drag     rotate the plane within itself about its origin
//   right-drag         zoom the 2D camera (up: in) about the pressed point
//   middle-drag        pan the 2D camera
//   wheel              move the plane along its normal, one voxel step (Shift: five)
#pragma once

#include "core/geometry/slice_plane.h"
#include "core/tools/slice_view.h"
#include "core/tools/studio_tool.h"  // MouseButton, KeyModifiers, StudioTool

#include <Eigen/Core>

namespace trusmesh {

/// What a navigation gesture changes.
enum class NavigationGesture { None, Tilt, Slide, Rotate, Zoom, Pan };

struct NavigationOptions {
  double tilt_deg_per_px = 0.25;    ///< tilt per pixel of drag
  double rotate_deg_per_px = 0.5;   ///< in-plane rotation per pixel of horizontal drag
  double zoom_per_px = 0.01;        ///< zoom factor exp(zoom_per_px * dy) per pixel
  int shift_wheel_steps = 5;        ///< voxel steps per wheel notch with Shift
};

class NavigationTool {
 public:
  NavigationOptions options;

  /// Starts a gesture at screen point `screen` (device px).
  void push(MouseButton button, KeyModifiers mods, const Eigen::Vector2d& screen);
  /// Continues it: changes `plane` (tilt, slide, rotate) or `view` (zoom,
  /// pan) for the motion since the last call. Returns the gesture (None if
  /// no gesture is active).
  NavigationGesture drag(const Eigen::Vector2d& screen, SlicePlane& plane, SliceView& view);
  void release() { gesture_ = NavigationGesture::None; }
  NavigationGesture gesture() const { return gesture_; }

  /// Moves `plane` along its normal by `notches` voxel steps of `grid`
  /// (times options.shift_wheel_steps with Shift). Returns the distance (mm).
  double wheel(double notches, KeyModifiers mods, const VoxelGrid& grid, SlicePlane& plane) const;

 private:
  NavigationGesture gesture_ = NavigationGesture::None;
  Eigen::Vector2d press_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_ = Eigen::Vector2d::Zero();
};

}  // namespace trusmesh
