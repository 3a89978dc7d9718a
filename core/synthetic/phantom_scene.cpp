// core/synthetic/phantom_scene.cpp — the scene around the phantom's gland
// (core/synthetic/phantom_scene.h): probe, fan, grid, faded sectors, calcifications,
// bladder.
#include "core/synthetic/phantom_scene.h"

#include "core/synthetic/phantom_detail.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace trusmesh {

using phantom_detail::kDeg;
using phantom_detail::kPi;
using phantom_detail::smoothstep;
using phantom_detail::sq;
using phantom_detail::stream;

namespace {

/// Quasi-uniform unit directions (Fibonacci sphere).
std::vector<Eigen::Vector3d> sphere_directions(int n) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(n));
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return out;
}

Eigen::Matrix3d probe_rotation(const PhantomOptions& o) {
  return Eigen::AngleAxisd(o.tilt_deg * kDeg, o.tilt_axis.normalized()).toRotationMatrix();
}

}  // namespace

Eigen::Vector3d PhantomScene::beam_direction(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = to_probe(p);
  const double r = std::hypot(q.x(), q.y());
  if (r == 0) return -grid.direction.col(1);
  return grid.direction * Eigen::Vector3d(q.x() / r, q.y() / r, 0.0);
}

bool PhantomScene::in_fan(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d q = to_probe(p);
  const double r = std::hypot(q.x(), q.y());
  const double depth = r - probe_radius_mm;
  if (depth < margin || depth > fan_depth_mm - margin) return false;
  const double theta = std::abs(std::atan2(q.x(), -q.y()));
  const double spare = fan_half_angle_deg * kDeg - theta;
  return spare > 0 && r * std::sin(spare) >= margin;
}

double PhantomScene::fade(const Eigen::Vector3d& c, const Eigen::Vector3d& p, int* sector) const {
  if (sector) *sector = -1;
  const Eigen::Vector3d v = p - c;
  const double L = v.norm();
  if (L == 0 || faded.empty()) return 0.0;
  const Eigen::Vector3d d = v / L;
  double f = 0;
  for (size_t k = 0; k < faded.size(); ++k) {
    const FadedSector& s = faded[k];
    const double ang = std::acos(std::clamp(d.dot(s.axis), -1.0, 1.0)) / kDeg;
    const double fk = 1.0 - smoothstep(s.half_angle_deg, s.half_angle_deg + s.edge_deg, ang);
    if (sector && fk > f) *sector = static_cast<int>(k);
    f = std::max(f, fk);
  }
  return f;
}

bool PhantomScene::in_grid(const Eigen::Vector3d& p, double margin_mm) const {
  const Eigen::Vector3d ijk = (grid.direction * grid.spacing.asDiagonal()).inverse() * (p - grid.origin);
  for (int a = 0; a < 3; ++a) {
    const double m = margin_mm / grid.spacing(a);
    if (ijk(a) < m || ijk(a) > grid.size[static_cast<size_t>(a)] - 1 - m) return false;
  }
  return true;
}

double PhantomScene::tangential(double abs_cos) const {
  if (!(tangential_fade > 0)) return 0.0;
  return tangential_fade * (1.0 - smoothstep(tangential_cos - 0.1, tangential_cos + 0.1, abs_cos));
}

double PhantomScene::boundary_fade(const Eigen::Vector3d& c, const Eigen::Vector3d& p, double abs_cos) const {
  const double f = fade(c, p);
  return tangential_fade > 0 ? std::max(f, tangential(abs_cos)) : f;
}

namespace phantom_detail {
double shadow_transmission_at(const std::vector<Eigen::Vector3d>& cq, const std::vector<double>& cr,
                              const Eigen::Vector3d& q, double t0, double extra) {
  const double r = std::hypot(q.x(), q.y());
  if (r == 0) return 1.0;
  const double bx = q.x() / r, by = q.y() / r;
  double T = 1.0;
  for (size_t c = 0; c < cq.size(); ++c) {
    const Eigen::Vector3d& qc = cq[c];
    const double along = qc.x() * bx + qc.y() * by;
    if (along <= 0) continue;
    const double lat = qc.x() * by - qc.y() * bx, el = q.z() - qc.z();
    const double rho = cr[c] + extra;
    const double perp2 = lat * lat + el * el;
    if (perp2 >= sq(1.1 * rho)) continue;
    const double across = 1.0 - smoothstep(0.7 * rho, 1.1 * rho, std::sqrt(perp2));
    const double behind = smoothstep(along - 0.2 * cr[c] - extra, along + 1.2 * cr[c], r);
    T *= 1.0 - (1.0 - t0) * across * behind;
  }
  return T;
}
}  // namespace phantom_detail

