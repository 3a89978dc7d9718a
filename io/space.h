// io/space.h — the patient coordinate system a file's coordinates are in.
// trusmesh's world is LPS mm throughout; files from 3D Slicer may be RAS.
#pragma once

#include "core/geometry/world_frame.h"

namespace trusmesh::io {

/// A patient coordinate system of a file (world axes; millimetres).
enum class Space {
  LPS,  ///< x Left, y Posterior, z Superior (DICOM, ITK, trusmesh)
  RAS,  ///< x Right, y Anterior, z Superior (3D Slicer's internal frame): LPS with x and y negated
};

/// "LPS" or "RAS".
inline const char* space_name(Space space) { return space == Space::RAS ? "RAS" : "LPS"; }

/// A point from world LPS to `space` or back (the same flip both ways; LPS: as is).
inline Eigen::Vector3d in_space(const Eigen::Vector3d& p, Space space) {
  return space == Space::RAS ? flip_lps_ras(p) : p;
}

/// The same for every row of a #V by 3 point matrix, in place.
inline void to_space(vspring::Points& V, Space space) {
  if (space == Space::RAS) flip_lps_ras(V);
}

}  // namespace trusmesh::io
