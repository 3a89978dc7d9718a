// core/study/rbf_surface.cpp — RBF interpolation through closed contours (the
// implicit-surface baseline; see rbf_surface.h).
#include "core/study/rbf_surface.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace trusmesh {
namespace {

struct Sample {
  Eigen::Vector3d p;  // on the contour
  Eigen::Vector3d n;  // outward in-plane unit normal
};

/// Unit normal of the best-fit plane of a point list (smallest principal axis).
Eigen::Vector3d fitted_normal(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  return es.eigenvectors().col(0).normalized();
}

/// Contour points with outward in-plane normals: the tangent (central
/// difference) crossed with the plane normal, after orienting the plane
/// normal so that the loop runs counter-clockwise about it.
std::vector<Sample> contour_samples(const Contour& c, size_t index) {
  const auto& P = c.points;
  const size_t m = P.size();
  const std::string who = "fit_rbf: contour " + std::to_string(index + 1) + " (id " + std::to_string(c.id) + ")";
  if (!c.closed) throw std::invalid_argument(who + " is open: the RBF baseline needs closed contours");
  if (m < 3) throw std::invalid_argument(who + " has fewer than 3 points");
  Eigen::Vector3d n = c.plane ? c.plane->normal : fitted_normal(P);
  if (!(n.norm() > 0) || !n.allFinite()) throw std::invalid_argument(who + ": plane normal is zero");
  n.normalize();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : P) centre += p;
  centre /= static_cast<double>(m);
  Eigen::Vector3d area = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < m; ++i) area += (P[i] - centre).cross(P[(i + 1) % m] - centre);
  const double a = area.dot(n);
  if (!(std::abs(a) > 1e-12)) throw std::invalid_argument(who + " encloses no area in its plane");
  if (a < 0) n = -n;
  std::vector<Sample> out;
  out.reserve(m);
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector3d t = P[(i + 1) % m] - P[(i + m - 1) % m];
    Eigen::Vector3d o = t.cross(n);
    o -= o.dot(n) * n;
    if (!(o.norm() > 1e-12)) continue;  // repeated points: no tangent
    out.push_back({P[i], o.normalized()});
  }
  return out;
}

/// Greedy thinning: keeps a sample if no kept one lies within r (hash grid).
std::vector<size_t> thin(const std::vector<Sample>& s, double r) {
  std::vector<size_t> kept;
  if (r <= 0) {
    kept.resize(s.size());
    for (size_t i = 0; i < s.size(); ++i) kept[i] = i;
    return kept;
  }
  auto key = [r](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x() / r)) + dx;
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y() / r)) + dy;
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z() / r)) + dz;
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::unordered_multimap<std::int64_t, size_t> grid;
  const double r2 = r * r;
  for (size_t i = 0; i < s.size(); ++i) {
    bool free = true;
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          auto range = grid.equal_range(key(s[i].p, dx, dy, dz));
          for (auto it = range.first; it != range.second; ++it)
            if ((s[it->second].p - s[i].p).squaredNorm() < r2) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    kept.push_back(i);
    grid.emplace(key(s[i].p, 0, 0, 0), i);
  }
  return kept;
}

inline double phi(RbfKernel k, double r) {
  switch (k) {
    case RbfKernel::Biharmonic: return r;
    case RbfKernel::Triharmonic: return r * r * r;
    case RbfKernel::ThinPlate: return r > 0 ? r * r * std::log(r) : 0.0;
  }
  return 0;
}

}  // namespace

const char* rbf_kernel_name(RbfKernel k) {
  switch (k) {
    case RbfKernel::Biharmonic: return "biharmonic";
    case RbfKernel::Triharmonic: return "triharmonic";
    case RbfKernel::ThinPlate: return "thin-plate";
  }
  return "?";
}

