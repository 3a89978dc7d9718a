#include "vspring/subdivision.h"

#include <stdexcept>
#include <string>
#include <unordered_map>

namespace vspring {

QuadMesh catmull_clark(const QuadMesh& mesh) {
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  // Undirected edges with their (up to two) faces.
  struct Edge { int a, b, f0 = -1, f1 = -1; };
  std::vector<Edge> edges;
  edges.reserve(static_cast<size_t>(2 * nf));
  std::unordered_map<long long, int> edge_id;
  edge_id.reserve(static_cast<size_t>(4 * nf));
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> face_edges(nf, 4);
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int c = 0; c < 4; ++c) {
      int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 4);
      if (a < 0 || a >= nv || b < 0 || b >= nv) throw std::invalid_argument("catmull_clark: vertex index out of range");
      const long long key = static_cast<long long>(std::min(a, b)) * nv + std::max(a, b);
      auto [it, inserted] = edge_id.emplace(key, static_cast<int>(edges.size()));
      if (inserted) edges.push_back({std::min(a, b), std::max(a, b), static_cast<int>(f), -1});
      else {
        Edge& e = edges[static_cast<size_t>(it->second)];
        if (e.f1 != -1) throw std::invalid_argument("catmull_clark: non-manifold edge (" + std::to_string(a) + ", " + std::to_string(b) + ")");
        e.f1 = static_cast<int>(f);
      }
      face_edges(f, c) = it->second;
    }
  }
  for (const Edge& e : edges)
    if (e.f1 == -1) throw std::invalid_argument("catmull_clark: boundary edge (" + std::to_string(e.a) + ", " + std::to_string(e.b) + "): the mesh must be closed");

  const Eigen::Index ne = static_cast<Eigen::Index>(edges.size());
  QuadMesh out;
  out.V.resize(nv + ne + nf, 3);
  // Face points.
  Points fp(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f)
    fp.row(f) = 0.25 * (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2)) + mesh.V.row(mesh.F(f, 3)));
  // Edge points, and per-vertex sums for the vertex rule.
  Points face_sum = Points::Zero(nv, 3), mid_sum = Points::Zero(nv, 3);
  std::vector<int> valence(static_cast<size_t>(nv), 0), face_count(static_cast<size_t>(nv), 0);
  for (Eigen::Index e = 0; e < ne; ++e) {
    const Edge& E = edges[static_cast<size_t>(e)];
    out.V.row(nv + e) = 0.25 * (mesh.V.row(E.a) + mesh.V.row(E.b) + fp.row(E.f0) + fp.row(E.f1));
    const Eigen::RowVector3d mid = 0.5 * (mesh.V.row(E.a) + mesh.V.row(E.b));
    mid_sum.row(E.a) += mid;
    mid_sum.row(E.b) += mid;
    ++valence[static_cast<size_t>(E.a)];
    ++valence[static_cast<size_t>(E.b)];
  }
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 4; ++c) {
      face_sum.row(mesh.F(f, c)) += fp.row(f);
      ++face_count[static_cast<size_t>(mesh.F(f, c))];
    }
  // Moved old vertices: (F + 2R + (n - 3) P) / n.
  for (Eigen::Index v = 0; v < nv; ++v) {
    const int n = valence[static_cast<size_t>(v)];
    if (n == 0) { out.V.row(v) = mesh.V.row(v); continue; }
    const Eigen::RowVector3d Fm = face_sum.row(v) / face_count[static_cast<size_t>(v)];
    const Eigen::RowVector3d Rm = mid_sum.row(v) / n;
    out.V.row(v) = (Fm + 2.0 * Rm + (n - 3.0) * mesh.V.row(v)) / n;
  }
  out.V.bottomRows(nf) = fp;
  // Four quads per face, orientation kept: (v_c, e_c, face, e_{c-1}).
  out.F.resize(4 * nf, 4);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 4; ++c)
      out.F.row(4 * f + c) << mesh.F(f, c), static_cast<int>(nv) + face_edges(f, c), static_cast<int>(nv + ne + f),
          static_cast<int>(nv) + face_edges(f, (c + 3) % 4);
  return out;
}

}  // namespace vspring
