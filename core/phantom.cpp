// core/phantom.cpp — the synthetic TRUS phantom: gland shape, scene (probe,
// fan, invisible parts), the volume's image model and the demo session.
//
// Image model, per voxel at world p, probe-frame q = (u, v, w) (u lateral,
// v posterior, w along the probe axis; the beam runs from (0, 0, w) to q):
//   amplitude A = (T + capsule + calcification + near field) * S * att * shadow
//   T        echogenicity: gland interior (dark, textured, darker transition
//            zone, urethra) blended over ~0.7 mm into periprostatic tissue
//            (bright, lobular texture); the bladder anechoic with a bright wall;
//            in a faded sector the tissue next to the gland takes the gland's
//            level and the capsule echo is off (the boundary is invisible)
//   capsule  capsule_echo |cos(beam, normal)|^power, Gaussian across the surface
//   S        speckle: |complex Gaussian| after a Gaussian point-spread function
//            (axial/lateral/elevation widths), normalised to mean 1
//   att      10^(-attenuation * depth / 20)
//   shadow   the transmission through the calcifications along the beam
// displayed by log compression: 255 * (20 log10 A - white + range) / range.
// Every random number is a hash of (seed, stream, index), so the result does
// not depend on the number of threads.
#include "core/phantom.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace trusmesh {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

inline double sq(double x) { return x * x; }

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// ---------------------------------------------------------------------------
// Counter-based random numbers (splitmix64): thread-count independent.

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
inline double unit01(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/// Smooth value noise in about [-1, 1]: random values on a cubic lattice of
/// `cell` mm, interpolated with the quintic fade (C^2).
class ValueNoise {
 public:
  ValueNoise(double cell_mm, std::uint64_t seed) : inv_(1.0 / cell_mm), seed_(mix64(seed)) {}
  double operator()(const Eigen::Vector3d& p) const {
    const double x = p.x() * inv_, y = p.y() * inv_, z = p.z() * inv_;
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const long ix = static_cast<long>(fx), iy = static_cast<long>(fy), iz = static_cast<long>(fz);
    const double tx = fade(x - fx), ty = fade(y - fy), tz = fade(z - fz);
    double c[2][2][2];
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) c[a][b][d] = lattice(ix + a, iy + b, iz + d);
    auto lerp = [](double u, double v, double t) { return u + (v - u) * t; };
    const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
    const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
    return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
  }

 private:
  static double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
  double lattice(long i, long j, long k) const {
    const std::uint64_t h = mix64(seed_ ^ (static_cast<std::uint64_t>(i) * 0x9E3779B185EBCA87ULL) ^
                                  (static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL) ^
                                  (static_cast<std::uint64_t>(k) * 0x165667B19E3779F9ULL));
    return 2.0 * unit01(h) - 1.0;
  }
  double inv_;
  std::uint64_t seed_;
};

/// Two octaves of value noise, std about 0.3.
struct Texture {
  ValueNoise a, b;
  Texture(double cell_mm, std::uint64_t seed) : a(cell_mm, seed), b(0.45 * cell_mm, seed ^ 0x5bd1e995ULL) {}
  double operator()(const Eigen::Vector3d& p) const { return 0.75 * a(p) + 0.4 * b(p); }
};

std::mt19937 stream(unsigned seed, unsigned which) {
  std::seed_seq seq{seed, which, 0x70686eu};
  return std::mt19937(seq);
}

/// Runs fn(begin, end) over [0, n) split into `threads` contiguous parts.
void parallel_for(int n, int threads, const std::function<void(int, int)>& fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    const int b = static_cast<int>(static_cast<long>(n) * t / threads);
    const int e = static_cast<int>(static_cast<long>(n) * (t + 1) / threads);
    pool.emplace_back(fn, b, e);
  }
  for (std::thread& th : pool) th.join();
}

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

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& d) {
  const Eigen::Vector3d t = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return d.cross(t).normalized();
}

// ---------------------------------------------------------------------------
// Radius and normal of the gland on a cube map (the volume needs them ~10^7
// times): each face a grid over (a, b) in [-1 - pad, 1 + pad] of the
// directions (+-1, a, b) (axes permuted), so bilinear interpolation never
// crosses a face. < 0.01 mm from the analytic surface at 160 cells a face.