namespace {
/// The same for the scene's calcifications.
double scene_shadow_at(const PhantomScene& sc, const Eigen::Vector3d& q, double t0, double extra) {
  std::vector<Eigen::Vector3d> cq;
  std::vector<double> cr;
  for (const Calcification& c : sc.calcifications) {
    cq.push_back(sc.to_probe(c.center));
    cr.push_back(c.radius_mm);
  }
  return phantom_detail::shadow_transmission_at(cq, cr, q, t0, extra);
}
}  // namespace

double PhantomScene::transmission(const Eigen::Vector3d& p) const {
  return scene_shadow_at(*this, to_probe(p), shadow_transmission, 0.0);
}

bool PhantomScene::boundary_visible(const Eigen::Vector3d& c, const Eigen::Vector3d& p, double margin_deg) const {
  if (!in_fan(p, 2.0) || !in_grid(p, 2.0)) return false;
  const Eigen::Vector3d d = (p - c).normalized();
  for (const FadedSector& s : faded) {
    const double ang = std::acos(std::clamp(d.dot(s.axis), -1.0, 1.0)) / kDeg;
    if (ang < s.half_angle_deg + s.edge_deg + margin_deg) return false;
  }
  return scene_shadow_at(*this, to_probe(p), 0.0, 1.0) > 0.999;
}

bool PhantomScene::boundary_visible(const Eigen::Vector3d& c, const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                                    double margin_deg) const {
  if (tangential_fade > 0 && std::abs(beam_direction(p).dot(normal)) < tangential_cos + 0.1 + 0.05) return false;
  return boundary_visible(c, p, margin_deg);
}

