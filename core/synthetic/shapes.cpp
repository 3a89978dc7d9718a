// core/synthetic/shapes.cpp — analytic truth shapes, their meshes and the seed's three
// contour sampling schemes (the plane cuts: core/geometry/mesh_slicer.cpp).
#include "core/synthetic/shapes.h"

#include "vspring/template.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace trusmesh {

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------
// Polylines

/// Cumulative arc length of a closed loop: cum[i] is the length from point 0
/// to point i, cum[n] the whole loop (segment n-1 closes it).
struct LoopParam {
  const vspring::Points& P;
  std::vector<double> cum;
  explicit LoopParam(const vspring::Points& points) : P(points), cum(static_cast<size_t>(points.rows()) + 1, 0.0) {
    const Eigen::Index n = P.rows();
    for (Eigen::Index i = 0; i < n; ++i)
      cum[static_cast<size_t>(i) + 1] = cum[static_cast<size_t>(i)] + (P.row((i + 1) % n) - P.row(i)).norm();
  }
  double length() const { return cum.back(); }
  /// The point at arc length s (taken modulo the loop length).
  Eigen::RowVector3d at(double s) const {
    const double L = length();
    const Eigen::Index n = P.rows();
    s = std::fmod(s, L);
    if (s < 0) s += L;
    // segment i with cum[i] <= s < cum[i+1]
    auto it = std::upper_bound(cum.begin(), cum.end(), s);
    Eigen::Index i = static_cast<Eigen::Index>(it - cum.begin()) - 1;
    i = std::clamp<Eigen::Index>(i, 0, n - 1);
    const double seg = cum[static_cast<size_t>(i) + 1] - cum[static_cast<size_t>(i)];
    const double t = seg > 0 ? (s - cum[static_cast<size_t>(i)]) / seg : 0.0;
    return (1.0 - t) * P.row(i) + t * P.row((i + 1) % n);
  }
};

/// The whole loop resampled to round(L / spacing) (at least 3) evenly spaced
/// points starting at its first point.
vspring::Points resample_loop(const vspring::Points& loop, double spacing) {
  LoopParam lp(loop);
  const double L = lp.length();
  const long m = std::max(3L, std::lround(L / spacing));
  vspring::Points out(m, 3);
  for (long k = 0; k < m; ++k) out.row(k) = lp.at(L * static_cast<double>(k) / static_cast<double>(m));
  return out;
}

/// The arc of the loop from arc length s0 over a length `len`, sampled at
/// round(len / spacing) (at least 1) even steps, both end points included.
vspring::Points sample_arc(const LoopParam& lp, double s0, double len, double spacing) {
  const long m = std::max(1L, std::lround(len / spacing));
  vspring::Points out(m + 1, 3);
  for (long k = 0; k <= m; ++k) out.row(k) = lp.at(s0 + len * static_cast<double>(k) / static_cast<double>(m));
  return out;
}

// ---------------------------------------------------------------------------
// Random draws