RbfField fit_rbf(const std::vector<Contour>& contours, const RbfOptions& o) {
  if (!(o.offset_mm > 0) || !std::isfinite(o.offset_mm)) throw std::invalid_argument("fit_rbf: offset_mm must be > 0");
  if (o.max_centres < 12) throw std::invalid_argument("fit_rbf: max_centres must be >= 12");
  if (!(o.min_separation_mm >= 0)) throw std::invalid_argument("fit_rbf: min_separation_mm must be >= 0");
  if (!(o.smoothing >= 0)) throw std::invalid_argument("fit_rbf: smoothing must be >= 0");
  if (contours.size() < 2) throw std::invalid_argument("fit_rbf: at least 2 contours are needed");

  std::vector<Sample> samples;
  RbfField f;
  f.kernel_ = o.kernel;
  f.box_.setEmpty();
  for (size_t i = 0; i < contours.size(); ++i) {
    for (const auto& p : contours[i].points) {
      if (!p.allFinite()) throw std::invalid_argument("fit_rbf: contour " + std::to_string(i + 1) + " has a non-finite point");
      f.box_.extend(p);
    }
    const std::vector<Sample> s = contour_samples(contours[i], i);
    samples.insert(samples.end(), s.begin(), s.end());
  }

  // Thin to at most max_centres / 3 contour points: bisection on the spacing.
  const size_t budget = static_cast<size_t>(o.max_centres / 3);
  double r = o.min_separation_mm;
  std::vector<size_t> kept = thin(samples, r);
  if (kept.size() > budget) {
    double lo = r, hi = std::max(r, 1e-3) * 2;
    while (thin(samples, hi).size() > budget) hi *= 2;
    for (int it = 0; it < 30 && hi - lo > 1e-3 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (thin(samples, mid).size() > budget ? lo : hi) = mid;
    }
    r = hi;
    kept = thin(samples, r);
  }
  f.separation_ = r;
  f.on_contour_ = static_cast<int>(kept.size());

  // Centres and values: p (0), p - d n (-d), p + d n (+d).
  const Eigen::Index nk = static_cast<Eigen::Index>(kept.size());
  const Eigen::Index n = 3 * nk;
  std::vector<Eigen::Vector3d> C(static_cast<size_t>(n));
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 4);
  const double d = o.offset_mm;
  for (Eigen::Index i = 0; i < nk; ++i) {
    const Sample& s = samples[kept[static_cast<size_t>(i)]];
    C[static_cast<size_t>(i)] = s.p;
    C[static_cast<size_t>(nk + i)] = s.p - d * s.n;
    C[static_cast<size_t>(2 * nk + i)] = s.p + d * s.n;
    rhs(nk + i) = -d;
    rhs(2 * nk + i) = d;
  }
  // Normalised coordinates for conditioning.
  f.shift_ = f.box_.center();
  f.scale_ = std::max(0.5 * f.box_.diagonal().norm(), 1e-9);
  f.cx_.resize(n);
  f.cy_.resize(n);
  f.cz_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (C[static_cast<size_t>(i)] - f.shift_) / f.scale_;
    f.cx_(i) = q.x();
    f.cy_(i) = q.y();
    f.cz_(i) = q.z();
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 4, n + 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) {
      const double rr = std::sqrt((f.cx_(i) - f.cx_(j)) * (f.cx_(i) - f.cx_(j)) + (f.cy_(i) - f.cy_(j)) * (f.cy_(i) - f.cy_(j)) +
                                  (f.cz_(i) - f.cz_(j)) * (f.cz_(i) - f.cz_(j)));
      A(i, j) = A(j, i) = phi(o.kernel, rr);
    }
    A(i, i) = o.smoothing;
    A(i, n) = A(n, i) = 1;
    A(i, n + 1) = A(n + 1, i) = f.cx_(i);
    A(i, n + 2) = A(n + 2, i) = f.cy_(i);
    A(i, n + 3) = A(n + 3, i) = f.cz_(i);
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  const Eigen::VectorXd x = lu.solve(rhs);
  if (!x.allFinite()) throw std::invalid_argument("fit_rbf: the interpolation system is singular");
  const double residual = (A * x - rhs).cwiseAbs().maxCoeff();
  if (!(residual < 1e-3 * d + 1e-6)) throw std::invalid_argument("fit_rbf: the interpolation system is singular (residual " + std::to_string(residual) + ")");
  f.weights_ = x.head(n).array();
  f.poly_ = x.tail(4);
  return f;
}

double RbfField::operator()(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = (p - shift_) / scale_;
  const auto r2 = (cx_ - q.x()).square() + (cy_ - q.y()).square() + (cz_ - q.z()).square();
  double s = 0;
  switch (kernel_) {
    case RbfKernel::Biharmonic: s = (weights_ * r2.sqrt()).sum(); break;
    case RbfKernel::Triharmonic: s = (weights_ * r2.sqrt().cube()).sum(); break;
    case RbfKernel::ThinPlate: s = 0.5 * (weights_ * r2 * (r2 + 1e-300).log()).sum(); break;
  }
  return s + poly_(0) + poly_(1) * q.x() + poly_(2) * q.y() + poly_(3) * q.z();
}

