#include "vspring/template.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace vspring {

QuadMesh quad_sphere(int n) {
  if (n < 1 || n > 256) throw std::invalid_argument("quad_sphere: n must be in [1, 256], got " + std::to_string(n));
  // Lattice points (i, j, k) in [0, n]^3 on the cube's surface; shared
  // between faces through an index map.
  std::unordered_map<long long, int> index;
  std::vector<Eigen::Vector3d> verts;
  const long long m = n + 1;
  auto vertex = [&](int i, int j, int k) {
    const long long key = (static_cast<long long>(i) * m + j) * m + k;
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    // Equal-angle (gnomonic) cube map: cube coordinate u in [-1, 1] is the
    // tangent of an angle spaced evenly in [-45, 45] degrees.
    const double kPi4 = std::atan(1.0);
    Eigen::Vector3d p(std::tan((2.0 * i / n - 1.0) * kPi4), std::tan((2.0 * j / n - 1.0) * kPi4),
                      std::tan((2.0 * k / n - 1.0) * kPi4));
    const int id = static_cast<int>(verts.size());
    verts.push_back(p.normalized());
    index.emplace(key, id);
    return id;
  };
  std::vector<Eigen::Vector4i> quads;
  quads.reserve(static_cast<size_t>(6 * n * n));
  // For each face: fixed axis `ax` at value 0 or n; the two others span it.
  for (int ax = 0; ax < 3; ++ax) {
    for (int side = 0; side < 2; ++side) {
      const int u_ax = (ax + 1) % 3, v_ax = (ax + 2) % 3;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          int corner[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
          int ids[4];
          for (int c = 0; c < 4; ++c) {
            int ijk[3];
            ijk[ax] = side * n;
            ijk[u_ax] = corner[c][0];
            ijk[v_ax] = corner[c][1];
            ids[c] = vertex(ijk[0], ijk[1], ijk[2]);
          }
          // (u, v, outward axis) is right-handed for side 1; flip for side 0.
          if (side == 1) quads.emplace_back(ids[0], ids[1], ids[2], ids[3]);
          else quads.emplace_back(ids[0], ids[3], ids[2], ids[1]);
        }
      }
    }
  }
  QuadMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(quads.size()), 4);
  for (size_t i = 0; i < quads.size(); ++i) mesh.F.row(static_cast<Eigen::Index>(i)) = quads[i].transpose();
  return mesh;
}

EllipsoidFrame initial_frame(const Points& points, double min_radius_fraction) {
  if (points.rows() < 3) throw std::invalid_argument("initial_frame: needs at least 3 points");
  const Eigen::RowVector3d centroid = points.colwise().mean();
  const Points X = points.rowwise() - centroid;
  const Eigen::Matrix3d cov = X.transpose() * X / static_cast<double>(points.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Largest variance first; signs fixed by the data (third moment along the
  // axis positive) so that the frame moves with the points under a rigid
  // motion instead of flipping with the eigen solver's arbitrary signs.
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) axes.col(k) = eig.eigenvectors().col(2 - k);
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXd t = X * axes.col(k);
    double m3 = t.array().cube().sum();
    if (std::abs(m3) < 1e-12 * (t.array().abs().cube().sum() + 1e-300)) m3 = t.sum() + t.maxCoeff() + t.minCoeff();
    if (m3 < 0) axes.col(k) = -axes.col(k);
  }
  axes.col(2) = axes.col(0).cross(axes.col(1)).normalized();
  EllipsoidFrame frame;
  frame.axes = axes;
  const Points local = X * axes;  // coordinates along the axes
  const Eigen::RowVector3d lo = local.colwise().minCoeff(), hi = local.colwise().maxCoeff();
  const Eigen::Vector3d mid = (0.5 * (lo + hi)).transpose();
  frame.center = centroid.transpose() + axes * mid;
  frame.radii = (0.5 * (hi - lo)).transpose();
  const double rmax = frame.radii.maxCoeff();
  for (int k = 0; k < 3; ++k) frame.radii(k) = std::max(frame.radii(k), min_radius_fraction * rmax);
  return frame;
}

QuadMesh place_on_frame(const QuadMesh& unit_sphere, const EllipsoidFrame& frame) {
  QuadMesh out = unit_sphere;
  const Eigen::Matrix3d A = frame.axes * frame.radii.asDiagonal();
  out.V = (unit_sphere.V * A.transpose()).rowwise() + frame.center.transpose();
  return out;
}

}  // namespace vspring
