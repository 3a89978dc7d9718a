// core/geometry/volume.h — a 3D scalar image in memory with its full geometry. The
// direction matrix is kept explicit everywhere (plain vtkImageData would drop
// it): world = origin + direction * diag(spacing) * index, as in ITK (LPS, mm).
#pragma once

#include "core/geometry/voxel_grid.h"

#include <Eigen/Core>
#include <Eigen/LU>  // inverse() in world_to_index
#include <cstdint>
#include <string>
#include <vector>

namespace trusmesh {

/// The pixel type a volume had in its file (the samples are held as float).
enum class PixelType { UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64 };

/// Name as in the file formats: "uint8", "int16", "float32", ...
const char* pixel_type_name(PixelType t);

/// A scalar volume. Samples are float, i fastest (index = (k*ny + j)*nx + i).
struct Volume {
  VoxelGrid grid;                    ///< geometry: origin, direction, spacing, size (world LPS mm)
  std::vector<float> data;           ///< grid.count() samples
  PixelType file_type = PixelType::Float32;  ///< what the file stored
  int file_components = 1;           ///< components in the file (RGB volumes are converted to luminance)
  std::vector<std::string> notes;    ///< conversions made while reading (e.g. "RGB converted to luminance")

  float at(int i, int j, int k) const { return data[static_cast<size_t>(grid.index(i, j, k))]; }
  /// World point (mm) of a continuous index.
  Eigen::Vector3d index_to_world(const Eigen::Vector3d& ijk) const {
    return grid.origin + grid.direction * grid.spacing.cwiseProduct(ijk);
  }
  /// Continuous index of a world point (mm).
  Eigen::Vector3d world_to_index(const Eigen::Vector3d& p) const {
    return (grid.direction * grid.spacing.asDiagonal()).inverse() * (p - grid.origin);
  }
  /// Trilinear interpolation at a world point; `outside` beyond the grid.
  float sample(const Eigen::Vector3d& world, float outside = 0.0f) const;
  /// The same at a continuous index (i, j, k); `outside` beyond the
  /// voxel-centre box (with a 1e-6 voxel allowance for rounding).
  float sample_index(const Eigen::Vector3d& ijk, float outside = 0.0f) const;
  /// Smallest and largest sample.
  std::pair<float, float> range() const;
};

}  // namespace trusmesh
