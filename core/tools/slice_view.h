// core/tools/slice_view.h — the 2D slice view's camera as plain math: which part of
// the plane (mm) the view's pixels show. No Qt, no VTK.
//
// Screen coordinates are the view's device pixels, origin at the top-left,
// y down, continuous: pixel (px, py) covers [px, px+1) x [py, py+1) and its
// centre is (px + 0.5, py + 0.5). Plane coordinates are (u, v) mm
// (core/geometry/slice_plane.h), v up.
#pragma once

#include "core/geometry/slice_plane.h"  // SliceGrid

#include <Eigen/Core>
#include <vector>

namespace trusmesh {

/// The 2D camera: viewport size, the plane point at the viewport's centre and
/// the zoom (mm per pixel).
struct SliceView {
  int width = 1;                                     ///< viewport, device pixels
  int height = 1;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< plane mm at the viewport's centre
  double mm_per_px = 1;                              ///< zoom, > 0

  /// Plane coordinates (mm) of a screen point (device px, y down).
  Eigen::Vector2d screen_to_plane(const Eigen::Vector2d& s) const {
    return {center.x() + (s.x() - 0.5 * width) * mm_per_px, center.y() - (s.y() - 0.5 * height) * mm_per_px};
  }
  /// Screen point (device px) of plane coordinates (mm).
  Eigen::Vector2d plane_to_screen(const Eigen::Vector2d& p) const {
    return {0.5 * width + (p.x() - center.x()) / mm_per_px, 0.5 * height - (p.y() - center.y()) / mm_per_px};
  }
  /// The grid whose pixels are exactly the viewport's pixels: grid pixel
  /// (i, j) is screen pixel (i, height - 1 - j), and its centre is the plane
  /// point of that screen pixel's centre.
  SliceGrid pixel_grid() const;
  /// Multiplies mm_per_px by `factor` keeping the plane point under screen
  /// point `about` where it is.
  void zoom(double factor, const Eigen::Vector2d& about);
  /// Moves the camera so that the content follows a mouse motion of `d` px.
  void pan(const Eigen::Vector2d& d) { center += Eigen::Vector2d(-d.x(), d.y()) * mm_per_px; }
  /// Centres and zooms so that the box [lo, hi] (plane mm) fills the viewport
  /// with a margin (fraction of the box, each side).
  void fit(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin = 0.03);
  /// fit() to the bounding box of a polygon (plane mm); no-op if empty.
  void fit(const std::vector<Eigen::Vector2d>& polygon, double margin = 0.03);
  /// Changes the viewport size keeping centre and zoom.
  void resize(int w, int h) {
    width = w > 0 ? w : 1;
    height = h > 0 ? h : 1;
  }
};

}  // namespace trusmesh
