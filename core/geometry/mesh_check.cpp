// core/geometry/mesh_check.cpp — self-intersections of a triangle mesh with CGAL's
// exact predicates (Epick: filtered, exact decisions on double input).
//
// The mesh is built as a CGAL::Surface_mesh and handed to
// Polygon_mesh_processing::self_intersections. Surface_mesh can only hold an
// oriented 2-manifold (with boundary); for anything it rejects (a
// non-manifold or misoriented edge, a face with a repeated corner) the same
// test is run on the polygon soup: the box intersection CGAL uses inside
// self_intersections plus the same per-pair rules, with "shared vertex" and
// "shared edge" decided by vertex index instead of by half-edge.
#include "core/geometry/mesh_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <boost/iterator/function_output_iterator.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace trusmesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Segment = K::Segment_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

std::vector<Point> to_points(const vspring::Points& V) {
  std::vector<Point> p;
  p.reserve(static_cast<size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) p.emplace_back(V(i, 0), V(i, 1), V(i, 2));
  return p;
}

void check_indices(const vspring::TriMesh& mesh) {
  const Eigen::Index n = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= n)
        throw std::invalid_argument("count_self_intersections: face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(mesh.F(f, k)) + " outside [0, " + std::to_string(n) + ")");
}

// The Surface_mesh of the input, or false if Surface_mesh cannot represent
// it (non-manifold or misoriented edges, repeated corners).
bool build_surface_mesh(const std::vector<Point>& points, const vspring::Triangles& F, SurfaceMesh& sm) {
  sm.reserve(static_cast<SurfaceMesh::size_type>(points.size()),
             static_cast<SurfaceMesh::size_type>(3 * F.rows()),
             static_cast<SurfaceMesh::size_type>(F.rows()));
  std::vector<SurfaceMesh::Vertex_index> vi;
  vi.reserve(points.size());
  for (const Point& p : points) vi.push_back(sm.add_vertex(p));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) return false;
    if (sm.add_face(vi[static_cast<size_t>(a)], vi[static_cast<size_t>(b)], vi[static_cast<size_t>(c)]) ==
        SurfaceMesh::null_face())
      return false;
  }
  return true;
}

long count_with_surface_mesh(const SurfaceMesh& sm) {
  long count = 0;
  auto counter = boost::make_function_output_iterator(
      [&count](const std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>&) { ++count; });
  CGAL::Polygon_mesh_processing::self_intersections<CGAL::Sequential_tag>(sm, counter);
  return count;
}

// The per-pair rule of CGAL's self_intersections (do_faces_intersect), with
// shared corners found by vertex index.
bool soup_faces_intersect(const std::vector<Point>& P, const std::array<int, 3>& f, const std::array<int, 3>& g) {
  int shared = 0;
  int fi = -1, gj = -1;  // positions of one shared corner
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (f[i] == g[j]) {
        ++shared;
        fi = i;
        gj = j;
      }
  const Point& f0 = P[static_cast<size_t>(f[0])];
  const Point& f1 = P[static_cast<size_t>(f[1])];
  const Point& f2 = P[static_cast<size_t>(f[2])];
  const Point& g0 = P[static_cast<size_t>(g[0])];
  const Point& g1 = P[static_cast<size_t>(g[1])];
  const Point& g2 = P[static_cast<size_t>(g[2])];
  if (shared >= 3) return true;  // the same triangle twice
  if (shared == 2) {
    // Shared edge p-q; r and s the unshared corners of f and g. The
    // triangles overlap only if they are coplanar and fold onto each other.
    int r = -1, s = -1;
    for (int i = 0; i < 3; ++i)
      if (f[i] != g[0] && f[i] != g[1] && f[i] != g[2]) r = f[i];
    for (int j = 0; j < 3; ++j)
      if (g[j] != f[0] && g[j] != f[1] && g[j] != f[2]) s = g[j];
    int p = -1, q = -1;
    for (int i = 0; i < 3; ++i)
      if (f[i] != r) (p < 0 ? p : q) = f[i];
    const Point& pp = P[static_cast<size_t>(p)];
    const Point& pq = P[static_cast<size_t>(q)];
    const Point& pr = P[static_cast<size_t>(r)];
    const Point& ps = P[static_cast<size_t>(s)];
    return CGAL::coplanar(pp, pq, pr, ps) && CGAL::coplanar_orientation(pp, pq, pr, ps) == CGAL::POSITIVE;
  }
  const Triangle tf(f0, f1, f2);
  const Triangle tg(g0, g1, g2);
  if (shared == 1) {
    // Shared corner: they intersect elsewhere iff an opposite side of one
    // meets the other triangle.
    const Segment sf(P[static_cast<size_t>(f[(fi + 1) % 3])], P[static_cast<size_t>(f[(fi + 2) % 3])]);
    const Segment sg(P[static_cast<size_t>(g[(gj + 1) % 3])], P[static_cast<size_t>(g[(gj + 2) % 3])]);
    return CGAL::do_intersect(tf, sg) || CGAL::do_intersect(tg, sf);
  }
  return CGAL::do_intersect(tf, tg);
}

