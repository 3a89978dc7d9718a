// core/voxelize.h — the region a closed surface encloses, sampled on a voxel
// grid (label maps, Dice overlap). Scanline parity along the grid's first
// index axis with CGAL's AABB-tree ray queries.
#pragma once

#include "vspring/mesh.h"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace trusmesh {

/// A voxel grid in world space as ITK defines it: the centre of voxel
/// (i, j, k) is origin + direction * diag(spacing) * (i, j, k).
struct VoxelGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();         ///< world mm, centre of voxel (0,0,0)
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();  ///< columns: index axes in world
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();        ///< mm
  std::array<int, 3> size{0, 0, 0};                         ///< voxels along i, j, k
  long count() const { return static_cast<long>(size[0]) * size[1] * size[2]; }
  /// Linear index of (i, j, k): i fastest, as in ITK/VTK buffers.
  long index(int i, int j, int k) const { return (static_cast<long>(k) * size[1] + j) * size[0] + i; }
  Eigen::Vector3d world(double i, double j, double k) const {
    return origin + direction * spacing.cwiseProduct(Eigen::Vector3d(i, j, k));
  }
};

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
