#include "core/geometry/volume.h"

#include <algorithm>
#include <cmath>

namespace trusmesh {

const char* pixel_type_name(PixelType t) {
  switch (t) {
    case PixelType::UInt8: return "uint8";
    case PixelType::Int8: return "int8";
    case PixelType::UInt16: return "uint16";
    case PixelType::Int16: return "int16";
    case PixelType::UInt32: return "uint32";
    case PixelType::Int32: return "int32";
    case PixelType::Float32: return "float32";
    case PixelType::Float64: return "float64";
  }
  return "unknown";
}

float Volume::sample(const Eigen::Vector3d& world, float outside) const {
  return sample_index(world_to_index(world), outside);
}

float Volume::sample_index(const Eigen::Vector3d& ijk, float outside) const {
  Eigen::Vector3d c = ijk;
  const int nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  // A point on the first or last slice (e.g. index_to_world(0, j, k)) comes
  // back from world_to_index a rounding error outside: allow 1e-6 voxel.
  constexpr double eps = 1e-6;
  if (!(c.x() >= -eps && c.y() >= -eps && c.z() >= -eps && c.x() <= nx - 1 + eps && c.y() <= ny - 1 + eps &&
        c.z() <= nz - 1 + eps))
    return outside;
  c = c.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(Eigen::Vector3d(nx - 1, ny - 1, nz - 1));
  const int i = std::min(static_cast<int>(c.x()), std::max(nx - 2, 0));
  const int j = std::min(static_cast<int>(c.y()), std::max(ny - 2, 0));
  const int k = std::min(static_cast<int>(c.z()), std::max(nz - 2, 0));
  const double fx = c.x() - i, fy = c.y() - j, fz = c.z() - k;
  auto v = [&](int a, int b, int d) {
    return static_cast<double>(at(std::min(i + a, nx - 1), std::min(j + b, ny - 1), std::min(k + d, nz - 1)));
  };
  const double c00 = v(0, 0, 0) * (1 - fx) + v(1, 0, 0) * fx, c10 = v(0, 1, 0) * (1 - fx) + v(1, 1, 0) * fx;
  const double c01 = v(0, 0, 1) * (1 - fx) + v(1, 0, 1) * fx, c11 = v(0, 1, 1) * (1 - fx) + v(1, 1, 1) * fx;
  const double c0 = c00 * (1 - fy) + c10 * fy, c1 = c01 * (1 - fy) + c11 * fy;
  return static_cast<float>(c0 * (1 - fz) + c1 * fz);
}

std::pair<float, float> Volume::range() const {
  if (data.empty()) return {0.0f, 0.0f};
  const auto [lo, hi] = std::minmax_element(data.begin(), data.end());
  return {*lo, *hi};
}

}  // namespace trusmesh
