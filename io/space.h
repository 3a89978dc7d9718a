// io/space.h — the patient coordinate system a file's coordinates are in.
// trusmesh's world is LPS mm throughout; files from 3D Slicer may be RAS.
#pragma once

namespace trusmesh::io {

/// A patient coordinate system of a file (world axes; millimetres).
enum class Space {
  LPS,  ///< x Left, y Posterior, z Superior (DICOM, ITK, trusmesh)
  RAS,  ///< x Right, y Anterior, z Superior (3D Slicer's internal frame): LPS with x and y negated
};

/// "LPS" or "RAS".
inline const char* space_name(Space space) { return space == Space::RAS ? "RAS" : "LPS"; }

}  // namespace trusmesh::io
