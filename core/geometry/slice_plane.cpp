#include "core/geometry/slice_plane.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trusmesh {

namespace {

Eigen::Matrix3d index_matrix(const VoxelGrid& grid) { return grid.direction * grid.spacing.asDiagonal(); }

}  // namespace

SlicePlane::SlicePlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2)
    : origin_(origin) {
  const double n1 = e1.norm();
  if (!(n1 > 1e-12)) throw std::invalid_argument("SlicePlane: e1 is zero");
  e1_ = e1 / n1;
  Eigen::Vector3d f = e2 - e2.dot(e1_) * e1_;
  const double n2 = f.norm();
  if (!(n2 > 1e-9 * std::max(1.0, e2.norm()))) throw std::invalid_argument("SlicePlane: e1 and e2 are parallel");
  e2_ = f / n2;
}

Eigen::Vector3d canonical_e1(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d::UnitX().eval(), Eigen::Vector3d::UnitY().eval(), Eigen::Vector3d::UnitZ().eval()}) {
    Eigen::Vector3d p = axis - axis.dot(n) * n;
    if (p.norm() > 0.1) return p.normalized();
  }
  return Eigen::Vector3d::UnitX();  // unreachable for a unit normal
}

SlicePlane SlicePlane::from_plane(const Plane& plane, const Eigen::Vector3d& preferred_e1) {
  const double len = plane.normal.norm();
  if (!(len > 1e-12)) throw std::invalid_argument("SlicePlane::from_plane: zero normal");
  const Eigen::Vector3d n = plane.normal / len;
  Eigen::Vector3d e1 = preferred_e1 - preferred_e1.dot(n) * n;
  if (e1.norm() < 1e-3 * std::max(1.0, preferred_e1.norm())) e1 = canonical_e1(n);
  e1.normalize();
  return SlicePlane(plane.origin, e1, n.cross(e1));
}

void SlicePlane::rotate(const Eigen::Matrix3d& r) {
  e1_ = (r * e1_).normalized();
  e2_ = r * e2_;
  e2_ = (e2_ - e2_.dot(e1_) * e1_).normalized();  // keep the frame orthonormal over many drags
}

void SlicePlane::tilt(double about_vertical, double about_horizontal) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(about_vertical, e2_) * Eigen::AngleAxisd(about_horizontal, e1_)).toRotationMatrix();
  rotate(r);
}

void SlicePlane::rotate_in_plane(double radians) { rotate(Eigen::AngleAxisd(radians, normal()).toRotationMatrix()); }

double SlicePlane::in_plane_rotation() const {
  const Eigen::Vector3d n = normal();
  const Eigen::Vector3d c = canonical_e1(n);
  return std::atan2(c.cross(e1_).dot(n), c.dot(e1_));
}

Eigen::Matrix4d SlicePlane::plane_to_world() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = e1_;
  m.block<3, 1>(0, 1) = e2_;
  m.block<3, 1>(0, 2) = normal();
  m.block<3, 1>(0, 3) = origin_;
  return m;
}

const char* orientation_name(Orientation o) {
  switch (o) {
    case Orientation::Axial: return "axial";
    case Orientation::Sagittal: return "sagittal";
    case Orientation::Coronal: return "coronal";
  }
  return "?";
}

namespace {

// World screen axes (right, up) of each standard view, LPS.
std::pair<Eigen::Vector3d, Eigen::Vector3d> world_axes(Orientation o) {
  switch (o) {
    case Orientation::Axial: return {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0)};
    case Orientation::Coronal: return {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)};
    case Orientation::Sagittal: return {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)};
  }
  return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
}

// Unit columns of the direction matrix.
std::array<Eigen::Vector3d, 3> index_axes(const VoxelGrid& grid) {
  std::array<Eigen::Vector3d, 3> a;
  for (int c = 0; c < 3; ++c) a[c] = grid.direction.col(c).normalized();
  return a;
}

}  // namespace

SlicePlane image_plane(const VoxelGrid& grid, Orientation o, const Eigen::Vector3d& through) {
  const auto [right, up] = world_axes(o);
  const Eigen::Vector3d normal = right.cross(up);
  const auto axes = index_axes(grid);
  // The normal's axis first, then the right axis among the other two.
  int ni = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(axes[c].dot(normal)) > std::abs(axes[ni].dot(normal))) ni = c;
  int ri = -1, ui = -1;
  for (int c = 0; c < 3; ++c) {
    if (c == ni) continue;
    if (ri < 0 || std::abs(axes[c].dot(right)) > std::abs(axes[ri].dot(right))) ri = c;
  }
  for (int c = 0; c < 3; ++c)
    if (c != ni && c != ri) ui = c;
  Eigen::Vector3d e1 = axes[ri], e2 = axes[ui];
  if (e1.dot(right) < 0) e1 = -e1;
  if (e2.dot(up) < 0) e2 = -e2;
  return SlicePlane(through, e1, e2);
}

