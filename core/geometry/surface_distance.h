// core/geometry/surface_distance.h — distances between surfaces (world mm), through
// CGAL's AABB tree.
#pragma once

#include "vspring/mesh.h"

#include <memory>
#include <vector>

namespace trusmesh {

/// Exact point-to-triangle-mesh distance queries (world mm) on a fixed mesh.
class SurfaceDistance {
 public:
  explicit SurfaceDistance(const vspring::TriMesh& mesh);  ///< builds the tree once
  ~SurfaceDistance();
  SurfaceDistance(SurfaceDistance&&) noexcept;
  SurfaceDistance& operator=(SurfaceDistance&&) noexcept;
  /// Unsigned distance of one point to the mesh, mm.
  double distance(const Eigen::Vector3d& p) const;
  /// Closest point on the mesh to p, world mm.
  Eigen::Vector3d closest_point(const Eigen::Vector3d& p) const;
  std::vector<double> distances(const vspring::Points& points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Points sampled on a triangle mesh with uniform density per unit area
/// (about `per_mm2` points per mm^2, at least one per triangle centroid is
/// not guaranteed), deterministic for a given seed. #P by 3, world mm.
vspring::Points sample_surface(const vspring::TriMesh& mesh, double per_mm2, unsigned seed = 1);

/// Directed distance statistics of `from` to `to`, in mm.
struct DistanceStats {
  double mean = 0, rms = 0, p25 = 0, p50 = 0, p75 = 0, p95 = 0, max = 0;
  long samples = 0;
};
/// Statistics of a list of distances (mm): mean, RMS, percentiles (linear
/// interpolation between order statistics), max.
DistanceStats distance_stats(std::vector<double> distances);

DistanceStats directed_distance(const vspring::TriMesh& from, const vspring::TriMesh& to, double per_mm2 = 4.0);

/// Symmetric statistics: computed on the union of both directed samples
/// (mean of all distances; max = Hausdorff distance).
DistanceStats symmetric_distance(const vspring::TriMesh& a, const vspring::TriMesh& b, double per_mm2 = 4.0);

}  // namespace trusmesh
