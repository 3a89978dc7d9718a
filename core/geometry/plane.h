// core/geometry/plane.h — a plane in world coordinates as a point and a unit normal:
// the slice a contour was drawn on (core/session/session.h), the cut of a mesh
// (core/geometry/mesh_slicer.h), the state the studio's oblique SlicePlane is stored
// as (core/geometry/slice_plane.h). Header-only, Eigen only.
#pragma once

#include <Eigen/Core>

namespace trusmesh {

/// A slice plane in world coordinates (LPS, mm).
struct Plane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< a point on the plane, world mm
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< unit normal, world
};

}  // namespace trusmesh
