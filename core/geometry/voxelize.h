// core/geometry/voxelize.h — the region a closed surface encloses, sampled on a voxel
// grid (label maps, Dice overlap). Scanline parity along the grid's first
// index axis with CGAL's AABB-tree ray queries.
#pragma once

#include "core/geometry/voxel_grid.h"
#include "vspring/mesh.h"

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace trusmesh {

/// An axis-aligned grid of isotropic `voxel_mm` voxels covering the boxes of
/// the given meshes plus a margin of two voxels.
VoxelGrid bounding_grid(const std::vector<const vspring::TriMesh*>& meshes, double voxel_mm);

/// 1 for every voxel whose centre is inside the closed mesh, else 0 (i
/// fastest). The mesh must be closed; orientation does not matter.
std::vector<std::uint8_t> voxelize(const vspring::TriMesh& mesh, const VoxelGrid& grid);

/// Dice coefficient 2|A∩B| / (|A| + |B|) of the volumes two closed meshes
/// enclose, voxelised at `voxel_mm` (world mm) on a common grid.
double dice(const vspring::TriMesh& a, const vspring::TriMesh& b, double voxel_mm = 0.25);

}  // namespace trusmesh
