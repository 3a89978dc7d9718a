#include "core/assist/guidance.h"

#include "vspring/deform.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trusmesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

vspring::Points contour_samples(const std::vector<Contour>& contours, double spacing_mm) {
  std::vector<vspring::Points> parts;
  Eigen::Index total = 0;
  for (const Contour& c : contours) {
    vspring::Points p(static_cast<Eigen::Index>(c.points.size()), 3);
    for (size_t i = 0; i < c.points.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = c.points[i].transpose();
    parts.push_back(p.rows() >= 2 ? vspring::resample_polyline(p, c.closed, spacing_mm) : p);
    total += parts.back().rows();
  }
  vspring::Points all(total, 3);
  Eigen::Index row = 0;
  for (const auto& p : parts) {
    all.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  return all;
}

/// The plane normal of a contour: its stored plane, else the smallest
/// principal axis of its points; false for a straight stroke.
bool contour_normal(const Contour& c, Eigen::Vector3d& n) {
  if (c.plane) {
    n = c.plane->normal.normalized();
    return true;
  }
  if (c.points.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) mean += p;
  mean /= static_cast<double>(c.points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : c.points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.eigenvalues()(1) <= 1e-9 * eig.eigenvalues()(2)) return false;
  n = eig.eigenvectors().col(0);
  return true;
}

}  // namespace

std::vector<double> support_map(const vspring::QuadMesh& surface, const std::vector<Contour>& contours, double spacing_mm) {
  const vspring::Points Q = contour_samples(contours, spacing_mm);
  std::vector<double> out(static_cast<size_t>(surface.V.rows()), std::numeric_limits<double>::infinity());
  if (Q.rows() == 0) return out;
  for (Eigen::Index v = 0; v < surface.V.rows(); ++v)
    out[static_cast<size_t>(v)] = std::sqrt((Q.rowwise() - surface.V.row(v)).rowwise().squaredNorm().minCoeff());
  return out;
}

double unsupported_area(const vspring::QuadMesh& surface, const std::vector<double>& support, double threshold_mm) {
  if (support.size() != static_cast<size_t>(surface.V.rows()))
    throw std::invalid_argument("unsupported_area: one support value per vertex is needed");
  double area = 0;
  for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
    const auto q = surface.F.row(f);
    const Eigen::Vector3d d0 = surface.V.row(q(2)) - surface.V.row(q(0)), d1 = surface.V.row(q(3)) - surface.V.row(q(1));
    const double quad_area = 0.5 * d0.cross(d1).norm();
    for (int c = 0; c < 4; ++c)
      if (support[static_cast<size_t>(q(c))] > threshold_mm) area += 0.25 * quad_area;
  }
  return area;
}

NextPlane next_plane(const vspring::QuadMesh& surface, const std::vector<Contour>& contours) {
  if (surface.V.rows() == 0 || surface.F.rows() == 0) throw std::invalid_argument("next_plane: empty surface");
  const std::vector<double> support = support_map(surface, contours);
  const vspring::Adjacency adj = vspring::vertex_neighbors(surface.F, static_cast<int>(surface.V.rows()));
  const vspring::Points N = vspring::vertex_normals(surface);
  // Neighbourhood-averaged support: a region, not a single vertex.
  Eigen::Index best = 0;
  double best_s = -1;
  for (Eigen::Index v = 0; v < surface.V.rows(); ++v) {
    double s = support[static_cast<size_t>(v)];
    int n = 1;
    for (int k = adj.offsets[static_cast<size_t>(v)]; k < adj.offsets[static_cast<size_t>(v) + 1]; ++k) {
      s += support[static_cast<size_t>(adj.neighbors[static_cast<size_t>(k)])];
      ++n;
    }
    s /= n;
    if (s > best_s) {
      best_s = s;
      best = v;
    }
  }
  NextPlane out;
  out.target = surface.V.row(best).transpose();
  out.target_support_mm = support[static_cast<size_t>(best)];
  const Eigen::Vector3d n = N.row(best).transpose();
  out.in_plane_up = n;
  std::vector<Eigen::Vector3d> drawn;
  for (const Contour& c : contours) {
    Eigen::Vector3d m;
    if (contour_normal(c, m)) drawn.push_back(m);
  }
  // Plane normals containing n are the unit vectors perpendicular to n; pick
  // the one whose smallest angle to a drawn plane's normal is largest.
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  Eigen::Vector3d best_m = t1;
  double best_angle = -1;
  for (int k = 0; k < 180; ++k) {
    const double th = kPi * k / 180.0;
    const Eigen::Vector3d m = std::cos(th) * t1 + std::sin(th) * t2;
    double worst = kPi / 2;
    for (const auto& d : drawn) worst = std::min(worst, std::acos(std::min(1.0, std::abs(m.dot(d)))));
    if (worst > best_angle + 1e-12) {
      best_angle = worst;
      best_m = m;
    }
  }
  out.plane.normal = best_m;
  // Centre the slice on the gland: the surface centroid projected onto the
  // plane through the target.
  const Eigen::Vector3d centroid = surface.V.colwise().mean().transpose();
  out.plane.origin = centroid - (centroid - out.target).dot(best_m) * best_m;
  return out;
}

