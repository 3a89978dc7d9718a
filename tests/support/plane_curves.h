// tests/support/plane_curves.h — polylines on a slice plane (plane mm) for
// the assisted-contouring tests and benchmarks (tests/contour_snap_test.cpp,
// tests/boundary_detector_test.cpp, bench/snap_bench.cpp, bench/assist_study.cpp):
// the hand wobble, normals, resampling, distance and inside tests, three
// points of a cut (for an ellipse prior). Header-only; test support, not product code.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace trusmesh::test {

/// The hand-noise model of core/synthetic/shapes.cpp (add_hand_noise): across the line,
/// a constant N(0, sigma^2 / 2) plus a smooth Gaussian process of variance
/// sigma^2 / 2 and correlation exp(-ds^2 / 2 l^2) along the arc (32 random
/// Fourier features). `normal` gives each point's unit normal (plane mm).
inline std::vector<Eigen::Vector2d> wobble(const std::vector<Eigen::Vector2d>& line, const std::vector<Eigen::Vector2d>& normal,
                                    double sigma, double corr_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2 * 3.14159265358979323846);
  const double s_half = sigma / std::sqrt(2.0);
  const double offset = s_half * g(rng);
  constexpr int kFeatures = 32;
  double omega[kFeatures], phi[kFeatures];
  for (int k = 0; k < kFeatures; ++k) omega[k] = g(rng) / corr_mm, phi[k] = phase(rng);
  std::vector<Eigen::Vector2d> out = line;
  double s = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    if (i > 0) s += (line[i] - line[i - 1]).norm();
    double smooth = 0;
    for (int k = 0; k < kFeatures; ++k) smooth += std::cos(omega[k] * s + phi[k]);
    out[i] += (offset + s_half * smooth * std::sqrt(2.0 / kFeatures)) * normal[i];
  }
  return out;
}

/// Unit normals (right of the direction of travel) of a polyline.
inline std::vector<Eigen::Vector2d> normals(const std::vector<Eigen::Vector2d>& c, bool closed) {
  const size_t n = c.size();
  std::vector<Eigen::Vector2d> out(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? (closed ? n - 1 : 0) : i - 1, b = i + 1 == n ? (closed ? 0 : n - 1) : i + 1;
    const Eigen::Vector2d t = c[b] - c[a];
    out[i] = Eigen::Vector2d(t.y(), -t.x()).normalized();
  }
  return out;
}

/// A closed polygon resampled every `step` mm (plane mm).
inline std::vector<Eigen::Vector2d> resample_loop(const std::vector<Eigen::Vector2d>& c, double step) {
  double L = 0;
  for (size_t i = 0; i < c.size(); ++i) L += (c[(i + 1) % c.size()] - c[i]).norm();
  const int m = static_cast<int>(std::lround(L / step));
  std::vector<Eigen::Vector2d> out;
  size_t seg = 0;
  double start = 0, len = (c[1] - c[0]).norm();
  for (int k = 0; k < m; ++k) {
    const double t = k * L / m;
    while (t > start + len && seg + 1 < c.size()) start += len, ++seg, len = (c[(seg + 1) % c.size()] - c[seg]).norm();
    const double f = len > 0 ? std::clamp((t - start) / len, 0.0, 1.0) : 0.0;
    out.push_back(c[seg] + f * (c[(seg + 1) % c.size()] - c[seg]));
  }
  return out;
}

/// Distance from p to a closed polygon (plane mm).
inline double to_loop(const std::vector<Eigen::Vector2d>& loop, const Eigen::Vector2d& p) {
  double best = 1e18;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector2d a = loop[i], b = loop[(i + 1) % loop.size()], ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

inline bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  return in;
}

/// Three points of a cut: the two farthest apart and the one farthest from their chord.
inline std::vector<Eigen::Vector2d> three_points(const std::vector<Eigen::Vector2d>& cut) {
  size_t a = 0, b = 0;
  double best = -1;
  for (size_t i = 0; i < cut.size(); i += 2)
    for (size_t j = i + 1; j < cut.size(); j += 2)
      if ((cut[i] - cut[j]).norm() > best) best = (cut[i] - cut[j]).norm(), a = i, b = j;
  const Eigen::Vector2d ex = (cut[b] - cut[a]).normalized();
  size_t c = 0;
  double far = -1;
  for (size_t i = 0; i < cut.size(); ++i) {
    const Eigen::Vector2d q = cut[i] - cut[a];
    const double h = std::abs(q.x() * ex.y() - q.y() * ex.x());
    if (h > far) far = h, c = i;
  }
  return {cut[a], cut[b], cut[c]};
}

}  // namespace trusmesh::test
