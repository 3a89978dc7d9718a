// core/assist/guidance.h — where to draw next (beyond the seed): how well each part
// of the fitted surface is supported by contour points, the least-supported
// region, and a slice plane through it that adds the most information.
// World mm throughout. No Qt, no VTK.
#pragma once

#include "core/session/session.h"
#include "vspring/mesh.h"

#include <string>
#include <optional>
#include <vector>

namespace trusmesh {

/// Distance (mm) from every vertex of `surface` to the nearest contour point
/// (the points as drawn, resampled to `spacing_mm`): the support map.
std::vector<double> support_map(const vspring::QuadMesh& surface, const std::vector<Contour>& contours, double spacing_mm = 1.0);

/// Surface area (mm^2) farther than `threshold_mm` from every contour point:
/// the part of the surface that is guessed, not seen.
double unsupported_area(const vspring::QuadMesh& surface, const std::vector<double>& support, double threshold_mm = 5.0);

struct NextPlane {
  Plane plane;                       ///< world mm: through the target, normal tangent to the surface there
  Eigen::Vector3d target;            ///< the least-supported surface point it passes through
  double target_support_mm = 0;      ///< that point's distance to the nearest contour
  Eigen::Vector3d in_plane_up;       ///< a suggested in-plane "up" (the surface normal at the target)
};

/// The plane to draw on next: through the centre of the least-supported
/// region of the surface (the vertex maximising the support distance,
/// averaged over its neighbourhood so a single spike does not win), containing
/// the surface normal there (so the slice cuts the boundary squarely), and
/// among such planes the one whose normal is farthest in angle from the
/// normals of the planes already drawn on. Throws std::invalid_argument for
/// an empty surface.
NextPlane next_plane(const vspring::QuadMesh& surface, const std::vector<Contour>& contours);

/// Before there is a surface (every contour on one plane, or a single
/// contour): a plane across the contours, to draw the second plane on. It
/// passes through the centroid of all contour points (world mm), its normal
/// is the points' longest in-plane extent (so it cuts across them in their
/// middle), and it contains the drawn plane's normal, which is in_plane_up;
/// target is the centroid, target_support_mm 0. nullopt without a contour
/// point or when the points are all at one place.
std::optional<NextPlane> plane_across_contours(const std::vector<Contour>& contours);

/// Warnings for a user who draws from one side or in one orientation only:
/// all contour planes within 20 degrees of one orientation, or all contour
/// points on one side of the surface's centre along some axis. Empty if fine.
std::vector<std::string> drawing_warnings(const vspring::QuadMesh& surface, const std::vector<Contour>& contours);

}  // namespace trusmesh
