// core/phantom_detail.h — small helpers shared by the phantom's parts
// (core/phantom_*.cpp); not for use elsewhere.
#pragma once

#include <Eigen/Core>
#include <algorithm>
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

/// Transmission at probe-frame point q through the shadows of calcifications
/// at probe-frame centres cq with radii cr, each widened by `extra` mm; t0 is
/// the amplitude left in a full shadow (phantom_scene.cpp).
double shadow_transmission_at(const std::vector<Eigen::Vector3d>& cq, const std::vector<double>& cr,
                              const Eigen::Vector3d& q, double t0, double extra);

}  // namespace trusmesh::phantom_detail