class RadiusTable {
 public:
  explicit RadiusTable(const PhantomShape& shape, int n = 160) : n_(n), m_(n + 3) {
    h_ = 2.0 / n;
    r_.resize(static_cast<size_t>(6) * m_ * m_);
    nrm_.resize(r_.size());
    const double e = 1e-4;
    for (int f = 0; f < 6; ++f)
      for (int b = 0; b < m_; ++b)
        for (int a = 0; a < m_; ++a) {
          const Eigen::Vector3d d = direction(f, -1.0 - h_ + a * h_, -1.0 - h_ + b * h_).normalized();
          const double r = shape.radius(d);
          const Eigen::Vector3d e1 = any_perpendicular(d), e2 = d.cross(e1);
          const double g1 = (shape.radius((d + e * e1).normalized()) - shape.radius((d - e * e1).normalized())) / (2 * e);
          const double g2 = (shape.radius((d + e * e2).normalized()) - shape.radius((d - e * e2).normalized())) / (2 * e);
          const size_t at = (static_cast<size_t>(f) * m_ + b) * m_ + a;
          r_[at] = static_cast<float>(r);
          nrm_[at] = (d - (g1 * e1 + g2 * e2) / r).normalized().cast<float>();
        }
  }
  /// Radius and outward unit normal along the unit direction d.
  void lookup(const Eigen::Vector3d& d, double& r, Eigen::Vector3d& n) const {
    const double ax = std::abs(d.x()), ay = std::abs(d.y()), az = std::abs(d.z());
    int f;
    double u, v;
    if (ax >= ay && ax >= az) {
      f = d.x() > 0 ? 0 : 1;
      u = d.y() / ax;
      v = d.z() / ax;
    } else if (ay >= az) {
      f = d.y() > 0 ? 2 : 3;
      u = d.z() / ay;
      v = d.x() / ay;
    } else {
      f = d.z() > 0 ? 4 : 5;
      u = d.x() / az;
      v = d.y() / az;
    }
    const double x = (u + 1.0 + h_) / h_, y = (v + 1.0 + h_) / h_;
    const int a0 = std::clamp(static_cast<int>(x), 0, m_ - 2), b0 = std::clamp(static_cast<int>(y), 0, m_ - 2);
    const double fx = x - a0, fy = y - b0;
    const size_t i00 = (static_cast<size_t>(f) * m_ + b0) * m_ + a0, i10 = i00 + 1, i01 = i00 + m_, i11 = i01 + 1;
    const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    r = w00 * r_[i00] + w10 * r_[i10] + w01 * r_[i01] + w11 * r_[i11];
    n = (w00 * nrm_[i00] + w10 * nrm_[i10] + w01 * nrm_[i01] + w11 * nrm_[i11]).cast<double>().normalized();
  }

 private:
  static Eigen::Vector3d direction(int f, double u, double v) {
    switch (f) {
      case 0: return {1.0, u, v};
      case 1: return {-1.0, u, v};
      case 2: return {v, 1.0, u};
      case 3: return {v, -1.0, u};
      case 4: return {u, v, 1.0};
      default: return {u, v, -1.0};
    }
  }
  int n_, m_;
  double h_;
  std::vector<float> r_;
  std::vector<Eigen::Vector3f> nrm_;
};

void check_options(const PhantomOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("phantom: " + what); };
  if (!(o.spacing_mm >= 0.1 && o.spacing_mm <= 2.0)) bad("spacing_mm must be within [0.1, 2] mm");
  if (!o.center.allFinite() || o.center.cwiseAbs().maxCoeff() > 1e4) bad("center must be finite and within 1e4 mm");
  if (!(std::abs(o.tilt_deg) <= 90.0)) bad("tilt_deg must be within [-90, 90]");
  if (!(o.tilt_axis.norm() > 0) || !o.tilt_axis.allFinite()) bad("tilt_axis must be non-zero");
  if (!(o.probe_radius_mm > 0 && o.probe_radius_mm <= 30)) bad("probe_radius_mm must be within (0, 30]");
  if (!(o.rectal_wall_mm >= 0 && o.rectal_wall_mm <= 30)) bad("rectal_wall_mm must be within [0, 30]");
  if (!(o.fan_half_angle_deg > 10 && o.fan_half_angle_deg < 90)) bad("fan_half_angle_deg must be within (10, 90)");
  if (!(o.fan_depth_mm > 10 && o.fan_depth_mm <= 200)) bad("fan_depth_mm must be within (10, 200]");
  if (!(o.fov_lateral_margin_mm >= 0 && o.fov_axial_margin_mm >= 0 && o.fov_posterior_mm >= -o.probe_radius_mm))
    bad("field-of-view margins must be >= 0");
  if (!(o.speckle_axial_mm > 0 && o.speckle_lateral_mm >= o.speckle_axial_mm && o.speckle_elevation_mm > 0))
    bad("speckle sizes must be > 0, lateral >= axial");
  if (!(o.gland_echo > 0 && o.tissue_echo > 0 && o.capsule_echo >= 0 && o.capsule_thickness_mm > 0))
    bad("echo amplitudes must be > 0 (capsule >= 0)");
  if (!(o.gland_texture >= 0 && o.tissue_texture >= 0 && o.transition_zone >= 0 && o.transition_zone < 1))
    bad("textures must be >= 0, transition_zone in [0, 1)");
  if (!(o.attenuation_db_per_cm >= 0)) bad("attenuation_db_per_cm must be >= 0");
  if (o.calcifications < 0 || o.calcifications > 20) bad("calcifications must be within [0, 20]");
  if (o.faded_sectors < 0 || o.faded_sectors > 8) bad("faded_sectors must be within [0, 8]");
  if (!(o.faded_half_angle_deg > 0 && o.faded_half_angle_deg <= 60)) bad("faded_half_angle_deg must be within (0, 60]");
  if (!(o.shadow_transmission >= 0 && o.shadow_transmission <= 1)) bad("shadow_transmission must be within [0, 1]");
  if (!(o.display_gamma > 0 && o.display_gamma <= 2 && o.display_white > 0)) bad("display_gamma must be in (0, 2], display_white > 0");
  if (o.mesh_resolution < 4 || o.mesh_resolution > 256) bad("mesh_resolution must be within [4, 256]");
  if (o.demo_planes < 1 || o.demo_planes > 100) bad("demo_planes must be within [1, 100]");
  if (o.threads < 1) bad("threads must be >= 1");
}