PhantomScene phantom_scene(const PhantomShape& shape, const PhantomOptions& o) {
  check_phantom_options(o);
  PhantomScene sc;
  sc.seed = o.seed;
  sc.shadow_transmission = o.shadow_transmission;
  sc.tangential_fade = o.tangential_fade;
  sc.tangential_cos = o.tangential_cos;
  const Eigen::Matrix3d R = probe_rotation(o);
  const Eigen::Vector3d C = shape.center;

  // Gland extent in the probe frame (about its centre).
  const std::vector<Eigen::Vector3d> dirs = sphere_directions(6000);
  std::vector<Eigen::Vector3d> surface;
  surface.reserve(dirs.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const Eigen::Vector3d& d : dirs) {
    const Eigen::Vector3d x = shape.radius(d) * d;
    surface.push_back(C + x);
    const Eigen::Vector3d q = R.transpose() * x;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // The probe axis: posterior (+j) of the gland's most posterior point.
  const double y_probe = hi.y() + o.rectal_wall_mm + o.probe_radius_mm;
  sc.probe_origin = C + R * Eigen::Vector3d(0.0, y_probe, 0.0);
  sc.probe_radius_mm = o.probe_radius_mm;
  // Fan: wide and deep enough for the whole gland (5 degrees / 8 mm spare).
  double max_theta = 0, max_r = 0, max_u = 0;
  for (const Eigen::Vector3d& p : surface) {
    const Eigen::Vector3d q = R.transpose() * (p - sc.probe_origin);
    max_theta = std::max(max_theta, std::abs(std::atan2(q.x(), -q.y())));
    max_r = std::max(max_r, std::hypot(q.x(), q.y()));
    max_u = std::max(max_u, std::abs(q.x()));
  }
  sc.fan_half_angle_deg = std::min(89.0, std::max(o.fan_half_angle_deg, max_theta / kDeg + 5.0));
  sc.fan_depth_mm = std::max(o.fan_depth_mm, max_r - o.probe_radius_mm + 8.0);

  // Grid: the probe frame, from the far end of the fan to just past the axis.
  const double s = o.spacing_mm;
  const double half_u = max_u + o.fov_lateral_margin_mm;
  const Eigen::Vector3d qmin(-half_u, -(o.probe_radius_mm + sc.fan_depth_mm) - 1.0, lo.z() - o.fov_axial_margin_mm);
  const Eigen::Vector3d qmax(half_u, o.fov_posterior_mm, hi.z() + o.fov_axial_margin_mm);
  sc.grid.direction = R;
  sc.grid.spacing = Eigen::Vector3d::Constant(s);
  sc.grid.origin = sc.probe_origin + R * qmin;
  for (int a = 0; a < 3; ++a) sc.grid.size[static_cast<size_t>(a)] = static_cast<int>(std::ceil((qmax(a) - qmin(a)) / s)) + 1;
  if (sc.grid.count() > 400'000'000L) throw std::invalid_argument("phantom: grid too large for this spacing");

  // Faded sectors: anterior, one side, apex or base, then random (not posterior).
  std::mt19937 rng = stream(o.seed, 2);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double side = U(0, 1) < 0.5 ? 1.0 : -1.0;
  const bool apex = U(0, 1) < 0.6;
  for (int k = 0; k < o.faded_sectors; ++k) {
    FadedSector f;
    f.half_angle_deg = o.faded_half_angle_deg * U(0.75, 1.25);
    f.edge_deg = 10.0;
    if (k == 0) {
      f.axis = Eigen::Vector3d(U(-0.35, 0.35), -1.0, U(-0.3, 0.3));
      f.name = "anterior";
    } else if (k == 1) {
      f.axis = Eigen::Vector3d(side, U(-0.4, 0.2), U(-0.4, 0.4));
      f.name = side > 0 ? "left" : "right";
    } else if (k == 2) {
      f.axis = Eigen::Vector3d(U(-0.3, 0.3), U(-0.3, 0.3), apex ? -1.0 : 1.0);
      f.name = apex ? "apex" : "base";
    } else {
      do {
        f.axis = Eigen::Vector3d(U(-1, 1), U(-1, 1), U(-1, 1));
      } while (f.axis.norm() > 1.0 || f.axis.norm() < 0.2 || f.axis.normalized().y() > 0.3);
      f.name = "oblique";
    }
    f.axis.normalize();
    sc.faded.push_back(f);
  }

  // Calcifications: inside the gland, away from its posterior face.
  for (int k = 0; k < o.calcifications; ++k) {
    Eigen::Vector3d d;
    do {
      d = Eigen::Vector3d(U(-1, 1), U(-1, 1), U(-1, 1));
    } while (d.norm() > 1.0 || d.norm() < 0.2 || d.normalized().y() > 0.2);
    d.normalize();
    Calcification c;
    c.center = C + U(0.2, 0.6) * shape.radius(d) * d;
    c.radius_mm = U(1.1, 2.0);
    sc.calcifications.push_back(c);
  }

  // Bladder: above the base, slightly anterior, 4–6 mm of tissue between.
  if (o.bladder) {
    sc.bladder_radii = Eigen::Vector3d(U(26, 34), U(22, 28), U(18, 24));
    const double gap = U(4.0, 6.0);
    const Eigen::Vector3d off(U(-2, 2), -0.25 * shape.semi_ap * shape.scale, 0.0);
    double zc = hi.z();  // raise until every surface point is outside the enlarged ellipsoid
    for (int it = 0; it < 400; ++it, zc += 0.5) {
      const Eigen::Vector3d bc = C + off + Eigen::Vector3d(0, 0, zc);
      bool clear = true;
      for (const Eigen::Vector3d& p : surface)
        if ((p - bc).cwiseQuotient(sc.bladder_radii + Eigen::Vector3d::Constant(gap)).squaredNorm() < 1.0) {
          clear = false;
          break;
        }
      if (clear) {
        sc.bladder_center = bc;
        break;
      }
    }
  }
  return sc;
}

}  // namespace trusmesh
