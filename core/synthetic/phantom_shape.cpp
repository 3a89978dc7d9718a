// core/synthetic/phantom_shape.cpp — the phantom's gland (core/synthetic/phantom_shape.h).
#include "core/synthetic/phantom_shape.h"

#include "core/synthetic/phantom_detail.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace trusmesh {

using phantom_detail::kPi;
using phantom_detail::sq;
using phantom_detail::stream;

double PhantomShape::radius(const Eigen::Vector3d& d) const {
  const double s = 1.0 + apex_taper * d.z();
  const double an = std::max(0.0, -d.y());
  const double a = semi_lr * s * (1.0 - anterior_narrowing * an * an);
  const double b = semi_ap * s;
  const double re = 1.0 / std::sqrt(sq(d.x() / a) + sq(d.y() / b) + sq(d.z() / semi_cc));
  const double t = re * std::max(0.0, d.y()) / posterior_flat;
  const double t2 = t * t;
  const double rf = re * std::pow(1.0 + t2 * t2 * t2, -1.0 / 6.0);
  const double bulge = 1.0 + lobe * std::exp(-(1.0 - d.dot(lobe_direction)) / (lobe_width * lobe_width));
  return scale * rf * (1.0 + asymmetry * d.x()) * bulge;
}

StarShape PhantomShape::star() const {
  StarShape s;
  s.center = center;
  const PhantomShape copy = *this;
  s.radius = [copy](const Eigen::Vector3d& d) { return copy.radius(d.normalized()); };
  return s;
}

double star_volume_ml(const StarShape& shape, int n) {
  if (!shape.radius || n < 4) throw std::invalid_argument("star_volume_ml: no radius function or n < 4");
  double v = 0;
  const double dt = kPi / n, dp = kPi / n;  // 2n azimuthal cells of pi/n
  for (int a = 0; a < n; ++a) {
    const double t = (a + 0.5) * dt;
    double ring = 0;
    for (int b = 0; b < 2 * n; ++b) {
      const double p = (b + 0.5) * dp;
      const double r = shape.radius(Eigen::Vector3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)));
      ring += r * r * r;
    }
    v += ring * std::sin(t);
  }
  return v * dt * dp / 3.0 / 1000.0;
}

PhantomShape phantom_shape(unsigned seed, const Eigen::Vector3d& center) {
  std::mt19937 rng = stream(seed, 1);
  auto U = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  PhantomShape s;
  s.center = center;
  s.semi_lr = U(20.0, 24.0);
  s.semi_ap = s.semi_lr * U(0.72, 0.86);
  s.semi_cc = s.semi_lr * U(0.68, 0.88);
  s.posterior_flat = s.semi_ap * U(0.68, 0.82);
  s.apex_taper = U(0.12, 0.28);
  s.anterior_narrowing = U(0.04, 0.16);
  s.asymmetry = U(-0.06, 0.06);
  s.lobe = U(0.0, 0.16);
  s.lobe_width = U(0.24, 0.34);
  s.lobe_direction = Eigen::Vector3d(U(-0.1, 0.1), U(0.1, 0.35), 1.0).normalized();
  const double target_ml = std::exp(U(std::log(24.0), std::log(72.0)));
  s.scale = 1.0;
  const double v0 = star_volume_ml(s.star());
  s.scale = std::cbrt(target_ml / v0);
  s.volume_ml = star_volume_ml(s.star());
  return s;
}

}  // namespace trusmesh