std::vector<std::string> drawing_warnings(const vspring::QuadMesh& surface, const std::vector<Contour>& contours) {
  std::vector<std::string> out;
  if (contours.size() < 2 || surface.V.rows() == 0) return out;
  std::vector<Eigen::Vector3d> normals;
  for (const Contour& c : contours) {
    Eigen::Vector3d m;
    if (contour_normal(c, m)) normals.push_back(m);
  }
  if (normals.size() >= 2) {
    double widest = 0;
    for (const auto& m : normals) widest = std::max(widest, std::acos(std::min(1.0, std::abs(m.dot(normals[0])))));
    if (widest < 20.0 * kPi / 180.0)
      out.push_back("all contours are on nearly parallel slices (within 20 degrees): tilt the slice to draw across them");
  }
  const Eigen::Vector3d c = surface.V.colwise().mean().transpose();
  const char* names[3][2] = {{"right (-x)", "left (+x)"}, {"anterior (-y)", "posterior (+y)"}, {"inferior (-z)", "superior (+z)"}};
  long total = 0;
  long positive[3] = {0, 0, 0};
  for (const Contour& k : contours)
    for (const auto& p : k.points) {
      ++total;
      for (int a = 0; a < 3; ++a) positive[a] += (p(a) - c(a)) > 0;
    }
  for (int a = 0; a < 3 && total > 0; ++a) {
    const double f = static_cast<double>(positive[a]) / static_cast<double>(total);
    if (f > 0.95 || f < 0.05)
      out.push_back(std::string("all contours are on the ") + names[a][f > 0.5 ? 1 : 0] + " side of the gland: draw on the " +
                    names[a][f > 0.5 ? 0 : 1] + " side too");
  }
  return out;
}

std::optional<NextPlane> plane_across_contours(const std::vector<Contour>& contours) {
  std::vector<Eigen::Vector3d> pts;
  for (const Contour& c : contours) pts.insert(pts.end(), c.points.begin(), c.points.end());
  if (pts.empty()) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts) centroid += p;
  centroid /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) cov += (p - centroid) * (p - centroid).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (!(eig.eigenvalues()(2) > 1e-12)) return std::nullopt;
  // The drawn plane's normal: the first contour's plane, else the points'
  // flattest direction.
  Eigen::Vector3d n0 = eig.eigenvectors().col(0);
  for (const Contour& c : contours)
    if (c.plane && c.plane->normal.norm() > 0) {
      n0 = c.plane->normal.normalized();
      break;
    }
  // The longest extent within the drawn plane.
  Eigen::Vector3d d = eig.eigenvectors().col(2);
  d -= d.dot(n0) * n0;
  if (d.norm() < 1e-9) d = n0.unitOrthogonal();
  NextPlane out;
  out.plane.origin = centroid;
  out.plane.normal = d.normalized();
  out.target = centroid;
  out.target_support_mm = 0;
  out.in_plane_up = n0;
  return out;
}

}  // namespace trusmesh
