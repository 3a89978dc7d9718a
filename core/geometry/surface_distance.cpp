// core/geometry/surface_distance.cpp — point-to-surface distances through CGAL's AABB
// tree over the mesh's triangles, and the area-sampled surface-to-surface
// statistics built on them.
#include "core/geometry/surface_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace trusmesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriangleIterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

void check_indices(const vspring::TriMesh& mesh, const char* who) {
  const Eigen::Index n = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= n)
        throw std::invalid_argument(std::string(who) + ": face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(mesh.F(f, k)) + " outside [0, " + std::to_string(n) + ")");
}

// A uniform double in [0, 1) from 53 random bits: the same sequence on every
// platform for a given seed (std::uniform_real_distribution is not).
double uniform01(std::mt19937& rng) {
  const std::uint64_t hi = rng() >> 5;  // 27 bits
  const std::uint64_t lo = rng() >> 6;  // 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

// Linear interpolation between order statistics (sorted input), q in [0, 1].
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double t = pos - static_cast<double>(i);
  return sorted[i] + t * (sorted[i + 1] - sorted[i]);
}

DistanceStats stats_of(std::vector<double> d) {
  DistanceStats s;
  s.samples = static_cast<long>(d.size());
  if (d.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double x : d) {
    sum += x;
    sum2 += x * x;
  }
  const double n = static_cast<double>(d.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  std::sort(d.begin(), d.end());
  s.p25 = percentile(d, 0.25);
  s.p50 = percentile(d, 0.50);
  s.p75 = percentile(d, 0.75);
  s.p95 = percentile(d, 0.95);
  s.max = d.back();
  return s;
}

}  // namespace

struct SurfaceDistance::Impl {
  std::vector<Triangle> triangles;  // the tree holds iterators into this: never resized after build
  Tree tree;
};

/// Builds the AABB tree (and its distance-query accelerator) over the mesh's
/// triangles, world mm. Throws std::invalid_argument for a mesh without
/// faces or with a vertex index outside [0, #V).
SurfaceDistance::SurfaceDistance(const vspring::TriMesh& mesh) : impl_(std::make_unique<Impl>()) {
  check_indices(mesh, "SurfaceDistance");
  if (mesh.F.rows() == 0) throw std::invalid_argument("SurfaceDistance: the mesh has no faces");
  auto point = [&mesh](int i) { return Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)); };
  impl_->triangles.reserve(static_cast<size_t>(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    impl_->triangles.emplace_back(point(mesh.F(f, 0)), point(mesh.F(f, 1)), point(mesh.F(f, 2)));
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  // Build the accelerator now, not lazily on the first query.
  impl_->tree.accelerate_distance_queries();
}

SurfaceDistance::~SurfaceDistance() = default;
SurfaceDistance::SurfaceDistance(SurfaceDistance&&) noexcept = default;
SurfaceDistance& SurfaceDistance::operator=(SurfaceDistance&&) noexcept = default;

double SurfaceDistance::distance(const Eigen::Vector3d& p) const {
  const Point q(p.x(), p.y(), p.z());
  return std::sqrt(CGAL::to_double(impl_->tree.squared_distance(q)));
}

Eigen::Vector3d SurfaceDistance::closest_point(const Eigen::Vector3d& p) const {
  const Point c = impl_->tree.closest_point(Point(p.x(), p.y(), p.z()));
  return {c.x(), c.y(), c.z()};
}

std::vector<double> SurfaceDistance::distances(const vspring::Points& points) const {
  std::vector<double> d(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) d[static_cast<size_t>(i)] = distance(points.row(i).transpose());
  return d;
}

/// max(1, round(area * per_mm2)) points, each on a triangle chosen with
/// probability proportional to its area and uniform within it. Throws
/// std::invalid_argument for per_mm2 <= 0 or not finite, a mesh without
/// faces or area, a bad vertex index, or more than 1e8 points.
vspring::Points sample_surface(const vspring::TriMesh& mesh, double per_mm2, unsigned seed) {
  check_indices(mesh, "sample_surface");
  if (!(per_mm2 > 0) || !std::isfinite(per_mm2))
    throw std::invalid_argument("sample_surface: density must be a positive number of points per mm^2");
  const Eigen::Index nf = mesh.F.rows();
  if (nf == 0) throw std::invalid_argument("sample_surface: the mesh has no faces");
  std::vector<double> cumulative(static_cast<size_t>(nf));
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[static_cast<size_t>(f)] = total;
  }
  if (!(total > 0) || !std::isfinite(total)) throw std::invalid_argument("sample_surface: the mesh has no area");
  const double wanted = std::round(total * per_mm2);
  if (wanted > 1e8) throw std::invalid_argument("sample_surface: more than 1e8 points requested");
  const Eigen::Index count = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(wanted));

  std::mt19937 rng(seed);
  vspring::Points out(count, 3);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double pick = uniform01(rng) * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), pick);
    if (it == cumulative.end()) --it;
    const Eigen::Index f = it - cumulative.begin();
    // Uniform in the triangle: (1 - sqrt(r1), sqrt(r1) (1 - r2), sqrt(r1) r2).
    const double s = std::sqrt(uniform01(rng));
    const double r2 = uniform01(rng);
    const double wa = 1 - s, wb = s * (1 - r2), wc = s * r2;
    out.row(i) = wa * mesh.V.row(mesh.F(f, 0)) + wb * mesh.V.row(mesh.F(f, 1)) + wc * mesh.V.row(mesh.F(f, 2));
  }
  return out;
}

DistanceStats distance_stats(std::vector<double> distances) { return stats_of(std::move(distances)); }

/// Distances (mm) from points sampled on `from` (seed 1) to the surface
/// `to`. Percentiles interpolate linearly between order statistics.
DistanceStats directed_distance(const vspring::TriMesh& from, const vspring::TriMesh& to, double per_mm2) {
  const SurfaceDistance tree(to);
  return stats_of(tree.distances(sample_surface(from, per_mm2, 1)));
}

/// Both directed samples (a to b, then b to a; seed 1 each) pooled: mean
/// over all distances, max = (sampled) Hausdorff distance, mm.
DistanceStats symmetric_distance(const vspring::TriMesh& a, const vspring::TriMesh& b, double per_mm2) {
  std::vector<double> d = SurfaceDistance(b).distances(sample_surface(a, per_mm2, 1));
  const std::vector<double> back = SurfaceDistance(a).distances(sample_surface(b, per_mm2, 1));
  d.insert(d.end(), back.begin(), back.end());
  return stats_of(std::move(d));
}

}  // namespace trusmesh
