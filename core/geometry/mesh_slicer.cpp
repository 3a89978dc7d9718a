// core/geometry/mesh_slicer.cpp — plane cuts of a triangle mesh (core/geometry/mesh_slicer.h)
// with CGAL's Polygon_mesh_slicer on an AABB tree of the mesh's edges.
#include "core/geometry/mesh_slicer.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside boost::graph (used by
// CGAL's slicer) where it is inlined into this file; silence that one.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <CGAL/AABB_halfedge_graph_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>  // cross

#include <algorithm>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace trusmesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<K::Point_3>;
using EdgeTree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_halfedge_graph_segment_primitive<CgalMesh>>>;
using Slicer = CGAL::Polygon_mesh_slicer<CgalMesh, K>;  // its default tree type is EdgeTree

/// Twice the signed area vector of a closed polygon.
Eigen::Vector3d area_vector(const vspring::Points& P) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const Eigen::Index n = P.rows();
  if (n < 3) return a;
  const Eigen::Vector3d p0 = P.row(0).transpose();
  for (Eigen::Index i = 1; i + 1 < n; ++i)
    a += (P.row(i).transpose() - p0).cross(P.row(i + 1).transpose() - p0);
  return a;
}

double polyline_length(const vspring::Points& P, bool closed) {
  double L = 0;
  for (Eigen::Index i = 0; i + 1 < P.rows(); ++i) L += (P.row(i + 1) - P.row(i)).norm();
  if (closed && P.rows() > 1) L += (P.row(0) - P.row(P.rows() - 1)).norm();
  return L;
}

}  // namespace

struct MeshSlicer::Impl {
  CgalMesh mesh;
  std::unique_ptr<EdgeTree> tree;  // refers to mesh: Impl never moves
  std::unique_ptr<Slicer> slicer;  // refers to mesh and tree
};

MeshSlicer::MeshSlicer(const vspring::TriMesh& tm) : impl_(std::make_unique<Impl>()) {
  CgalMesh& sm = impl_->mesh;
  sm.reserve(static_cast<CgalMesh::size_type>(tm.V.rows()), static_cast<CgalMesh::size_type>(3 * tm.F.rows()),
             static_cast<CgalMesh::size_type>(tm.F.rows()));
  std::vector<CgalMesh::Vertex_index> vi(static_cast<size_t>(tm.V.rows()));
  for (Eigen::Index i = 0; i < tm.V.rows(); ++i)
    vi[static_cast<size_t>(i)] = sm.add_vertex(K::Point_3(tm.V(i, 0), tm.V(i, 1), tm.V(i, 2)));
  for (Eigen::Index f = 0; f < tm.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c)
      if (tm.F(f, c) < 0 || tm.F(f, c) >= tm.V.rows())
        throw std::invalid_argument("MeshSlicer: face " + std::to_string(f) + " has a vertex index out of range");
    const auto face = sm.add_face(vi[static_cast<size_t>(tm.F(f, 0))], vi[static_cast<size_t>(tm.F(f, 1))],
                                  vi[static_cast<size_t>(tm.F(f, 2))]);
    if (face == CgalMesh::null_face())
      throw std::invalid_argument("MeshSlicer: face " + std::to_string(f) +
                                  " cannot be added (non-manifold or inconsistently oriented mesh)");
  }
  // Built here, not lazily at the first cut, so that const queries do not
  // write (concurrent use) and the cost is paid once, up front.
  impl_->tree = std::make_unique<EdgeTree>(edges(sm).first, edges(sm).second, sm);
  impl_->tree->build();
  impl_->slicer = std::make_unique<Slicer>(sm, *impl_->tree);
}

MeshSlicer::~MeshSlicer() = default;
MeshSlicer::MeshSlicer(MeshSlicer&&) noexcept = default;
MeshSlicer& MeshSlicer::operator=(MeshSlicer&&) noexcept = default;

std::vector<vspring::Points> MeshSlicer::loops(const Plane& plane) const {
  std::vector<vspring::Points> out;
  if (!(plane.normal.norm() > 0)) throw std::invalid_argument("MeshSlicer: plane normal is zero");
  const Eigen::Vector3d n = plane.normal;
  const K::Plane_3 cp(K::Point_3(plane.origin.x(), plane.origin.y(), plane.origin.z()),
                      K::Vector_3(n.x(), n.y(), n.z()));
  std::vector<std::vector<K::Point_3>> polylines;
  (*impl_->slicer)(cp, std::back_inserter(polylines));
  for (const auto& pl : polylines) {
    if (pl.size() < 4 || pl.front() != pl.back()) continue;  // open, or degenerate
    const Eigen::Index m = static_cast<Eigen::Index>(pl.size()) - 1;
    vspring::Points P(m, 3);
    for (Eigen::Index i = 0; i < m; ++i) {
      const K::Point_3& q = pl[static_cast<size_t>(i)];
      P.row(i) << q.x(), q.y(), q.z();
    }
    if (area_vector(P).dot(n) < 0) P = P.colwise().reverse().eval();
    out.push_back(std::move(P));
  }
  std::vector<double> len(out.size());
  for (size_t i = 0; i < out.size(); ++i) len[i] = polyline_length(out[i], true);
  std::vector<size_t> order(out.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return len[x] > len[y]; });
  std::vector<vspring::Points> sorted;
  sorted.reserve(out.size());
  for (size_t i : order) sorted.push_back(std::move(out[i]));
  return sorted;
}

vspring::Points MeshSlicer::loop(const Plane& plane) const {
  std::vector<vspring::Points> all = loops(plane);
  if (all.empty()) return vspring::Points(0, 3);
  return std::move(all.front());
}

vspring::Points cut_loop(const vspring::TriMesh& mesh, const Plane& plane) { return MeshSlicer(mesh).loop(plane); }

}  // namespace trusmesh
