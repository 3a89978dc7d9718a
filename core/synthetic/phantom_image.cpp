// core/synthetic/phantom_image.cpp — the phantom's TRUS-like volume
// (core/synthetic/phantom_image.h).
//
// Image model, per voxel at world p, probe-frame q = (u, v, w) (u lateral,
// v posterior, w along the probe axis; the beam runs from (0, 0, w) to q):
//   amplitude A = (T + capsule + calcification + near field) * S * att * shadow
//   T        echogenicity: gland interior (dark, textured, darker transition
//            zone, urethra) blended over ~0.7 mm into periprostatic tissue
//            (bright, lobular texture); the bladder anechoic with a bright wall;
//            in a faded sector the tissue next to the gland takes the gland's
//            level and the capsule echo is off (the boundary is invisible);
//            with tangential_fade > 0 also where the beam grazes the boundary
//            (PhantomScene::boundary_fade: the weight of both)
//   capsule  capsule_echo |cos(beam, normal)|^power, Gaussian across the surface
//   S        speckle: |complex Gaussian| after a Gaussian point-spread function
//            (axial/lateral/elevation widths), normalised to mean 1
//   att      10^(-attenuation * depth / 20)
//   shadow   the transmission through the calcifications along the beam
// displayed by power-law compression: 255 * (A / display_white)^display_gamma,
// clamped. core/synthetic/phantom_visibility.h says where this leaves the boundary
// visible, from the same weights.
// Every random number is a hash of (seed, stream, index) and every voxel is
// computed from its own inputs, so the result does not depend on the number
// of threads (core/parallel.h).
#include "core/synthetic/phantom_image.h"

#include "core/parallel.h"
#include "core/synthetic/phantom_detail.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace trusmesh {

using phantom_detail::kDeg;
using phantom_detail::shadow_transmission_at;
using phantom_detail::smoothstep;
using phantom_detail::sq;

namespace {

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
    for (int f = 0; f < 6; ++f)
      for (int b = 0; b < m_; ++b)
        for (int a = 0; a < m_; ++a) {
          const Eigen::Vector3d d = direction(f, -1.0 - h_ + a * h_, -1.0 - h_ + b * h_).normalized();
          const double r = shape.radius(d);
          const size_t at = (static_cast<size_t>(f) * m_ + b) * m_ + a;
          r_[at] = static_cast<float>(r);
          nrm_[at] = phantom_detail::shape_normal(shape, d, r).cast<float>();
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

}  // namespace

Volume make_trus_volume(const PhantomShape& shape, const PhantomOptions& o) {
  return make_trus_volume(shape, phantom_scene(shape, o), o);
}

Volume make_trus_volume(const PhantomShape& shape, const PhantomScene& sc, const PhantomOptions& o) {
  check_phantom_options(o);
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
  parallel_for(static_cast<size_t>(nz), T, [&](size_t kz) {  // one k slice per job
    const size_t slice = static_cast<size_t>(nx) * static_cast<size_t>(ny);
    for (size_t idx = kz * slice; idx < (kz + 1) * slice; ++idx) {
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
    parallel_for(static_cast<size_t>(nz), T, [&](size_t kz) {  // one k slice per job
      const int k = static_cast<int>(kz);
      std::vector<float> row(static_cast<size_t>(nx + 2 * M));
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
  parallel_for(static_cast<size_t>(nz), T, [&](size_t kz) {  // one k slice per job
    const int k = static_cast<int>(kz);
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

  parallel_for(static_cast<size_t>(nz), T, [&](size_t kz) {  // one k slice per job
    const int k = static_cast<int>(kz);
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
        const Eigen::Vector3d beam = R * Eigen::Vector3d(q.x() / r, q.y() / r, 0.0);
        // periprostatic tissue, faded next to the gland in the faded sectors
        // (and where the beam grazes the boundary, if tangential_fade > 0)
        double t_out = 0, f = 0;
        if (sd > -1.5) {
          t_out = o.tissue_echo * std::exp(o.tissue_texture * 1.6 * tex_out(x));
          if (sd < 14.0) {
            f = sc.boundary_fade(C, p, std::abs(beam.dot(n)));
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

}  // namespace trusmesh
