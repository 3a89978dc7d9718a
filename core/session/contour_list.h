// core/session/contour_list.h — what the studio's contour list and views need to
// know about the session's contours, as plain functions: rows for the list,
// which contours lie on the current plane, where the others cross it, the
// plane to move to when one is selected. No Qt, no VTK. (The undo history
// of session snapshots is core/session/history.h.)
#pragma once

#include "core/session/session.h"
#include "core/geometry/slice_plane.h"

#include <Eigen/Core>
#include <cstddef>
#include <set>
#include <string>
#include <vector>

namespace trusmesh {

/// One row of the contour list.
struct ContourRow {
  int id = 0;
  bool closed = false;
  double length_mm = 0;   ///< including the closing segment of a closed contour
  std::size_t points = 0;
  std::string plane;      ///< describe_plane() of the contour's plane ("" if it has none)
  bool visible = true;
};

/// Length (mm) of a polyline, including the closing segment if `closed`.
double polyline_length(const std::vector<Eigen::Vector3d>& points, bool closed);

/// The rows, in session order. `hidden` holds the ids of hidden contours.
std::vector<ContourRow> contour_rows(const Session& session, const VoxelGrid* grid, const std::set<int>& hidden);

/// 1 + the largest contour id (1 for an empty session).
int next_contour_id(const Session& session);

/// Index of the contour with `id` in session.contours, or -1.
int find_contour(const Session& session, int id);

/// The plane a contour lies on: its stored plane, or else the least-squares
/// plane of its points (through their centroid). Throws std::invalid_argument
/// for fewer than 3 non-collinear points without a stored plane.
Plane contour_plane(const Contour& c);

/// Whether every point of `c` is within `tol_mm` of `plane` and its plane's
/// normal within `tol_deg` of the plane's (either sign).
bool lies_on_plane(const Contour& c, const SlicePlane& plane, double tol_mm, double tol_deg = 0.5);

/// Where the polyline of `c` crosses `plane`: the crossing points in plane
/// coordinates (mm), one per segment that changes side.
std::vector<Eigen::Vector2d> plane_crossings(const Contour& c, const SlicePlane& plane);

/// The view of a contour: its plane, through the centre of its points'
/// bounding box projected onto it, with e1 as close to `current.e1()` as the
/// plane allows (so selecting a contour turns the view as little as possible).
SlicePlane plane_for_contour(const Contour& c, const SlicePlane& current);

}  // namespace trusmesh
