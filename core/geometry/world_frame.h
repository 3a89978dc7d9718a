// core/geometry/world_frame.h — the world frame every part of trusmesh works in
// (README "Frames": the image's physical space as ITK defines it, LPS, mm):
// the bound beyond which a coordinate is refused as absurd, and the flip to
// and from RAS (3D Slicer's internal frame). Header-only, Eigen only; the one
// place for both (io/ readers, the CLI's convert, the studio's exports).
#pragma once

#include "vspring/errors.h"
#include "vspring/mesh.h"

#include <Eigen/Core>

namespace trusmesh {

/// A coordinate beyond +-kMaxCoordinateMm (mm, any axis) is refused as absurd
/// (wrong units or a damaged file): contours, markups, meshes, image extents.
/// The same bound as the fit's (vspring::kMaxCoordinateMm).
inline constexpr double kMaxCoordinateMm = vspring::kMaxCoordinateMm;

/// LPS <-> RAS: x and y negated. The same flip both ways; a rotation by 180
/// degrees about z, so a mesh's faces keep their orientation.
inline Eigen::Vector3d flip_lps_ras(const Eigen::Vector3d& p) { return Eigen::Vector3d(-p.x(), -p.y(), p.z()); }

/// The same for every row of a #V by 3 point matrix, in place.
inline void flip_lps_ras(vspring::Points& V) {
  V.col(0) = -V.col(0);
  V.col(1) = -V.col(1);
}

}  // namespace trusmesh
