// vspring/template.h — the quad-sphere template M0 of the seed (Sec. 2.2.1)
// and its placement from the contours.
#pragma once

#include "vspring/mesh.h"

#include <Eigen/Core>
#include <vector>

namespace vspring {

/// Unit quad sphere made from a cube with n x n quads per face: 6 n^2 quads,
/// 6 n^2 + 2 vertices, Euler characteristic 2, outward orientation. Vertices
/// are spread by the equal-angle (gnomonic) cube map, so that quads near the
/// cube's corners are not crowded the way a plainly normalised cube's are.
/// n = 8 is the seed's 384-quad template. Throws std::invalid_argument if
/// n < 1 or n > 256.
QuadMesh quad_sphere(int n);

/// An ellipsoid frame: world point = center + axes * diag(radii) * unit point.
struct EllipsoidFrame {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();      ///< world mm
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();    ///< orthonormal columns, det +1
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();       ///< mm, along each column of axes
};

/// The starting ellipsoid for a set of contour points (#P by 3, world mm):
/// principal axes of the points about their centroid; along each axis the
/// centre is the middle of the points' extent and the radius half of it (a
/// partial contour set does not pull the centre towards its side). Radii are
/// kept at least `min_radius_fraction` of the largest one so that a thin
/// point set still gives a closed volume. Throws std::invalid_argument for
/// fewer than 3 points.
EllipsoidFrame initial_frame(const Points& points, double min_radius_fraction = 0.3);

/// Maps a unit-sphere mesh through an ellipsoid frame (world mm).
QuadMesh place_on_frame(const QuadMesh& unit_sphere, const EllipsoidFrame& frame);

}  // namespace vspring