Eigen::Matrix3d probe_rotation(const PhantomOptions& o) {
  return Eigen::AngleAxisd(o.tilt_deg * kDeg, o.tilt_axis.normalized()).toRotationMatrix();
}

}  // namespace

// ---------------------------------------------------------------------------
// Shape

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

// ---------------------------------------------------------------------------
// Scene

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

double PhantomScene::fade(const Eigen::Vector3d& c, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d v = p - c;
  const double L = v.norm();
  if (L == 0 || faded.empty()) return 0.0;
  const Eigen::Vector3d d = v / L;
  double f = 0;
  for (const FadedSector& s : faded) {
    const double ang = std::acos(std::clamp(d.dot(s.axis), -1.0, 1.0)) / kDeg;
    f = std::max(f, 1.0 - smoothstep(s.half_angle_deg, s.half_angle_deg + s.edge_deg, ang));
  }
  return f;
}

namespace {
/// Transmission at probe-frame point q through the shadows of calcifications
/// at probe-frame centres cq with radii cr, each widened by `extra` mm.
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

double shadow_transmission_at(const PhantomScene& sc, const Eigen::Vector3d& q, double t0, double extra) {
  std::vector<Eigen::Vector3d> cq;
  std::vector<double> cr;
  for (const Calcification& c : sc.calcifications) {
    cq.push_back(sc.to_probe(c.center));
    cr.push_back(c.radius_mm);
  }
  return shadow_transmission_at(cq, cr, q, t0, extra);
}
}  // namespace

double PhantomScene::transmission(const Eigen::Vector3d& p) const {
  return shadow_transmission_at(*this, to_probe(p), shadow_transmission, 0.0);
}

bool PhantomScene::boundary_visible(const Eigen::Vector3d& c, const Eigen::Vector3d& p, double margin_deg) const {
  if (!in_fan(p, 2.0)) return false;
  const Eigen::Vector3d ijk = (grid.direction * grid.spacing.asDiagonal()).inverse() * (p - grid.origin);
  for (int a = 0; a < 3; ++a) {
    const double m = 2.0 / grid.spacing(a);
    if (ijk(a) < m || ijk(a) > grid.size[static_cast<size_t>(a)] - 1 - m) return false;
  }
  const Eigen::Vector3d d = (p - c).normalized();
  for (const FadedSector& s : faded) {
    const double ang = std::acos(std::clamp(d.dot(s.axis), -1.0, 1.0)) / kDeg;
    if (ang < s.half_angle_deg + s.edge_deg + margin_deg) return false;
  }
  return shadow_transmission_at(*this, to_probe(p), 0.0, 1.0) > 0.999;
}

