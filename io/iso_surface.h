// io/iso_surface.h — the zero (or any) level set of a scalar field on a voxel
// grid as a watertight triangle mesh (VTK's flying edges), and the RBF
// baseline surface built on it (core/study/rbf_surface.h). World mm.
#pragma once

#include "core/study/rbf_surface.h"
#include "core/session/session.h"
#include "core/geometry/voxelize.h"
#include "vspring/mesh.h"

#include <vector>

namespace trusmesh::io {

/// The surface {values == level}: vtkFlyingEdges3D in the grid's index
/// space, mapped to world with the grid's origin, direction and spacing, the
/// largest connected component, points merged, triangles only (degenerate
/// ones dropped), oriented outward (positive signed volume). For a closed
/// result the values on the grid border must be on one side of `level`.
/// Throws std::invalid_argument for a grid/value size mismatch or when there
/// is no surface at that level.
vspring::TriMesh iso_surface(const VoxelGrid& grid, const std::vector<float>& values, double level = 0.0);

/// The RBF baseline: fit_rbf, sample_rbf_on_grid, iso_surface at 0. Throws
/// std::invalid_argument as fit_rbf does (open contours among them).
vspring::TriMesh rbf_surface(const std::vector<Contour>& contours, const RbfOptions& options = {});

}  // namespace trusmesh::io