Eigen::Vector3d grid_center(const VoxelGrid& grid) {
  return grid.world(0.5 * (grid.size[0] - 1), 0.5 * (grid.size[1] - 1), 0.5 * (grid.size[2] - 1));
}

SlicePlane default_plane(const VoxelGrid& grid) { return image_plane(grid, Orientation::Axial, grid_center(grid)); }

double voxel_step(const VoxelGrid& grid, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d d = index_matrix(grid).inverse() * normal.normalized();
  const double m = d.cwiseAbs().maxCoeff();
  return m > 0 ? 1.0 / m : grid.spacing.minCoeff();
}

Eigen::Matrix4d plane_to_index(const VoxelGrid& grid, const SlicePlane& plane) {
  const Eigen::Matrix3d inv = index_matrix(grid).inverse();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = inv * plane.e1();
  m.block<3, 1>(0, 1) = inv * plane.e2();
  m.block<3, 1>(0, 2) = inv * plane.normal();
  m.block<3, 1>(0, 3) = inv * (plane.origin() - grid.origin);
  return m;
}

std::vector<Eigen::Vector3d> grid_corners(const VoxelGrid& grid) {
  std::vector<Eigen::Vector3d> c(8);
  for (int b = 0; b < 8; ++b)
    c[b] = grid.world((b & 1) ? grid.size[0] - 1 : 0, (b & 2) ? grid.size[1] - 1 : 0, (b & 4) ? grid.size[2] - 1 : 0);
  return c;
}

std::vector<Eigen::Vector2d> plane_box_intersection(const VoxelGrid& grid, const SlicePlane& plane) {
  const auto c = grid_corners(grid);
  std::vector<Eigen::Vector2d> pts;
  for (int a = 0; a < 8; ++a)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (a & bit) continue;
      const int b = a | bit;  // the 12 edges
      const double da = plane.distance(c[a]), db = plane.distance(c[b]);
      if (da == 0) pts.push_back(plane.to_plane(c[a]));
      if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
        const double t = da / (da - db);
        pts.push_back(plane.to_plane(c[a] + t * (c[b] - c[a])));
      }
      if (db == 0) pts.push_back(plane.to_plane(c[b]));
    }
  if (pts.size() < 3) return {};
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : pts) centre += p;
  centre /= static_cast<double>(pts.size());
  std::sort(pts.begin(), pts.end(), [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return std::atan2(p.y() - centre.y(), p.x() - centre.x()) < std::atan2(q.y() - centre.y(), q.x() - centre.x());
  });
  // Drop duplicates (a plane through a corner or along an edge).
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : pts)
    if (out.empty() || (p - out.back()).norm() > 1e-9) out.push_back(p);
  if (out.size() > 1 && (out.front() - out.back()).norm() <= 1e-9) out.pop_back();
  if (out.size() < 3) return {};
  return out;
}

std::string orientation_label(const Eigen::Vector3d& direction) {
  const Eigen::Vector3d d = direction.normalized();
  const char pos[3] = {'L', 'P', 'S'}, neg[3] = {'R', 'A', 'I'};
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(d[a]) > std::abs(d[b]); });
  std::string s;
  for (int a : order)
    if (std::abs(d[a]) >= 0.3) s += d[a] > 0 ? pos[a] : neg[a];
  return s;
}

std::string describe_plane(const VoxelGrid* grid, const Plane& plane) {
  const Eigen::Vector3d n = plane.normal.normalized();
  std::string name = "oblique";
  if (grid) {
    const double cos_tol = std::cos(0.5 * M_PI / 180.0);
    for (Orientation o : {Orientation::Axial, Orientation::Sagittal, Orientation::Coronal}) {
      if (std::abs(image_plane(*grid, o, plane.origin).normal().dot(n)) >= cos_tol) name = orientation_name(o);
    }
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s  o=(%.1f, %.1f, %.1f) n=(%.2f, %.2f, %.2f)", name.c_str(), plane.origin.x(),
                plane.origin.y(), plane.origin.z(), n.x() + 0.0, n.y() + 0.0, n.z() + 0.0);
  return buf;
}

}  // namespace trusmesh