PhantomScene phantom_scene(const PhantomShape& shape, const PhantomOptions& o) {
  check_options(o);
  PhantomScene sc;
  sc.seed = o.seed;
  sc.shadow_transmission = o.shadow_transmission;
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

// ---------------------------------------------------------------------------
// Volume

Volume make_trus_volume(const PhantomShape& shape, const PhantomOptions& o) {
  return make_trus_volume(shape, phantom_scene(shape, o), o);
}

Volume make_trus_volume(const PhantomShape& shape, const PhantomScene& sc, const PhantomOptions& o) {
  check_options(o);
  const VoxelGrid& g = sc.grid;
  const int nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const size_t N = static_cast<size_t>(g.count());
  const double s = g.spacing(0);
  const Eigen::Matrix3d R = g.direction;
  const Eigen::Vector3d q0 = sc.to_probe(g.origin);  // probe frame of voxel (0, 0, 0)
  const int T = o.threads;
  const std::uint64_t seed = mix64(0x7472757300000000ULL ^ o.seed);

  // --- speckle: complex Gaussian white noise -> PSF -> envelope ----------
  std::vector<float> re(N), im(N), tmp(N);
  // White noise, real and imaginary parts each the sum of two uniforms (the
  // point-spread function below sums many of them: Gaussian enough).
  parallel_for(nz, T, [&](int k0, int k1) {
    for (size_t idx = static_cast<size_t>(k0) * nx * ny; idx < static_cast<size_t>(k1) * nx * ny; ++idx) {
      const std::uint64_t h = mix64(seed ^ (idx * 0x9E3779B97F4A7C15ULL));
      constexpr float k16 = 1.0f / 65536.0f;
      re[idx] = static_cast<float>((h & 0xffff) + ((h >> 16) & 0xffff)) * k16 - 1.0f;
      im[idx] = static_cast<float>(((h >> 32) & 0xffff) + (h >> 48)) * k16 - 1.0f;
    }
  });
  auto kernel = [](double sigma_vox) {
    std::vector<float> w;
    if (sigma_vox < 0.25) return std::vector<float>{1.0f};
    const int M = static_cast<int>(std::ceil(2.5 * sigma_vox));
    double sum = 0;
    for (int m = -M; m <= M; ++m) sum += std::exp(-0.5 * sq(m / sigma_vox));
    for (int m = -M; m <= M; ++m) w.push_back(static_cast<float>(std::exp(-0.5 * sq(m / sigma_vox)) / sum));
    return w;
  };
  // Axial PSF in-slice (isotropic in i, j: the beam turns across the fan),
  // elevation along k; the extra lateral width along the arc below.
  const std::vector<float> kij = kernel(o.speckle_axial_mm / s), kk = kernel(o.speckle_elevation_mm / s);
  // Separable Gaussian blur along one index axis (edges clamped), whole rows
  // at a time so that the inner loops run over contiguous memory.
  auto blur = [&](std::vector<float>& f, int axis, const std::vector<float>& w) {
    const int M = static_cast<int>(w.size() / 2);
    if (M == 0) return;
    parallel_for(nz, T, [&](int k0, int k1) {
      std::vector<float> row(static_cast<size_t>(nx + 2 * M));
      for (int k = k0; k < k1; ++k)
        for (int j = 0; j < ny; ++j) {
          float* out = &tmp[static_cast<size_t>(g.index(0, j, k))];
          if (axis == 0) {
            const float* in = &f[static_cast<size_t>(g.index(0, j, k))];
            for (int i = -M; i < nx + M; ++i) row[static_cast<size_t>(i + M)] = in[std::clamp(i, 0, nx - 1)];
            for (int i = 0; i < nx; ++i) {
              float acc = 0;
              for (int m = 0; m <= 2 * M; ++m) acc += w[static_cast<size_t>(m)] * row[static_cast<size_t>(i + m)];
              out[i] = acc;
            }
          } else {
            std::fill(out, out + nx, 0.0f);
            for (int m = -M; m <= M; ++m) {
              const int jj = axis == 1 ? std::clamp(j + m, 0, ny - 1) : j;
              const int kk2 = axis == 2 ? std::clamp(k + m, 0, nz - 1) : k;
              const float* in = &f[static_cast<size_t>(g.index(0, jj, kk2))];
              const float wm = w[static_cast<size_t>(m + M)];
              for (int i = 0; i < nx; ++i) out[i] += wm * in[i];
            }
          }
        }
    });
    f.swap(tmp);
  };
  for (std::vector<float>* f : {&re, &im}) {
    blur(*f, 0, kij);
    blur(*f, 1, kij);
    blur(*f, 2, kk);
  }

  Volume vol;
  vol.grid = g;
  vol.file_type = PixelType::UInt8;
  vol.data.assign(N, 0.0f);
  std::vector<float>& env = vol.data;  // the envelope first, the image after
  const double sig_t = std::sqrt(std::max(0.0, sq(o.speckle_lateral_mm) - sq(o.speckle_axial_mm))) / s;
  // taps along the arc every `hs` voxels out to 2.2 sigma
  const double hs = std::max(0.75, 0.8 * sig_t);
  const int Mt = sig_t < 0.25 ? 0 : static_cast<int>(std::ceil(2.2 * sig_t / hs));
  std::vector<double> wt;
  for (int m = -Mt; m <= Mt; ++m) wt.push_back(Mt == 0 ? 1.0 : std::exp(-0.5 * sq(m * hs / sig_t)));
  std::vector<double> slice_sum(static_cast<size_t>(nz), 0.0);
  parallel_for(nz, T, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      double sum = 0;
      const size_t base = static_cast<size_t>(k) * nx * ny;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const double u = q0.x() + i * s, v = q0.y() + j * s;
          const double r = std::hypot(u, v);
          const double tx = r > 0 ? -v / r * hs : hs, ty = r > 0 ? u / r * hs : 0.0;  // one tap along the arc, index units
          double ar = 0, ai = 0;
          for (int m = -Mt; m <= Mt; ++m) {
            const double x = std::clamp(i + m * tx, 0.0, nx - 1.0), y = std::clamp(j + m * ty, 0.0, ny - 1.0);
            const int x0 = std::min(static_cast<int>(x), nx - 2 < 0 ? 0 : nx - 2);
            const int y0 = std::min(static_cast<int>(y), ny - 2 < 0 ? 0 : ny - 2);
            const double fx = x - x0, fy = y - y0;
            const size_t a = base + static_cast<size_t>(y0) * nx + x0;
            const size_t b = a + (nx > 1 ? 1 : 0), c = a + (ny > 1 ? nx : 0), d = c + (nx > 1 ? 1 : 0);
            const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
            const double wm = wt[static_cast<size_t>(m + Mt)];
            ar += wm * (w00 * re[a] + w10 * re[b] + w01 * re[c] + w11 * re[d]);
            ai += wm * (w00 * im[a] + w10 * im[b] + w01 * im[c] + w11 * im[d]);
          }
          const double e = std::sqrt(ar * ar + ai * ai);
          env[base + static_cast<size_t>(j) * nx + i] = static_cast<float>(e);
          sum += e;
        }
      slice_sum[static_cast<size_t>(k)] = sum;
    }
  });
  re.clear();
  re.shrink_to_fit();
  im.clear();
  im.shrink_to_fit();
  // A light in-slice smoothing of the envelope (the scanner's interpolation):
  // the speckle's nulls become dark patches, not single black voxels.
  {
    const std::vector<float> kp = kernel(0.6);  // voxels
    blur(env, 0, kp);
    blur(env, 1, kp);
  }
  tmp.clear();
  tmp.shrink_to_fit();
  double total = 0;
  for (double x : slice_sum) total += x;
  const double inv_mean = total > 0 ? static_cast<double>(N) / total : 1.0;

  // --- tissue model --------------------------------------------------------
  const RadiusTable table(shape);
  const Eigen::Vector3d C = shape.center;
  const Texture tex_in(2.6, seed ^ 0x11), tex_tz(1.6, seed ^ 0x12), tex_out(4.0, seed ^ 0x13);
  const double sc_len = shape.scale;
  const Eigen::Vector3d tz_center = C + sc_len * Eigen::Vector3d(0.0, -0.18 * shape.semi_ap, 0.12 * shape.semi_cc);
  const Eigen::Vector3d tz_radii = 0.58 * sc_len * Eigen::Vector3d(shape.semi_lr, shape.semi_ap, shape.semi_cc);
  const Eigen::Vector3d ure_a = C + sc_len * Eigen::Vector3d(0.0, 0.05 * shape.semi_ap, -1.1 * shape.semi_cc);
  const Eigen::Vector3d ure_b = C + sc_len * Eigen::Vector3d(0.0, -0.2 * shape.semi_ap, 1.1 * shape.semi_cc);
  const Eigen::Vector3d ure_d = (ure_b - ure_a).normalized();
  const double ure_len = (ure_b - ure_a).norm();
  const bool has_bladder = sc.bladder_radii.minCoeff() > 0;
  const double bl_rmin = has_bladder ? sc.bladder_radii.minCoeff() : 1.0;
  const double cos_half = std::cos(sc.fan_half_angle_deg * kDeg), depth_max = sc.fan_depth_mm, Rp = sc.probe_radius_mm;
  const double att_per_mm = -o.attenuation_db_per_cm / 200.0 * std::log(10.0);
  const double near_end = std::max(1.0, std::min(4.5, 0.9 * o.rectal_wall_mm));
  const double inv_white = 1.0 / o.display_white;
  std::vector<Eigen::Vector3d> calc_q;
  std::vector<double> calc_r;
  for (const Calcification& c : sc.calcifications) {
    calc_q.push_back(sc.to_probe(c.center));
    calc_r.push_back(c.radius_mm);
  }

  parallel_for(nz, T, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const size_t idx = static_cast<size_t>(g.index(i, j, k));
          const Eigen::Vector3d q(q0.x() + i * s, q0.y() + j * s, q0.z() + k * s);
          const double r = std::hypot(q.x(), q.y());
          const double depth = r - Rp;
          if (depth < 0 || depth > depth_max || -q.y() < r * cos_half) {  // outside the fan
            env[idx] = 0.0f;
            continue;
          }
          const Eigen::Vector3d p = sc.probe_origin + R * q;
          const Eigen::Vector3d x = p - C;
          const double dist = x.norm();
          double rs = 1, sd = -1e9;
          Eigen::Vector3d n = Eigen::Vector3d::UnitZ(), d = Eigen::Vector3d::UnitZ();
          if (dist > 1e-9) {
            d = x / dist;
            table.lookup(d, rs, n);
            sd = (dist - rs) * std::max(0.2, n.dot(d));
          }
          // gland interior
          double t_in = 0;
          if (sd < 12.0) {
            t_in = o.gland_echo * std::exp(o.gland_texture * 1.6 * tex_in(x));
            const double tz = 1.0 - smoothstep(0.85, 1.15, (p - tz_center).cwiseQuotient(tz_radii).norm());
            if (tz > 0) t_in *= 1.0 - tz * (o.transition_zone - 0.35 * o.transition_zone * tex_tz(x) * 2.0);
            const double along = std::clamp((p - ure_a).dot(ure_d), 0.0, ure_len);
            const double ud = (p - ure_a - along * ure_d).norm();
            t_in *= 1.0 - 0.65 * std::exp(-0.5 * sq(ud / 1.1));
          }
          // periprostatic tissue, faded next to the gland in the faded sectors
          double t_out = 0, f = 0;
          if (sd > -1.5) {
            t_out = o.tissue_echo * std::exp(o.tissue_texture * 1.6 * tex_out(x));
            if (sd < 14.0) {
              f = sc.fade(C, p);
              if (f > 0) {
                const double w = f * (1.0 - smoothstep(5.0, 11.0, sd));
                const double t_g = o.gland_echo * std::exp(o.gland_texture * 1.6 * tex_in(x));
                t_out = (1.0 - w) * t_out + w * t_g;
              }
            }
          }
          const double win = 1.0 - smoothstep(-0.35, 0.35, sd);
          double amp = win * t_in + (1.0 - win) * t_out;
          // capsule echo
          const Eigen::Vector3d beam = R * Eigen::Vector3d(q.x() / r, q.y() / r, 0.0);
          if (std::abs(sd) < 4.0 * o.capsule_thickness_mm)
            amp += o.capsule_echo * (1.0 - f) * std::pow(std::abs(beam.dot(n)), o.capsule_cos_power) *
                   std::exp(-0.5 * sq(sd / o.capsule_thickness_mm));
          // bladder (anechoic, bright wall where the beam meets it)
          if (has_bladder) {
            const Eigen::Vector3d y = (p - sc.bladder_center).cwiseQuotient(sc.bladder_radii);
            const double sdb = (y.norm() - 1.0) * bl_rmin;
            if (sdb < 3.0) {
              const double wb = 1.0 - smoothstep(-0.9, 0.0, sdb);
              amp = (1.0 - wb) * amp + wb * 0.025;
              const Eigen::Vector3d nb = y.cwiseQuotient(sc.bladder_radii).normalized();
              amp += 1.6 * std::abs(beam.dot(nb)) * std::exp(-0.5 * sq((sdb + 0.3) / 0.5));
            }
          }
          // calcifications: specular, so only half under the speckle
          double calc = 0;
          for (size_t c = 0; c < calc_q.size(); ++c) {
            const double dc = (q - calc_q[c]).squaredNorm();
            const double rc = calc_r[c];
            if (dc < sq(3.0 * rc)) calc += o.calcification_echo * std::exp(-0.5 * dc / sq(0.65 * rc));
          }
          // near field: the probe's footprint (reverberation rings, dark rectal wall)
          if (depth < near_end + 1.0) {
            amp *= 0.25 + 0.75 * smoothstep(0.5 * near_end, near_end, depth);
            for (int m = 0; m < 4; ++m) amp += 2.4 * std::pow(0.45, m) * std::exp(-0.5 * sq((depth - 0.35 - 1.2 * m) / 0.16));
          }
          const double att = std::exp(att_per_mm * depth);
          const double shadow = calc_q.empty() ? 1.0 : shadow_transmission_at(calc_q, calc_r, q, sc.shadow_transmission, 0.0);
          const double speckle = env[idx] * inv_mean;
          const double a = (amp * att * shadow + 0.01) * speckle + calc * att * (0.5 + 0.5 * speckle);
          env[idx] = static_cast<float>(std::round(std::min(255.0, 255.0 * std::pow(a * inv_white, o.display_gamma))));
        }
  });
  vol.notes.push_back("synthetic TRUS phantom, seed " + std::to_string(o.seed));
  return vol;
}

