// core/geometry/voxel_grid.h — the geometry of a voxel grid in world space (image
// volumes, label maps, the reslicer's and the RBF baseline's grids). Plain
// data, Eigen only.
#pragma once

#include <Eigen/Core>
#include <array>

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

}  // namespace trusmesh