SampledField sample_rbf_on_grid(const RbfField& field, const RbfOptions& o) {
  if (!(o.grid_mm > 0) || !std::isfinite(o.grid_mm)) throw std::invalid_argument("sample_rbf_on_grid: grid_mm must be > 0");
  if (!(o.margin_fraction >= 0)) throw std::invalid_argument("sample_rbf_on_grid: margin_fraction must be >= 0");
  const int k = std::max(1, o.coarse_factor);
  const double h = o.grid_mm;
  const Eigen::AlignedBox3d& box = field.contour_box();
  const Eigen::Vector3d ext = box.sizes();
  const Eigen::Vector3d lo = box.min() - o.margin_fraction * ext - Eigen::Vector3d::Constant(2 * h);
  const Eigen::Vector3d hi = box.max() + o.margin_fraction * ext + Eigen::Vector3d::Constant(2 * h);

  SampledField out;
  VoxelGrid& g = out.grid;
  g.origin = lo;
  g.spacing = Eigen::Vector3d::Constant(h);
  std::array<int, 3> coarse{};  // coarse points per axis
  for (int a = 0; a < 3; ++a) {
    const int cells = std::max(1, static_cast<int>(std::ceil((hi(a) - lo(a)) / (h * k))));
    coarse[static_cast<size_t>(a)] = cells + 1;
    g.size[static_cast<size_t>(a)] = cells * k + 1;
  }
  if (static_cast<double>(g.size[0]) * g.size[1] * g.size[2] > 2e8)
    throw std::invalid_argument("sample_rbf_on_grid: grid too large for grid_mm " + std::to_string(h));
  const int nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const int cx = coarse[0], cy = coarse[1], cz = coarse[2];

  // Coarse values.
  std::vector<double> cv(static_cast<size_t>(cx) * cy * cz);
  auto cidx = [&](int i, int j, int l) { return (static_cast<size_t>(l) * cy + j) * cx + i; };
  for (int l = 0; l < cz; ++l)
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i) cv[cidx(i, j, l)] = field(g.world(i * k, j * k, l * k));
  out.evaluated = static_cast<long>(cv.size());

  // Coarse cells with a sign change, dilated by one cell.
  const int ncx = cx - 1, ncy = cy - 1, ncz = cz - 1;
  auto cell = [&](int i, int j, int l) { return (static_cast<size_t>(l) * ncy + j) * ncx + i; };
  std::vector<std::uint8_t> change(static_cast<size_t>(ncx) * ncy * ncz, 0), active(change.size(), 0);
  for (int l = 0; l < ncz; ++l)
    for (int j = 0; j < ncy; ++j)
      for (int i = 0; i < ncx; ++i) {
        bool neg = false, pos = false;
        for (int c = 0; c < 8; ++c) {
          const double v = cv[cidx(i + (c & 1), j + ((c >> 1) & 1), l + ((c >> 2) & 1))];
          (v < 0 ? neg : pos) = true;
        }
        change[cell(i, j, l)] = neg && pos;
      }
  for (int l = 0; l < ncz; ++l)
    for (int j = 0; j < ncy; ++j)
      for (int i = 0; i < ncx; ++i) {
        if (!change[cell(i, j, l)]) continue;
        for (int dl = -1; dl <= 1; ++dl)
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int a = i + di, b = j + dj, c = l + dl;
              if (a >= 0 && b >= 0 && c >= 0 && a < ncx && b < ncy && c < ncz) active[cell(a, b, c)] = 1;
            }
      }

  // Fine values: trilinear from the coarse grid, exact in active cells.
  out.values.assign(static_cast<size_t>(g.count()), 0.0f);
  std::vector<std::uint8_t> done(static_cast<size_t>(g.count()), 0);
  for (int z = 0; z < nz; ++z) {
    const int l = std::min(z / k, ncz - 1);
    const double tz = static_cast<double>(z - l * k) / k;
    for (int y = 0; y < ny; ++y) {
      const int j = std::min(y / k, ncy - 1);
      const double ty = static_cast<double>(y - j * k) / k;
      for (int x = 0; x < nx; ++x) {
        const int i = std::min(x / k, ncx - 1);
        const double tx = static_cast<double>(x - i * k) / k;
        double v = 0;
        for (int c = 0; c < 8; ++c) {
          const double w = ((c & 1) ? tx : 1 - tx) * (((c >> 1) & 1) ? ty : 1 - ty) * (((c >> 2) & 1) ? tz : 1 - tz);
          if (w != 0) v += w * cv[cidx(i + (c & 1), j + ((c >> 1) & 1), l + ((c >> 2) & 1))];
        }
        out.values[static_cast<size_t>(g.index(x, y, z))] = static_cast<float>(v);
      }
    }
  }
  for (int l = 0; l < ncz; ++l)
    for (int j = 0; j < ncy; ++j)
      for (int i = 0; i < ncx; ++i) {
        if (!active[cell(i, j, l)]) continue;
        for (int z = l * k; z <= (l + 1) * k; ++z)
          for (int y = j * k; y <= (j + 1) * k; ++y)
            for (int x = i * k; x <= (i + 1) * k; ++x) {
              const size_t id = static_cast<size_t>(g.index(x, y, z));
              if (done[id]) continue;
              done[id] = 1;
              out.values[id] = static_cast<float>(field(g.world(x, y, z)));
              ++out.evaluated;
            }
      }

  // Closed level set: the border is outside; no exact zeros.
  const float eps = static_cast<float>(1e-6 * h);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        float& v = out.values[static_cast<size_t>(g.index(x, y, z))];
        if (x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1) v = std::max(v, static_cast<float>(h));
        if (std::abs(v) < eps) v = eps;
      }
  return out;
}

}  // namespace trusmesh