// ---------------------------------------------------------------------------
// Demo session

namespace {

/// Points along a polyline at arc length s (closed: modulo the length).
struct Polyline {
  std::vector<Eigen::Vector3d> P;
  std::vector<double> cum;
  bool closed;
  Polyline(std::vector<Eigen::Vector3d> pts, bool is_closed) : P(std::move(pts)), closed(is_closed) {
    cum.assign(P.size() + (closed ? 1 : 0), 0.0);
    for (size_t i = 1; i < cum.size(); ++i) cum[i] = cum[i - 1] + (P[i % P.size()] - P[i - 1]).norm();
  }
  double length() const { return cum.back(); }
  Eigen::Vector3d at(double t) const {
    const double L = length();
    if (closed) {
      t = std::fmod(t, L);
      if (t < 0) t += L;
    } else {
      t = std::clamp(t, 0.0, L);
    }
    size_t i = static_cast<size_t>(std::upper_bound(cum.begin(), cum.end(), t) - cum.begin());
    i = std::clamp<size_t>(i, 1, cum.size() - 1) - 1;
    const double seg = cum[i + 1] - cum[i];
    const double f = seg > 0 ? (t - cum[i]) / seg : 0.0;
    return (1.0 - f) * P[i] + f * P[(i + 1) % P.size()];
  }
};

std::string json_vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(10) << "[" << v.x() << "," << v.y() << "," << v.z() << "]";
  return s.str();
}

}  // namespace

