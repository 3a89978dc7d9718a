#include "core/tools/navigation_tool.h"

#include <cmath>

namespace trusmesh {

void NavigationTool::push(MouseButton button, KeyModifiers mods, const Eigen::Vector2d& screen) {
  press_ = last_ = screen;
  switch (button) {
    case MouseButton::Left:
      gesture_ = mods.shift ? NavigationGesture::Slide : mods.ctrl ? NavigationGesture::Rotate : NavigationGesture::Tilt;
      break;
    case MouseButton::Middle: gesture_ = NavigationGesture::Pan; break;
    case MouseButton::Right: gesture_ = NavigationGesture::Zoom; break;
  }
}

NavigationGesture NavigationTool::drag(const Eigen::Vector2d& screen, SlicePlane& plane, SliceView& view) {
  const Eigen::Vector2d d = screen - last_;
  last_ = screen;
  const double deg = M_PI / 180.0;
  switch (gesture_) {
    case NavigationGesture::None: break;
    case NavigationGesture::Tilt:
      // Dragging right turns the plane's right half away from the viewer;
      // dragging down turns its upper half towards the viewer.
      plane.tilt(d.x() * options.tilt_deg_per_px * deg, d.y() * options.tilt_deg_per_px * deg);
      break;
    case NavigationGesture::Slide:
      // The image follows the mouse: the origin moves the other way.
      plane.slide(Eigen::Vector2d(-d.x(), d.y()) * view.mm_per_px);
      break;
    case NavigationGesture::Rotate: plane.rotate_in_plane(-d.x() * options.rotate_deg_per_px * deg); break;
    case NavigationGesture::Zoom: view.zoom(std::exp(d.y() * options.zoom_per_px), press_); break;
    case NavigationGesture::Pan: view.pan(d); break;
  }
  return gesture_;
}

double NavigationTool::wheel(double notches, KeyModifiers mods, const VoxelGrid& grid, SlicePlane& plane) const {
  const double mm = notches * (mods.shift ? options.shift_wheel_steps : 1) * voxel_step(grid, plane.normal());
  plane.translate_along_normal(mm);
  return mm;
}

}  // namespace trusmesh