Eigen::Vector3d random_unit_vector(std::mt19937& rng) {
  std::uniform_real_distribution<double> uz(-1.0, 1.0), uphi(0.0, 2.0 * kPi);
  const double z = uz(rng), phi = uphi(rng);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

/// Extent of the mesh vertices along the unit direction n: (min, max) of v.n.
std::pair<double, double> extent_along(const vspring::Points& V, const Eigen::Vector3d& n) {
  const Eigen::VectorXd t = V * n;
  return {t.minCoeff(), t.maxCoeff()};
}

/// Plane with unit normal n at signed offset `level` (world: x.n = level), its
/// origin the projection of `centroid`.
Plane make_plane(const Eigen::Vector3d& centroid, const Eigen::Vector3d& n, double level) {
  Plane p;
  p.normal = n.normalized();
  p.origin = centroid + (level - centroid.dot(p.normal)) * p.normal;
  return p;
}

/// One or two disjoint arcs of a loop (scheme 3): each of length uniform in
/// [fmin, fmax] of the loop length, at a random start; two arcs leave gaps of
/// at least 5 % of the loop between them (redrawn until they fit).
std::vector<vspring::Points> draw_arcs(const vspring::Points& loop, int arcs, std::mt19937& rng, double fmin,
                                       double fmax, double spacing) {
  LoopParam lp(loop);
  const double L = lp.length();
  std::uniform_real_distribution<double> ufrac(fmin, fmax), ustart(0.0, L);
  std::vector<vspring::Points> out;
  const double gap = 0.05 * L;
  if (arcs == 2 && 2.0 * fmin * L + 2.0 * gap > L) arcs = 1;  // cannot fit two
  if (arcs == 1) {
    const double len = ufrac(rng) * L;
    const double s0 = ustart(rng);
    out.push_back(sample_arc(lp, s0, len, spacing));
    return out;
  }
  double l1 = 0, l2 = 0;
  for (int attempt = 0;; ++attempt) {
    l1 = ufrac(rng) * L;
    l2 = ufrac(rng) * L;
    if (l1 + l2 + 2.0 * gap <= L) break;
    if (attempt > 200) {  // unreachable for sane fractions; shrink the second arc
      l2 = std::max(fmin * L, L - l1 - 2.0 * gap);
      break;
    }
  }
  const double free_len = L - l1 - l2;
  const double s1 = ustart(rng);
  std::uniform_real_distribution<double> ugap(gap, std::max(gap, free_len - gap));
  const double s2 = s1 + l1 + ugap(rng);
  out.push_back(sample_arc(lp, s1, l1, spacing));
  out.push_back(sample_arc(lp, s2, l2, spacing));
  return out;
}

Contour to_contour(int id, bool closed, const Plane& plane, const vspring::Points& P) {
  Contour c;
  c.id = id;
  c.closed = closed;
  c.plane = plane;
  c.points.reserve(static_cast<size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    Eigen::Vector3d p = P.row(i).transpose();
    p -= (p - plane.origin).dot(plane.normal) * plane.normal;  // exactly on the plane (rounding only)
    c.points.push_back(p);
  }
  return c;
}

void add_noise(Contour& c, double sigma, std::mt19937& rng) {
  if (sigma <= 0) return;
  std::normal_distribution<double> g(0.0, sigma);
  const Eigen::Vector3d n = c.plane->normal;
  for (Eigen::Vector3d& p : c.points) {
    Eigen::Vector3d e(g(rng), g(rng), g(rng));
    e -= e.dot(n) * n;
    p += e;
  }
}

/// Hand-like noise (core/synthetic/shapes.h): offset along the in-plane normal,
/// a per-contour constant plus a smooth Gaussian process along the arc.
void add_hand_noise(Contour& c, double sigma, double corr_mm, std::mt19937& rng) {
  if (sigma <= 0 || c.points.size() < 2) return;
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * 3.14159265358979323846);
  const double s_const = sigma / std::sqrt(2.0), s_smooth = sigma / std::sqrt(2.0);
  const double offset = s_const * g(rng);
  constexpr int kFeatures = 32;
  double omega[kFeatures], phi[kFeatures];
  for (int k = 0; k < kFeatures; ++k) {
    omega[k] = g(rng) / corr_mm;  // spectral density of exp(-ds^2 / 2 l^2)
    phi[k] = phase(rng);
  }
  const Eigen::Vector3d pn = c.plane->normal;
  const size_t n = c.points.size();
  const std::vector<Eigen::Vector3d> P = c.points;
  double s = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) s += (P[i] - P[i - 1]).norm();
    const size_t a = i == 0 ? (c.closed ? n - 1 : 0) : i - 1, b = i + 1 == n ? (c.closed ? 0 : n - 1) : i + 1;
    Eigen::Vector3d t = P[b] - P[a];
    Eigen::Vector3d nin = pn.cross(t);
    if (nin.norm() < 1e-12) continue;
    nin.normalize();
    double smooth = 0;
    for (int k = 0; k < kFeatures; ++k) smooth += std::cos(omega[k] * s + phi[k]);
    smooth *= std::sqrt(2.0 / kFeatures);
    c.points[i] = P[i] + (offset + s_smooth * smooth) * nin;
  }
}

