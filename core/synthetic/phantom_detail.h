// core/synthetic/phantom_detail.h — small helpers shared by the phantom's parts
// (core/synthetic/phantom_*.cpp); not for use elsewhere.
#pragma once

#include "core/synthetic/phantom_shape.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace trusmesh::phantom_detail {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

inline double sq(double x) { return x * x; }

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// The random stream `which` of a seed (1 shape, 2 scene, 3 demo session).
inline std::mt19937 stream(unsigned seed, unsigned which) {
  std::seed_seq seq{seed, which, 0x70686eu};
  return std::mt19937(seq);
}

/// A unit vector perpendicular to the unit vector d.
inline Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& d) {
  const Eigen::Vector3d t = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return d.cross(t).normalized();
}

/// The outward unit normal of the gland's surface along the unit direction d
/// from its centre (r = shape.radius(d)), by central differences of the
/// radius. The image's radius table (phantom_image.cpp) is made of these,
/// and the visibility query (core/synthetic/phantom_visibility.h) uses it directly.
inline Eigen::Vector3d shape_normal(const PhantomShape& shape, const Eigen::Vector3d& d, double r) {
  const double e = 1e-4;
  const Eigen::Vector3d e1 = any_perpendicular(d), e2 = d.cross(e1);
  const double g1 = (shape.radius((d + e * e1).normalized()) - shape.radius((d - e * e1).normalized())) / (2 * e);
  const double g2 = (shape.radius((d + e * e2).normalized()) - shape.radius((d - e * e2).normalized())) / (2 * e);
  return (d - (g1 * e1 + g2 * e2) / r).normalized();
}

/// Transmission at probe-frame point q through the shadows of calcifications
/// at probe-frame centres cq with radii cr, each widened by `extra` mm; t0 is
/// the amplitude left in a full shadow (phantom_scene.cpp).
double shadow_transmission_at(const std::vector<Eigen::Vector3d>& cq, const std::vector<double>& cr,
                              const Eigen::Vector3d& q, double t0, double extra);

}  // namespace trusmesh::phantom_detail
