#include "vspring/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace vspring {
namespace {

template <typename FaceMatrix>
Adjacency neighbors_impl(const FaceMatrix& F, int num_vertices) {
  const int k = static_cast<int>(F.cols());
  std::vector<std::vector<int>> ring(static_cast<size_t>(num_vertices));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < k; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % k);
      if (a < 0 || a >= num_vertices || b < 0 || b >= num_vertices)
        throw std::invalid_argument("vertex_neighbors: face " + std::to_string(f) + " has a vertex index outside [0, " +
                                    std::to_string(num_vertices) + ")");
      ring[static_cast<size_t>(a)].push_back(b);
      ring[static_cast<size_t>(b)].push_back(a);
    }
  }
  Adjacency adj;
  adj.offsets.assign(static_cast<size_t>(num_vertices) + 1, 0);
  for (int v = 0; v < num_vertices; ++v) {
    auto& r = ring[static_cast<size_t>(v)];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    adj.offsets[static_cast<size_t>(v) + 1] = adj.offsets[static_cast<size_t>(v)] + static_cast<int>(r.size());
  }
  adj.neighbors.reserve(static_cast<size_t>(adj.offsets.back()));
  for (auto& r : ring) adj.neighbors.insert(adj.neighbors.end(), r.begin(), r.end());
  return adj;
}

}  // namespace

Adjacency vertex_neighbors(const Quads& F, int num_vertices) { return neighbors_impl(F, num_vertices); }
Adjacency vertex_neighbors(const Triangles& F, int num_vertices) { return neighbors_impl(F, num_vertices); }

Points vertex_normals(const QuadMesh& mesh) {
  Points N = Points::Zero(mesh.V.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto q = mesh.F.row(f);
    const Eigen::Vector3d d0 = mesh.V.row(q(2)) - mesh.V.row(q(0));
    const Eigen::Vector3d d1 = mesh.V.row(q(3)) - mesh.V.row(q(1));
    const Eigen::Vector3d n = d0.cross(d1);  // 2 x area vector of a planar quad
    for (int c = 0; c < 4; ++c) N.row(q(c)) += n.transpose();
  }
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
    else N.row(v) << 0, 0, 1;
  }
  return N;
}

TriMesh triangulate(const QuadMesh& mesh) {
  TriMesh out;
  out.V = mesh.V;
  out.F.resize(mesh.F.rows() * 2, 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto q = mesh.F.row(f);
    const double d02 = (mesh.V.row(q(0)) - mesh.V.row(q(2))).squaredNorm();
    const double d13 = (mesh.V.row(q(1)) - mesh.V.row(q(3))).squaredNorm();
    if (d02 <= d13) {
      out.F.row(2 * f) << q(0), q(1), q(2);
      out.F.row(2 * f + 1) << q(0), q(2), q(3);
    } else {
      out.F.row(2 * f) << q(0), q(1), q(3);
      out.F.row(2 * f + 1) << q(1), q(2), q(3);
    }
  }
  return out;
}

}  // namespace vspring
