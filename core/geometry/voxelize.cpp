#include "core/geometry/voxelize.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trusmesh {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
}  // namespace

VoxelGrid bounding_grid(const std::vector<const vspring::TriMesh*>& meshes, double voxel_mm) {
  if (!(voxel_mm > 0)) throw std::invalid_argument("bounding_grid: voxel size must be > 0");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto* m : meshes) {
    if (!m || m->V.rows() == 0) continue;
    lo = lo.cwiseMin(m->V.colwise().minCoeff().transpose());
    hi = hi.cwiseMax(m->V.colwise().maxCoeff().transpose());
  }
  if (!(lo.array() <= hi.array()).all()) throw std::invalid_argument("bounding_grid: no vertices");
  VoxelGrid g;
  g.spacing = Eigen::Vector3d::Constant(voxel_mm);
  g.origin = lo - Eigen::Vector3d::Constant(2 * voxel_mm);
  for (int a = 0; a < 3; ++a) g.size[static_cast<size_t>(a)] = static_cast<int>(std::ceil((hi(a) - lo(a)) / voxel_mm)) + 5;
  if (g.count() > 2'000'000'000L) throw std::invalid_argument("bounding_grid: grid too large for this voxel size");
  return g;
}

std::vector<std::uint8_t> voxelize(const vspring::TriMesh& mesh, const VoxelGrid& grid) {
  std::vector<std::uint8_t> out(static_cast<size_t>(grid.count()), 0);
  if (mesh.F.rows() == 0 || grid.count() == 0) return out;
  std::vector<Triangle> tris;
  tris.reserve(static_cast<size_t>(mesh.F.rows()));
  auto P = [&](int i) { return K::Point_3(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)); };
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Triangle t(P(mesh.F(f, 0)), P(mesh.F(f, 1)), P(mesh.F(f, 2)));
    if (!t.is_degenerate()) tris.push_back(t);
  }
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  const Eigen::Vector3d axis = grid.direction.col(0).normalized();
  const double step = grid.spacing(0);
  // A tiny, irrational offset of every scanline keeps rays off mesh edges
  // and vertices (where a hit could be counted twice or not at all).
  const double jitter = 1e-6 * grid.spacing.minCoeff();
  std::vector<double> hits;
  for (int k = 0; k < grid.size[2]; ++k)
    for (int j = 0; j < grid.size[1]; ++j) {
      const Eigen::Vector3d start = grid.world(-1.0, j + 0.7071067811 * jitter, k + 0.5772156649 * jitter);
      const K::Ray_3 ray(K::Point_3(start.x(), start.y(), start.z()), K::Vector_3(axis.x(), axis.y(), axis.z()));
      if (!tree.do_intersect(ray)) continue;
      std::vector<Tree::Intersection_and_primitive_id<K::Ray_3>::Type> found;
      tree.all_intersections(ray, std::back_inserter(found));
      hits.clear();
      for (const auto& f : found)
        if (const K::Point_3* p = boost::get<K::Point_3>(&f.first)) {
          const Eigen::Vector3d q(p->x(), p->y(), p->z());
          hits.push_back((q - start).dot(axis) / step - 1.0);  // in index units along i
        }
      std::sort(hits.begin(), hits.end());
      // Hits closer than 1e-9 voxel are one crossing seen by two triangles.
      hits.erase(std::unique(hits.begin(), hits.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }), hits.end());
      for (size_t h = 0; h + 1 < hits.size(); h += 2) {
        const int i0 = std::max(0, static_cast<int>(std::ceil(hits[h])));
        const int i1 = std::min(grid.size[0] - 1, static_cast<int>(std::floor(hits[h + 1])));
        for (int i = i0; i <= i1; ++i) out[static_cast<size_t>(grid.index(i, j, k))] = 1;
      }
    }
  return out;
}

double dice(const vspring::TriMesh& a, const vspring::TriMesh& b, double voxel_mm) {
  const VoxelGrid g = bounding_grid({&a, &b}, voxel_mm);
  const auto va = voxelize(a, g), vb = voxelize(b, g);
  long na = 0, nb = 0, both = 0;
  for (size_t i = 0; i < va.size(); ++i) {
    na += va[i];
    nb += vb[i];
    both += va[i] & vb[i];
  }
  return na + nb ? 2.0 * static_cast<double>(both) / static_cast<double>(na + nb) : 1.0;
}

}  // namespace trusmesh
