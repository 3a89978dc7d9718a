// vspring/validate.cpp — topology (edge map, Euler characteristic,
// orientation) and measures (area, enclosed volume) of triangle and quad
// meshes. Eigen and the standard library only.
#include "vspring/validate.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace vspring {
namespace {

// One face's use of an undirected edge: the edge's key (lo * n + hi) and
// whether the face runs lo -> hi (+1) or hi -> lo (-1).
struct EdgeUse {
  std::uint64_t key;
  int direction;
  bool operator<(const EdgeUse& o) const { return key < o.key; }
};

// Rows of F as polygons with K corners each; counts edges and orientation.
template <typename FaceMatrix>
void topology(const FaceMatrix& F, Eigen::Index num_vertices, MeshStats& s) {
  const Eigen::Index K = F.cols();
  const auto n = static_cast<std::uint64_t>(num_vertices);
  std::vector<char> referenced(static_cast<size_t>(num_vertices), 0);
  std::vector<EdgeUse> uses;
  uses.reserve(static_cast<size_t>(F.rows() * K));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (Eigen::Index k = 0; k < K; ++k) {
      const int a = F(f, k);
      const int b = F(f, (k + 1) % K);
      if (a < 0 || a >= num_vertices)
        throw std::invalid_argument("mesh_stats: face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(a) + " outside [0, " + std::to_string(num_vertices) + ")");
      referenced[static_cast<size_t>(a)] = 1;
      if (a == b) continue;  // a repeated corner (degenerate face) makes no edge
      const auto lo = static_cast<std::uint64_t>(std::min(a, b));
      const auto hi = static_cast<std::uint64_t>(std::max(a, b));
      uses.push_back({lo * n + hi, a < b ? +1 : -1});
    }
  }
  std::sort(uses.begin(), uses.end());

  s.vertices = static_cast<int>(std::count(referenced.begin(), referenced.end(), 1));
  s.faces = static_cast<int>(F.rows());
  s.edges = s.boundary_edges = s.nonmanifold_edges = s.misoriented_edges = 0;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    int forward = 0;
    while (j < uses.size() && uses[j].key == uses[i].key) {
      if (uses[j].direction > 0) ++forward;
      ++j;
    }
    const size_t count = j - i;
    ++s.edges;
    if (count == 1) {
      ++s.boundary_edges;
    } else if (count == 2) {
      if (forward != 1) ++s.misoriented_edges;  // both faces run the same way
    } else {
      ++s.nonmanifold_edges;
    }
    i = j;
  }
  s.euler = s.vertices - s.edges + s.faces;
  s.closed_manifold = s.faces > 0 && s.boundary_edges == 0 && s.nonmanifold_edges == 0;
  s.consistently_oriented = s.misoriented_edges == 0;
}

// Reference point for the volume sum: for a closed surface the result does
// not depend on it; taking the centre of the bounding box keeps the
// determinants small (and accurate) for meshes far from the world origin.
Eigen::RowVector3d reference_point(const Points& V) {
  if (V.rows() == 0) return Eigen::RowVector3d::Zero();
  return 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
}

// Adds one triangle's area and signed volume (relative to c).
inline void add_triangle(const Points& V, int i0, int i1, int i2, const Eigen::RowVector3d& c, double& area,
                         double& volume6) {
  const Eigen::Vector3d a = (V.row(i0) - c).transpose();
  const Eigen::Vector3d b = (V.row(i1) - c).transpose();
  const Eigen::Vector3d d = (V.row(i2) - c).transpose();
  area += 0.5 * (b - a).cross(d - a).norm();
  volume6 += a.dot(b.cross(d));
}

void finish(MeshStats& s, double area, double volume6) {
  s.area_mm2 = area;
  s.signed_volume_mm3 = volume6 / 6.0;
  s.outward = s.signed_volume_mm3 > 0;
}

}  // namespace

/// Topology and measures of a triangle mesh (world mm). Signed volume is the
/// divergence-theorem sum of det(v0, v1, v2) / 6 over faces (taken about the
/// bounding box centre: identical for closed meshes, and not meaningful for
/// open ones). Throws std::invalid_argument for a vertex index outside
/// [0, #V).
MeshStats mesh_stats(const TriMesh& mesh) {
  MeshStats s;
  topology(mesh.F, mesh.V.rows(), s);
  const Eigen::RowVector3d c = reference_point(mesh.V);
  double area = 0, volume6 = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    add_triangle(mesh.V, mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), c, area, volume6);
  finish(s, area, volume6);
  return s;
}

/// Topology of the quads themselves (faces = #quads, edges of the quads;
/// the diagonals are not edges); area and volume of the shorter-diagonal
/// triangulation (the same rule as vspring::triangulate). World mm. Throws
/// std::invalid_argument for a vertex index outside [0, #V).
MeshStats mesh_stats(const QuadMesh& mesh) {
  MeshStats s;
  topology(mesh.F, mesh.V.rows(), s);
  const Points& V = mesh.V;
  const Eigen::RowVector3d c = reference_point(V);
  double area = 0, volume6 = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), d = mesh.F(f, 2), e = mesh.F(f, 3);
    // Diagonals a-d and b-e; split along the shorter one (a-d on a tie).
    if ((V.row(a) - V.row(d)).squaredNorm() <= (V.row(b) - V.row(e)).squaredNorm()) {
      add_triangle(V, a, b, d, c, area, volume6);
      add_triangle(V, a, d, e, c, area, volume6);
    } else {
      add_triangle(V, a, b, e, c, area, volume6);
      add_triangle(V, b, d, e, c, area, volume6);
    }
  }
  finish(s, area, volume6);
  return s;
}

}  // namespace vspring