long count_on_soup(const std::vector<Point>& P, const vspring::Triangles& F) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int, CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;
  long count = 0;
  std::vector<Box> boxes;
  boxes.reserve(static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Point& a = P[static_cast<size_t>(F(f, 0))];
    const Point& b = P[static_cast<size_t>(F(f, 1))];
    const Point& c = P[static_cast<size_t>(F(f, 2))];
    if (CGAL::collinear(a, b, c))
      ++count;  // degenerate: reported as intersecting itself, as self_intersections does
    else
      boxes.emplace_back(a.bbox() + b.bbox() + c.bbox(), static_cast<int>(f));
  }
  std::vector<const Box*> ptr;
  ptr.reserve(boxes.size());
  for (const Box& b : boxes) ptr.push_back(&b);
  auto corners = [&F](int f) { return std::array<int, 3>{F(f, 0), F(f, 1), F(f, 2)}; };
  auto callback = [&](const Box* a, const Box* b) {
    if (soup_faces_intersect(P, corners(a->info()), corners(b->info()))) ++count;
  };
  CGAL::box_self_intersection_d<CGAL::Sequential_tag>(ptr.begin(), ptr.end(), callback, std::ptrdiff_t(2000));
  return count;
}

}  // namespace

/// Pairs of triangles (world mm) that intersect other than at a vertex or
/// edge they share by index (coincident but distinct vertices are not
/// shared). Each degenerate (collinear) triangle adds one (f, f) pair. Throws
/// std::invalid_argument for a vertex index outside [0, #V).
long count_self_intersections(const vspring::TriMesh& mesh) {
  check_indices(mesh);
  if (mesh.F.rows() == 0) return 0;
  const std::vector<Point> points = to_points(mesh.V);
  SurfaceMesh sm;
  if (build_surface_mesh(points, mesh.F, sm)) return count_with_surface_mesh(sm);
  return count_on_soup(points, mesh.F);
}

/// Topology, measures and self-intersections of a triangle mesh (world mm).
MeshCheck check_mesh(const vspring::TriMesh& mesh) {
  MeshCheck c;
  c.stats = vspring::mesh_stats(mesh);
  c.self_intersections = count_self_intersections(mesh);
  return c;
}

/// Stats of the quad mesh itself (faces = quads; area and volume of the
/// shorter-diagonal triangulation); self-intersections of that
/// triangulation (vspring::triangulate).
MeshCheck check_mesh(const vspring::QuadMesh& mesh) {
  MeshCheck c;
  c.stats = vspring::mesh_stats(mesh);
  c.self_intersections = count_self_intersections(vspring::triangulate(mesh));
  return c;
}

}  // namespace trusmesh