std::mt19937 stream(unsigned seed, unsigned which) {
  std::seed_seq seq{seed, which, 0x7275u};
  return std::mt19937(seq);
}

}  // namespace

// ---------------------------------------------------------------------------
// Shapes

Eigen::Vector3d StarShape::boundary_point(const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d d = direction.normalized();
  return center + radius(d) * d;
}

double StarShape::radial_distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d v = p - center;
  const double L = v.norm();
  if (L == 0) return -radius(Eigen::Vector3d::UnitX());
  return L - radius(v / L);
}

StarShape ellipsoid_shape(const Eigen::Vector3d& center, const Eigen::Vector3d& semi_axes,
                          const Eigen::Matrix3d& rotation) {
  if (!(semi_axes.minCoeff() > 0)) throw std::invalid_argument("ellipsoid_shape: semi-axes must be > 0");
  StarShape s;
  s.center = center;
  const Eigen::Matrix3d R = rotation;
  const Eigen::Vector3d inv2 = semi_axes.cwiseInverse().cwiseAbs2();
  s.radius = [R, inv2](const Eigen::Vector3d& d) {
    const Eigen::Vector3d l = R.transpose() * d;
    return 1.0 / std::sqrt(l.cwiseAbs2().dot(inv2));
  };
  return s;
}

StarShape prostate_like_shape(const Eigen::Vector3d& center) {
  // Local frame: x left, y posterior, z superior (LPS), about `center`.
  // Implicit body F(u) = 1 on the boundary, F increasing along every ray
  // from the origin (so the radius is a unique root):
  //   zeta = z / c, s(zeta) = 1 + kTaper tanh(zeta)   (narrower towards the apex, z < 0)
  //   Fe = (x / (a s))^2 + (y / (b s))^2 + zeta^2      (tapered ellipsoid)
  //   Fp = (max(0, y) / h)^2                           (posterior half-space y < h)
  //   F  = (Fe^p + Fp^p)^(1/p)                          (smooth intersection: flat posterior face)
  // t / s(t k) is increasing in t for kTaper < 1 / 0.45, so F is monotone
  // along rays. The radius is then scaled by a left-right asymmetry
  // (1 + kAsym dx) and a median-lobe bump at the base,
  // 1 + kLobe exp(-(1 - d.m) / w^2), both smooth functions of the direction.
  constexpr double a = 22.0, b = 19.5, c = 14.0, h = 15.5;
  constexpr double kTaper = 0.15, kAsym = 0.04, kLobe = 0.10, kLobeW2 = 0.08;
  constexpr int p = 6;
  const Eigen::Vector3d m = Eigen::Vector3d(0.0, 0.25, 1.0).normalized();  // base, slightly posterior
  auto F = [=](const Eigen::Vector3d& u) {
    const double zeta = u.z() / c;
    const double s = 1.0 + kTaper * std::tanh(zeta);
    const double fe = (u.x() * u.x()) / (a * a * s * s) + (u.y() * u.y()) / (b * b * s * s) + zeta * zeta;
    const double yp = std::max(0.0, u.y()) / h;
    const double fp = yp * yp;
    if (fp == 0) return fe;
    // (fe^p + fp^p)^(1/p), scaled to avoid overflow
    const double mx = std::max(fe, fp);
    return mx * std::pow(std::pow(fe / mx, p) + std::pow(fp / mx, p), 1.0 / p);
  };
  StarShape shape;
  shape.center = center;
  shape.radius = [=](const Eigen::Vector3d& dir) {
    const Eigen::Vector3d d = dir.normalized();
    double lo = 0.0, hi = 2.0 * a;
    while (F(hi * d) < 1.0) hi *= 2.0;
    for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
      const double mid = 0.5 * (lo + hi);
      (F(mid * d) < 1.0 ? lo : hi) = mid;
    }
    const double r = 0.5 * (lo + hi);
    return r * (1.0 + kAsym * d.x()) * (1.0 + kLobe * std::exp(-(1.0 - d.dot(m)) / kLobeW2));
  };
  return shape;
}