Session phantom_demo_session(const PhantomShape& shape, const PhantomScene& sc, const vspring::TriMesh& truth,
                             const Volume* volume, int nplanes) {
  if (nplanes < 1) throw std::invalid_argument("phantom_demo_session: planes must be >= 1");
  const MeshSlicer slicer(truth);
  const Eigen::Vector3d C = shape.center;
  const Eigen::Matrix3d R = sc.grid.direction;
  const Eigen::Vector3d axis = R.col(2);
  std::mt19937 rng = stream(sc.seed, 3);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto extent_along = [&](const Eigen::Vector3d& nrm) {
    const Eigen::VectorXd t = (truth.V.rowwise() - C.transpose()) * nrm;
    return std::pair<double, double>(t.minCoeff(), t.maxCoeff());
  };
  auto plane_at = [&](const Eigen::Vector3d& normal, double fraction) {
    Plane pl;
    pl.normal = normal.normalized();
    const auto [lo, hi] = extent_along(pl.normal);
    pl.origin = C + (0.5 * (lo + hi) + fraction * (hi - lo)) * pl.normal;
    return pl;
  };

  std::vector<Plane> planes;
  // Transverse (normal along the probe axis), tilted up to 6 degrees.
  for (double f : {-0.3, -0.1, 0.1, 0.3}) {
    const Eigen::Vector3d t = (R * Eigen::Vector3d(U(-1, 1), U(-1, 1), 0.0)).normalized();
    planes.push_back(plane_at(Eigen::AngleAxisd(U(0, 6) * kDeg, t) * axis, f + U(-0.03, 0.03)));
  }
  // Sagittal, fanned about the probe axis (the plane holds the axis).
  for (double a : {-24.0, 0.0, 24.0}) {
    const double ph = (a + U(-4, 4)) * kDeg;
    const Eigen::Vector3d beam = R * Eigen::Vector3d(std::sin(ph), -std::cos(ph), 0.0);
    Plane pl;
    pl.normal = axis.cross(beam).normalized();
    pl.origin = sc.probe_origin;
    planes.push_back(pl);
  }
  // Oblique.
  std::normal_distribution<double> gauss(0.0, 1.0);
  while (static_cast<int>(planes.size()) < std::max(nplanes, 7)) {
    Eigen::Vector3d nrm(gauss(rng), gauss(rng), gauss(rng));
    if (nrm.norm() < 1e-6) continue;
    planes.push_back(plane_at(nrm, U(-0.15, 0.15)));
  }

  planes.resize(static_cast<size_t>(nplanes));

  struct Arc {
    size_t plane;
    double len;
    bool second;
    std::vector<Eigen::Vector3d> pts;
  };
  std::vector<Arc> arcs;
  const double step = 0.5, trim = 1.0, min_len = 8.0, max_frac = 0.65, spacing = 1.0;
  for (size_t pi = 0; pi < planes.size(); ++pi) {
    const vspring::Points loop = slicer.loop(planes[pi]);
    if (loop.rows() < 3) continue;
    std::vector<Eigen::Vector3d> lp;
    for (Eigen::Index i = 0; i < loop.rows(); ++i) lp.push_back(loop.row(i).transpose());
    const Polyline line(lp, true);
    const double L = line.length();
    const int m = std::max(8, static_cast<int>(std::lround(L / step)));
    const double ds = L / m;
    std::vector<char> vis(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) vis[static_cast<size_t>(i)] = sc.boundary_visible(C, line.at(i * ds)) ? 1 : 0;
    // Maximal visible runs, circularly: [start, start + count) in samples.
    std::vector<std::pair<int, int>> runs;
    const int first_gap = static_cast<int>(std::find(vis.begin(), vis.end(), 0) - vis.begin());
    if (first_gap == m) {
      runs.push_back({static_cast<int>(U(0, m)), m});  // all visible: start anywhere
    } else {
      int i = 0;
      while (i < m) {
        const int a = (first_gap + i) % m;
        if (!vis[static_cast<size_t>(a)]) {
          ++i;
          continue;
        }
        int cnt = 0;
        while (i < m && vis[static_cast<size_t>((first_gap + i) % m)]) {
          ++cnt;
          ++i;
        }
        runs.push_back({a, cnt});
      }
    }
    std::vector<std::pair<double, double>> spans;  // (start arc length, length)
    for (const auto& [a, cnt] : runs) {
      double s0 = a * ds + trim, len = (cnt - 1) * ds - 2.0 * trim;
      if (len < min_len) continue;
      if (len > max_frac * L) {
        const double keep = max_frac * L;
        s0 += U(0, len - keep);
        len = keep;
      }
      spans.push_back({s0, len});
    }
    std::sort(spans.begin(), spans.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
    if (spans.size() > 2) spans.resize(2);
    // One long stretch: drawn as two strokes with a gap (10 % of the loop).
    if (spans.size() == 1 && spans[0].second > 0.45 * L) {
      const auto [s0, len] = spans[0];
      const double gap = 0.1 * L, first = (len - gap) * U(0.4, 0.6);
      spans = {{s0, first}, {s0 + first + gap, len - gap - first}};
    }
    for (size_t k = 0; k < spans.size(); ++k) {
      const auto [s0, len] = spans[k];
      Arc arc{pi, len, k == 1, {}};
      const int n = std::max(1, static_cast<int>(std::lround(len / spacing)));
      const Plane& pl = planes[pi];
      for (int t = 0; t <= n; ++t) {
        Eigen::Vector3d p = line.at(s0 + len * t / n);
        p -= (p - pl.origin).dot(pl.normal) * pl.normal;  // on the plane up to rounding
        arc.pts.push_back(p);
      }
      arcs.push_back(std::move(arc));
    }
  }
  // At most 1.5 contours per plane: drop the shortest second arcs.
  const size_t cap = static_cast<size_t>(std::lround(1.5 * nplanes));
  while (arcs.size() > cap) {
    auto it = std::min_element(arcs.begin(), arcs.end(), [](const Arc& x, const Arc& y) {
      return std::make_pair(!x.second, x.len) < std::make_pair(!y.second, y.len);
    });
    arcs.erase(it);
  }

  Session session;
  int id = 1;
  for (Arc& a : arcs) {
    Contour c;
    c.id = id++;
    c.closed = false;
    c.plane = planes[a.plane];
    c.points = std::move(a.pts);
    session.contours.push_back(std::move(c));
  }
  ImageRef img;
  img.path = "volume.mha";
  session.image = img;
  Display disp;
  if (volume && !volume->data.empty()) {
    std::array<long, 256> hist{};
    long nonzero = 0;
    for (float v : volume->data) {
      const int b = std::clamp(static_cast<int>(std::lround(v)), 0, 255);
      if (b > 0) {
        ++hist[static_cast<size_t>(b)];
        ++nonzero;
      }
    }
    if (nonzero > 0) {
      auto pct = [&](double f) {
        long acc = 0;
        for (int b = 1; b < 256; ++b) {
          acc += hist[static_cast<size_t>(b)];
          if (acc >= f * nonzero) return b;
        }
        return 255;
      };
      const int lo = pct(0.01), hi = pct(0.995);
      disp.window = std::max(1, hi - lo);
      disp.level = 0.5 * (lo + hi);
    }
  }
  session.display = disp;

  std::ostringstream ph;
  ph << std::setprecision(10) << "{\"seed\":" << sc.seed << ",\"volume_ml\":" << shape.volume_ml
     << ",\"center\":" << json_vec(C) << ",\"probe_origin\":" << json_vec(sc.probe_origin)
     << ",\"probe_axis\":" << json_vec(axis) << ",\"faded_sectors\":[";
  for (size_t k = 0; k < sc.faded.size(); ++k)
    ph << (k ? "," : "") << "{\"name\":\"" << sc.faded[k].name << "\",\"axis\":" << json_vec(sc.faded[k].axis)
       << ",\"half_angle_deg\":" << sc.faded[k].half_angle_deg << ",\"edge_deg\":" << sc.faded[k].edge_deg << "}";
  ph << "],\"calcifications\":[";
  for (size_t k = 0; k < sc.calcifications.size(); ++k)
    ph << (k ? "," : "") << "{\"center\":" << json_vec(sc.calcifications[k].center)
       << ",\"radius_mm\":" << sc.calcifications[k].radius_mm << "}";
  ph << "]}";
  session.extra["phantom"] = ph.str();
  return session;
}

// ---------------------------------------------------------------------------

Phantom make_phantom(const PhantomOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options(o);
  Phantom ph;
  ph.options = o;
  ph.shape = phantom_shape(o.seed, o.center);
  ph.scene = phantom_scene(ph.shape, o);
  ph.volume = make_trus_volume(ph.shape, ph.scene, o);
  ph.truth = shape_mesh(ph.shape.star(), o.mesh_resolution);
  ph.label = voxelize(ph.truth, ph.scene.grid);
  ph.session = phantom_demo_session(ph.shape, ph.scene, ph.truth, &ph.volume, o.demo_planes);
  ph.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ph;
}

}  // namespace trusmesh
