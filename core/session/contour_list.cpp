#include "core/session/contour_list.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trusmesh {

double polyline_length(const std::vector<Eigen::Vector3d>& points, bool closed) {
  double len = 0;
  for (std::size_t i = 1; i < points.size(); ++i) len += (points[i] - points[i - 1]).norm();
  if (closed && points.size() > 2) len += (points.front() - points.back()).norm();
  return len;
}

std::vector<ContourRow> contour_rows(const Session& session, const VoxelGrid* grid, const std::set<int>& hidden) {
  std::vector<ContourRow> rows;
  rows.reserve(session.contours.size());
  for (const Contour& c : session.contours) {
    ContourRow r;
    r.id = c.id;
    r.closed = c.closed;
    r.length_mm = polyline_length(c.points, c.closed);
    r.points = c.points.size();
    if (c.plane) r.plane = describe_plane(grid, *c.plane);
    r.visible = hidden.count(c.id) == 0;
    rows.push_back(std::move(r));
  }
  return rows;
}

int next_contour_id(const Session& session) {
  int m = 0;
  for (const Contour& c : session.contours) m = std::max(m, c.id);
  return m + 1;
}

int find_contour(const Session& session, int id) {
  for (std::size_t i = 0; i < session.contours.size(); ++i)
    if (session.contours[i].id == id) return static_cast<int>(i);
  return -1;
}

Plane contour_plane(const Contour& c) {
  if (c.plane) return *c.plane;
  if (c.points.size() < 3) throw std::invalid_argument("contour " + std::to_string(c.id) + ": no plane and fewer than 3 points");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) mean += p;
  mean /= static_cast<double>(c.points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : c.points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) throw std::invalid_argument("contour " + std::to_string(c.id) + ": points are collinear");
  return Plane{mean, es.eigenvectors().col(0).normalized()};
}

bool lies_on_plane(const Contour& c, const SlicePlane& plane, double tol_mm, double tol_deg) {
  if (c.points.empty()) return false;
  for (const auto& p : c.points)
    if (std::abs(plane.distance(p)) > tol_mm) return false;
  if (c.plane) {
    const double cosang = std::abs(c.plane->normal.normalized().dot(plane.normal()));
    if (cosang < std::cos(tol_deg * M_PI / 180.0)) return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> plane_crossings(const Contour& c, const SlicePlane& plane) {
  std::vector<Eigen::Vector2d> out;
  const std::size_t n = c.points.size();
  const std::size_t segments = c.closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t s = 0; s < segments; ++s) {
    const Eigen::Vector3d& a = c.points[s];
    const Eigen::Vector3d& b = c.points[(s + 1) % n];
    const double da = plane.distance(a), db = plane.distance(b);
    if ((da < 0 && db >= 0) || (da >= 0 && db < 0)) {
      const double t = da / (da - db);
      out.push_back(plane.to_plane(a + t * (b - a)));
    }
  }
  return out;
}

SlicePlane plane_for_contour(const Contour& c, const SlicePlane& current) {
  const Plane pl = contour_plane(c);
  SlicePlane sp = SlicePlane::from_plane(pl, current.e1());
  // Keep the normal on the viewer's side of the current view when possible.
  if (sp.normal().dot(current.normal()) < 0) sp = SlicePlane(sp.origin(), sp.e1(), -sp.e2());
  if (!c.points.empty()) {
    Eigen::Vector2d lo = sp.to_plane(c.points.front()), hi = lo;
    for (const auto& p : c.points) {
      const Eigen::Vector2d q = sp.to_plane(p);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    sp.set_origin(sp.to_world(0.5 * (lo + hi)));
  }
  return sp;
}

}  // namespace trusmesh