vspring::TriMesh shape_mesh(const StarShape& shape, int n) {
  if (!shape.radius) throw std::invalid_argument("shape_mesh: shape has no radius function");
  vspring::QuadMesh q = vspring::quad_sphere(n);
  for (Eigen::Index i = 0; i < q.V.rows(); ++i) {
    const Eigen::Vector3d d = q.V.row(i).transpose().normalized();
    const double r = shape.radius(d);
    if (!(r > 0) || !std::isfinite(r)) throw std::invalid_argument("shape_mesh: radius must be finite and > 0");
    q.V.row(i) = (shape.center + r * d).transpose();
  }
  return vspring::triangulate(q);
}

// ---------------------------------------------------------------------------
// Sampling

std::vector<Contour> sample_contours(const vspring::TriMesh& truth, const SampleOptions& o) {
  if (o.count < 1) throw std::invalid_argument("sample_contours: count must be >= 1");
  if (!(o.spacing_mm > 0)) throw std::invalid_argument("sample_contours: spacing_mm must be > 0");
  if (!(o.noise_mm >= 0)) throw std::invalid_argument("sample_contours: noise_mm must be >= 0");
  if (!(o.noise_corr_mm > 0)) throw std::invalid_argument("sample_contours: noise_corr_mm must be > 0");
  if (!(o.min_arc_fraction > 0 && o.min_arc_fraction <= o.max_arc_fraction && o.max_arc_fraction < 1))
    throw std::invalid_argument("sample_contours: arc fractions must satisfy 0 < min <= max < 1");
  if (truth.V.rows() < 4 || truth.F.rows() < 4) throw std::invalid_argument("sample_contours: empty truth mesh");

  const MeshSlicer slicer(truth);
  const Eigen::Vector3d centroid = truth.V.colwise().mean().transpose();
  std::mt19937 plane_rng = stream(o.seed, 1), arc_rng = stream(o.seed, 2), noise_rng = stream(o.seed, 3);
  const double min_loop = 4.0 * o.spacing_mm;

  // Planes and their loops.
  std::vector<Plane> planes;
  std::vector<vspring::Points> loops;
  if (o.scheme == Scheme::ParallelFull) {
    const Eigen::Vector3d nx = Eigen::Vector3d::UnitX();
    const auto [lo, hi] = extent_along(truth.V, nx);
    for (int i = 0; i < o.count; ++i) {
      const double f = o.count == 1 ? 0.5 : 0.15 + 0.70 * static_cast<double>(i) / static_cast<double>(o.count - 1);
      planes.push_back(make_plane(centroid, nx, lo + f * (hi - lo)));
      loops.push_back(slicer.loop(planes.back()));
    }
  } else {
    std::uniform_real_distribution<double> uoff(-0.35, 0.35);
    for (int i = 0; i < o.count; ++i) {
      for (int attempt = 0;; ++attempt) {
        if (attempt > 1000) throw std::runtime_error("sample_contours: no plane cuts the truth mesh in a loop");
        const Eigen::Vector3d n = random_unit_vector(plane_rng);
        const double off = uoff(plane_rng);
        const auto [lo, hi] = extent_along(truth.V, n);
        const Plane pl = make_plane(centroid, n, 0.5 * (lo + hi) + off * (hi - lo));
        vspring::Points loop = slicer.loop(pl);
        if (loop.rows() < 3 || LoopParam(loop).length() < min_loop) continue;
        planes.push_back(pl);
        loops.push_back(std::move(loop));
        break;
      }
    }
  }

  std::vector<Contour> out;
  int id = 1;
  std::bernoulli_distribution two(0.5);
  for (size_t i = 0; i < planes.size(); ++i) {
    if (loops[i].rows() < 3) continue;  // scheme 1 plane missing the mesh (not for a sane truth)
    if (o.scheme == Scheme::ObliquePartial) {
      const int arcs = two(arc_rng) ? 2 : 1;
      for (const vspring::Points& arc :
           draw_arcs(loops[i], arcs, arc_rng, o.min_arc_fraction, o.max_arc_fraction, o.spacing_mm))
        out.push_back(to_contour(id++, false, planes[i], arc));
    } else {
      out.push_back(to_contour(id++, true, planes[i], resample_loop(loops[i], o.spacing_mm)));
    }
  }
  for (Contour& c : out) {
    if (o.noise_kind == NoiseKind::Hand) add_hand_noise(c, o.noise_mm, o.noise_corr_mm, noise_rng);
    else add_noise(c, o.noise_mm, noise_rng);
  }
  return out;
}

