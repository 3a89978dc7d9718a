// tests/test_meshes.h — small meshes built in code for the tests. They are
// made independently of the code under test (a plainly normalised cube, not
// vspring::quad_sphere), so a bug there cannot hide itself.
#pragma once

#include "vspring/mesh.h"

#include <map>
#include <tuple>
#include <vector>

namespace trusmesh::testing {

/// Cube subdivided n x n per face, each vertex projected to the unit sphere,
/// then scaled per axis by `scale`, by `radius`, and moved to `center`:
/// 6 n^2 outward quads, 6 n^2 + 2 shared vertices.
inline vspring::QuadMesh cube_sphere(int n, double radius = 1.0, const Eigen::RowVector3d& center = Eigen::RowVector3d::Zero(),
                                     const Eigen::RowVector3d& scale = Eigen::RowVector3d::Ones()) {
  std::map<std::tuple<int, int, int>, int> index;
  std::vector<Eigen::RowVector3d> points;
  auto vertex = [&](int x, int y, int z) {
    auto [it, inserted] = index.emplace(std::make_tuple(x, y, z), static_cast<int>(points.size()));
    if (inserted) {
      const Eigen::RowVector3d p(2.0 * x / n - 1, 2.0 * y / n - 1, 2.0 * z / n - 1);
      points.push_back(center + radius * p.normalized().cwiseProduct(scale));
    }
    return it->second;
  };
  std::vector<Eigen::RowVector4i> quads;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      // u x v = +axis; swap for the negative side to keep quads outward.
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (sign < 0) std::swap(u, v);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int a, int b) {
            int c[3];
            c[axis] = sign > 0 ? n : 0;
            c[u] = a;
            c[v] = b;
            return vertex(c[0], c[1], c[2]);
          };
          quads.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
  vspring::QuadMesh m;
  m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = points[i];
  m.F.resize(static_cast<Eigen::Index>(quads.size()), 4);
  for (size_t i = 0; i < quads.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = quads[i];
  return m;
}

/// Each quad split along its 0-2 diagonal (whatever its shape).
inline vspring::TriMesh split02(const vspring::QuadMesh& q) {
  vspring::TriMesh t;
  t.V = q.V;
  t.F.resize(2 * q.F.rows(), 3);
  for (Eigen::Index f = 0; f < q.F.rows(); ++f) {
    t.F.row(2 * f) << q.F(f, 0), q.F(f, 1), q.F(f, 2);
    t.F.row(2 * f + 1) << q.F(f, 0), q.F(f, 2), q.F(f, 3);
  }
  return t;
}

}  // namespace trusmesh::testing