namespace {
const Eigen::Vector3d kDemoCenter(10.0, -20.0, 35.0);
}

vspring::TriMesh demo_truth_mesh(int n) { return shape_mesh(prostate_like_shape(kDemoCenter), n); }

Session demo_session(unsigned seed) {
  const Eigen::Vector3d center = kDemoCenter;
  const vspring::TriMesh truth = demo_truth_mesh(48);
  const MeshSlicer slicer(truth);
  const Eigen::Vector3d centroid = truth.V.colwise().mean().transpose();
  std::mt19937 rng = stream(seed, 11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr double deg = kPi / 180.0;

  auto at_fraction = [&](const Eigen::Vector3d& normal, double fraction) {
    const Eigen::Vector3d n = normal.normalized();
    const auto [lo, hi] = extent_along(truth.V, n);
    return make_plane(centroid, n, 0.5 * (lo + hi) + fraction * (hi - lo));
  };
  std::vector<Plane> planes;
  // 4 near-transverse planes (normal about z, tilted up to 10 degrees).
  for (double f : {-0.27, -0.09, 0.09, 0.27}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0.0).normalized();
    const double tilt = 10.0 * deg * std::abs(u(rng));
    planes.push_back(at_fraction(Eigen::AngleAxisd(tilt, axis) * Eigen::Vector3d::UnitZ(), f + 0.02 * u(rng)));
  }
  // 3 near-sagittal planes fanned about a cranio-caudal axis 30 mm posterior
  // to the centre (where a TRUS probe would be), at about -20, 0, +20 degrees.
  const Eigen::Vector3d probe_axis_point = center + Eigen::Vector3d(0.0, 30.0, 0.0);
  for (double a : {-20.0, 0.0, 20.0}) {
    const double th = (a + 4.0 * u(rng)) * deg;
    const Eigen::Vector3d n(std::cos(th), std::sin(th), 0.0);
    planes.push_back(make_plane(centroid, n, probe_axis_point.dot(n)));
  }
  // 2 random oblique planes.
  for (int k = 0; k < 2; ++k) planes.push_back(at_fraction(random_unit_vector(rng), 0.2 * u(rng)));

  // Which six planes get two arcs.
  std::vector<int> arcs = {2, 2, 2, 2, 2, 2, 1, 1, 1};
  std::shuffle(arcs.begin(), arcs.end(), rng);

  Session session;
  int id = 1;
  for (size_t i = 0; i < planes.size(); ++i) {
    const vspring::Points loop = slicer.loop(planes[i]);
    if (loop.rows() < 3) throw std::logic_error("demo_session: a plane misses the shape");
    for (const vspring::Points& arc : draw_arcs(loop, arcs[i], rng, 0.25, 0.60, 1.0))
      session.contours.push_back(to_contour(id++, false, planes[i], arc));
  }
  return session;
}

}  // namespace trusmesh
