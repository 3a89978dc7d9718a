// core/assist/boundary_detector.cpp — the gland's boundary in a band about a prior
// (core/assist/boundary_detector.h): profiles along the prior's normals, a score
// per position (dark inside, bright capsule, brighter outside), a closed
// dynamic-programming path at two smoothing scales, the confidence's six
// factors and the confident runs. Plane mm throughout, world only at the end.
// The open-curve mode (detect_boundary_open, for snapping strokes) is the same
// with the columns' ends clamped instead of wrapped round.
#include "core/assist/boundary_detector.h"

#include "core/geometry/plane_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace trusmesh {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

double ramp(double x, double lo, double hi) {
  if (!(x > lo)) return 0.0;
  if (x >= hi) return 1.0;
  const double t = (x - lo) / (hi - lo);
  return t * t * (3 - 2 * t);
}

double signed_area(const std::vector<Eigen::Vector2d>& c) {
  double a = 0;
  for (size_t i = 0, n = c.size(); i < n; ++i) {
    const Eigen::Vector2d& p = c[i];
    const Eigen::Vector2d& q = c[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double closed_length(const std::vector<Eigen::Vector2d>& c) {
  double L = 0;
  for (size_t i = 0, n = c.size(); i < n; ++i) L += (c[(i + 1) % n] - c[i]).norm();
  return L;
}

/// Counter-clockwise copy of a closed polygon resampled at (about) `spacing` mm.
std::vector<Eigen::Vector2d> resample_closed(std::vector<Eigen::Vector2d> c, double spacing) {
  if (signed_area(c) < 0) std::reverse(c.begin(), c.end());
  const size_t n = c.size();
  const double L = closed_length(c);
  const int m = std::max(8, static_cast<int>(std::lround(L / spacing)));
  const double step = L / m;
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(m));
  size_t seg = 0;
  double seg_start = 0, seg_len = (c[1 % n] - c[0]).norm();
  for (int k = 0; k < m; ++k) {
    const double t = k * step;
    while (t > seg_start + seg_len && seg + 1 < n) {
      seg_start += seg_len;
      ++seg;
      seg_len = (c[(seg + 1) % n] - c[seg]).norm();
    }
    const double f = seg_len > 0 ? std::clamp((t - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    out.push_back(c[seg] + f * (c[(seg + 1) % n] - c[seg]));
  }
  return out;
}

/// Unit outward normals of a counter-clockwise closed polygon, from chords
/// spanning `half` points each side.
std::vector<Eigen::Vector2d> outward_normals(const std::vector<Eigen::Vector2d>& c, int half) {
  const int n = static_cast<int>(c.size());
  std::vector<Eigen::Vector2d> nn(c.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d t = c[static_cast<size_t>((i + half) % n)] - c[static_cast<size_t>(((i - half) % n + n) % n)];
    Eigen::Vector2d v(t.y(), -t.x());
    const double L = v.norm();
    nn[static_cast<size_t>(i)] = L > 0 ? Eigen::Vector2d(v / L) : Eigen::Vector2d(1, 0);
  }
  return nn;
}

double open_length(const std::vector<Eigen::Vector2d>& c) {
  double L = 0;
  for (size_t i = 1; i < c.size(); ++i) L += (c[i] - c[i - 1]).norm();
  return L;
}

/// An open polyline resampled at equal arc-length steps of (about)
/// `spacing` mm, both ends included, in its own direction.
std::vector<Eigen::Vector2d> resample_open(const std::vector<Eigen::Vector2d>& c, double spacing) {
  const size_t n = c.size();
  const double L = open_length(c);
  const int m = std::max(2, static_cast<int>(std::lround(L / spacing)));
  const double step = L / m;
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(m) + 1);
  size_t seg = 0;
  double seg_start = 0, seg_len = (c[1] - c[0]).norm();
  for (int k = 0; k < m; ++k) {
    const double t = k * step;
    while (t > seg_start + seg_len && seg + 2 < n) {
      seg_start += seg_len;
      ++seg;
      seg_len = (c[seg + 1] - c[seg]).norm();
    }
    const double f = seg_len > 0 ? std::clamp((t - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    out.push_back(c[seg] + f * (c[seg + 1] - c[seg]));
  }
  out.push_back(c[n - 1]);
  return out;
}

/// Unit normals to the right of an open polyline's direction (the side a
/// counter-clockwise closed prior has outward), from chords spanning `half`
/// points each side, clamped at the ends.
std::vector<Eigen::Vector2d> right_normals(const std::vector<Eigen::Vector2d>& c, int half) {
  const int n = static_cast<int>(c.size());
  std::vector<Eigen::Vector2d> nn(c.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d t = c[static_cast<size_t>(std::min(n - 1, i + half))] - c[static_cast<size_t>(std::max(0, i - half))];
    Eigen::Vector2d v(t.y(), -t.x());
    const double L = v.norm();
    nn[static_cast<size_t>(i)] = L > 0 ? Eigen::Vector2d(v / L) : Eigen::Vector2d(1, 0);
  }
  return nn;
}

/// Column index c of C columns: wrapped round a closed curve, clamped to an open one's ends.
int column(int c, int C, bool closed) { return closed ? ((c % C) + C) % C : std::clamp(c, 0, C - 1); }

/// Gaussian kernel of sigma (in samples), radius 3 sigma, normalised.
std::vector<double> gaussian(double sigma) {
  if (!(sigma > 0.3)) return {1.0};
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(static_cast<size_t>(2 * r + 1));
  double s = 0;
  for (int i = -r; i <= r; ++i) s += k[static_cast<size_t>(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k) v /= s;
  return k;
}

/// A C x M matrix (row = column of the band, M positions along the normal).
struct Grid2 {
  int C = 0, M = 0;
  std::vector<double> v;
  double& at(int c, int m) { return v[static_cast<size_t>(c) * M + m]; }
  double at(int c, int m) const { return v[static_cast<size_t>(c) * M + m]; }
};

/// Smooths along the normal (clamped ends) with kernel kn and across columns
/// (circular for a closed curve, clamped for an open one) with kernel kc.
Grid2 smooth(const Grid2& g, const std::vector<double>& kn, const std::vector<double>& kc, bool closed) {
  Grid2 a = g, b = g;
  const int rn = static_cast<int>(kn.size() / 2), rc = static_cast<int>(kc.size() / 2);
  for (int c = 0; c < g.C; ++c)
    for (int m = 0; m < g.M; ++m) {
      double s = 0;
      for (int k = -rn; k <= rn; ++k) s += kn[static_cast<size_t>(k + rn)] * g.at(c, std::clamp(m + k, 0, g.M - 1));
      a.at(c, m) = s;
    }
  for (int c = 0; c < g.C; ++c)
    for (int m = 0; m < g.M; ++m) {
      double s = 0;
      for (int k = -rc; k <= rc; ++k) s += kc[static_cast<size_t>(k + rc)] * a.at(column(c + k, g.C, closed), m);
      b.at(c, m) = s;
    }
  return b;
}

/// The closed path maximising sum(score) - smoothness * sum(jump^2) with
/// |jump| <= max_jump states per column, exactly (every start state of
/// column `first` tried). Returns the state per column. States with score
/// -inf are never used unless a column has nothing else.
std::vector<int> closed_dp(const Grid2& score, int first, int max_jump, double jump_penalty) {
  const int C = score.C, S = score.M;
  std::vector<int> best_path(static_cast<size_t>(C), S / 2);
  double best_total = kNegInf;
  std::vector<double> prev(static_cast<size_t>(S)), cur(static_cast<size_t>(S));
  std::vector<int> back(static_cast<size_t>(C) * S);
  auto col = [&](int k) { return (first + k) % C; };
  auto sc = [&](int k, int s) {
    const double v = score.at(col(k), s);
    return std::isfinite(v) ? v : -1e3;
  };
  for (int s0 = 0; s0 < S; ++s0) {
    std::fill(prev.begin(), prev.end(), kNegInf);
    prev[static_cast<size_t>(s0)] = sc(0, s0);
    for (int k = 1; k < C; ++k) {
      for (int s = 0; s < S; ++s) {
        double b = kNegInf;
        int arg = -1;
        for (int d = -max_jump; d <= max_jump; ++d) {
          const int t = s + d;
          if (t < 0 || t >= S || prev[static_cast<size_t>(t)] == kNegInf) continue;
          const double v = prev[static_cast<size_t>(t)] - jump_penalty * d * d;
          if (v > b) b = v, arg = t;
        }
        cur[static_cast<size_t>(s)] = arg < 0 ? kNegInf : b + sc(k, s);
        back[static_cast<size_t>(k) * S + s] = arg;
      }
      std::swap(prev, cur);
    }
    // Close: the last column must reach s0 within max_jump.
    double b = kNegInf;
    int arg = -1;
    for (int d = -max_jump; d <= max_jump; ++d) {
      const int t = s0 + d;
      if (t < 0 || t >= S || prev[static_cast<size_t>(t)] == kNegInf) continue;
      const double v = prev[static_cast<size_t>(t)] - jump_penalty * d * d;
      if (v > b) b = v, arg = t;
    }
    if (arg < 0 || !(b > best_total)) continue;
    best_total = b;
    int s = arg;
    for (int k = C - 1; k >= 1; --k) {
      best_path[static_cast<size_t>(col(k))] = s;
      s = back[static_cast<size_t>(k) * S + s];
    }
    best_path[static_cast<size_t>(col(0))] = s0;
  }
  return best_path;
}

/// The open path (first column to last, no closing) maximising the same
/// objective as closed_dp, exactly: one forward pass, the best last state.
std::vector<int> open_dp(const Grid2& score, int max_jump, double jump_penalty) {
  const int C = score.C, S = score.M;
  std::vector<double> prev(static_cast<size_t>(S)), cur(static_cast<size_t>(S));
  std::vector<int> back(static_cast<size_t>(C) * S, -1);
  auto sc = [&](int c, int s) {
    const double v = score.at(c, s);
    return std::isfinite(v) ? v : -1e3;
  };
  for (int s = 0; s < S; ++s) prev[static_cast<size_t>(s)] = sc(0, s);
  for (int c = 1; c < C; ++c) {
    for (int s = 0; s < S; ++s) {
      double b = kNegInf;
      int arg = -1;
      for (int d = -max_jump; d <= max_jump; ++d) {
        const int t = s + d;
        if (t < 0 || t >= S) continue;
        const double v = prev[static_cast<size_t>(t)] - jump_penalty * d * d;
        if (v > b) b = v, arg = t;
      }
      cur[static_cast<size_t>(s)] = b + sc(c, s);
      back[static_cast<size_t>(c) * S + s] = arg;
    }
    std::swap(prev, cur);
  }
  int s = static_cast<int>(std::max_element(prev.begin(), prev.end()) - prev.begin());
  std::vector<int> path(static_cast<size_t>(C));
  for (int c = C - 1; c >= 0; --c) {
    path[static_cast<size_t>(c)] = s;
    if (c > 0) s = back[static_cast<size_t>(c) * S + s];
  }
  return path;
}

void check_options(const BoundaryDetectorOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("boundary detector: " + what); };
  auto pos = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) bad(std::string(name) + " must be > 0");
  };
  pos(o.band_mm, "band_mm");
  pos(o.column_spacing_mm, "column_spacing_mm");
  pos(o.step_mm, "step_mm");
  pos(o.window_mm, "window_mm");
  pos(o.max_slope, "max_slope");
  pos(o.fine_scale_mm, "fine_scale_mm");
  pos(o.coarse_scale_mm, "coarse_scale_mm");
  pos(o.stability_mm, "stability_mm");
  pos(o.sharp_mm, "sharp_mm");
  if (!(o.sharp_columns_mm >= 0)) bad("sharp_columns_mm must be >= 0");
  if (!(o.gap_mm >= 0) || !(o.gap_mm < o.window_mm)) bad("gap_mm must be in [0, window_mm)");
  if (!(o.smoothness >= 0)) bad("smoothness must be >= 0");
  if (!(o.min_contrast < o.full_contrast) || !(o.min_margin < o.full_margin) || !(o.min_echo < o.full_echo) ||
      !(o.min_cv_ratio < o.full_cv_ratio) || !(o.capsule_cos_lo < o.capsule_cos_hi) || !(o.full_capsule > 0) ||
      !(o.min_sharpness < o.full_sharpness))
    bad("each confidence ramp needs min < full");
  if (!(o.min_confidence >= 0 && o.min_confidence <= 1)) bad("min_confidence must be in [0, 1]");
  if (!(o.min_run_mm >= 0)) bad("min_run_mm must be >= 0");
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

float SliceImage::at(const Eigen::Vector2d& uv, bool from_raw) const {
  const std::vector<float>& img = (from_raw && !raw.empty()) ? raw : pixels;
  const double x = (uv.x() - grid.origin.x()) / grid.spacing, y = (uv.y() - grid.origin.y()) / grid.spacing;
  if (!(x >= 0 && y >= 0 && x <= grid.width - 1 && y <= grid.height - 1)) return std::numeric_limits<float>::quiet_NaN();
  const int i = std::min(static_cast<int>(x), std::max(0, grid.width - 2));
  const int j = std::min(static_cast<int>(y), std::max(0, grid.height - 2));
  const double fx = x - i, fy = y - j;
  const int i1 = std::min(i + 1, grid.width - 1), j1 = std::min(j + 1, grid.height - 1);
  auto px = [&](int a, int b) { return static_cast<double>(img[static_cast<size_t>(b) * grid.width + a]); };
  const double v = (1 - fy) * ((1 - fx) * px(i, j) + fx * px(i1, j)) + fy * ((1 - fx) * px(i, j1) + fx * px(i1, j1));
  return static_cast<float>(v);
}

Eigen::Vector3d BeamModel::direction(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d a = probe_axis.normalized();
  Eigen::Vector3d d = p - probe_origin;
  d -= d.dot(a) * a;
  const double L = d.norm();
  return L > 1e-9 ? Eigen::Vector3d(d / L) : Eigen::Vector3d::Zero();
}

SliceGrid grid_around(const std::vector<Eigen::Vector2d>& curve, double margin_mm, double pixel_mm) {
  if (curve.empty()) throw std::invalid_argument("grid_around: empty curve");
  if (!(pixel_mm > 0) || !std::isfinite(pixel_mm)) throw std::invalid_argument("grid_around: pixel size must be > 0");
  Eigen::Vector2d lo = curve[0], hi = curve[0];
  for (const auto& p : curve) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo.array() -= margin_mm;
  hi.array() += margin_mm;
  SliceGrid g;
  g.origin = lo;
  g.spacing = pixel_mm;
  g.width = std::max(2, static_cast<int>(std::ceil((hi.x() - lo.x()) / pixel_mm)) + 1);
  g.height = std::max(2, static_cast<int>(std::ceil((hi.y() - lo.y()) / pixel_mm)) + 1);
  return g;
}

SliceImage sample_slice(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid) {
  SliceImage im;
  im.plane = plane;
  im.grid = grid;
  im.pixels.resize(static_cast<size_t>(grid.width) * static_cast<size_t>(grid.height));
  sample_plane(volume, plane, grid, im.pixels.data());
  im.raw = im.pixels;
  return im;
}

std::vector<Eigen::Vector2d> offset_curve(const std::vector<Eigen::Vector2d>& curve, double mm) {
  if (curve.size() < 3) throw std::invalid_argument("offset_curve: needs >= 3 points");
  std::vector<Eigen::Vector2d> c = curve;
  if (signed_area(c) < 0) std::reverse(c.begin(), c.end());
  const std::vector<Eigen::Vector2d> n = outward_normals(c, 1);
  for (size_t i = 0; i < c.size(); ++i) c[i] += mm * n[i];
  return c;
}

std::vector<Eigen::Vector2d> ellipse_prior(const std::vector<Eigen::Vector2d>& clicks, int points) {
  if (clicks.size() != 2 && clicks.size() != 3)
    throw std::invalid_argument("ellipse prior: needs 2 or 3 clicked points, got " + std::to_string(clicks.size()));
  if (points < 8) throw std::invalid_argument("ellipse prior: needs >= 8 points");
  constexpr double kPi = 3.14159265358979323846;
  auto circle = [&](const Eigen::Vector2d& c, double r) {
    std::vector<Eigen::Vector2d> out;
    for (int k = 0; k < points; ++k) {
      const double t = 2 * kPi * k / points;
      out.emplace_back(c + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
    return out;
  };
  if (clicks.size() == 2) {
    const double r = 0.5 * (clicks[1] - clicks[0]).norm();
    if (!(r > 0.5)) throw std::invalid_argument("ellipse prior: the 2 points are less than 1 mm apart");
    return circle(0.5 * (clicks[0] + clicks[1]), r);
  }
  // The two farthest apart make the major axis.
  int a = 0, b = 1, c = 2;
  double best = (clicks[0] - clicks[1]).norm();
  if ((clicks[0] - clicks[2]).norm() > best) best = (clicks[0] - clicks[2]).norm(), a = 0, b = 2, c = 1;
  if ((clicks[1] - clicks[2]).norm() > best) best = (clicks[1] - clicks[2]).norm(), a = 1, b = 2, c = 0;
  if (!(best > 1.0)) throw std::invalid_argument("ellipse prior: the points are less than 1 mm apart");
  const Eigen::Vector2d centre = 0.5 * (clicks[a] + clicks[b]);
  const Eigen::Vector2d ex = (clicks[b] - clicks[a]).normalized(), ey(-ex.y(), ex.x());
  const double ra = 0.5 * best;
  const Eigen::Vector2d q = clicks[c] - centre;
  const double x = q.dot(ex), y = q.dot(ey);
  const double s = 1 - (x / ra) * (x / ra);
  if (s > 0.05 && std::abs(y) > 1.0) {
    const double rb = std::abs(y) / std::sqrt(s);
    std::vector<Eigen::Vector2d> out;
    for (int k = 0; k < points; ++k) {
      const double t = 2 * kPi * k / points;
      out.emplace_back(centre + ra * std::cos(t) * ex + rb * std::sin(t) * ey);
    }
    if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
    return out;
  }
  // The circle through all three.
  const Eigen::Vector2d p = clicks[0], u = clicks[1] - p, v = clicks[2] - p;
  const double d = 2 * (u.x() * v.y() - u.y() * v.x());
  if (std::abs(d) < 1e-6) throw std::invalid_argument("ellipse prior: the 3 points are collinear");
  const Eigen::Vector2d cc(
      (v.y() * u.squaredNorm() - u.y() * v.squaredNorm()) / d, (u.x() * v.squaredNorm() - v.x() * u.squaredNorm()) / d);
  return circle(p + cc, cc.norm());
}

std::vector<Eigen::Vector2d> clicks_prior(const std::vector<Eigen::Vector2d>& clicks, int points) {
  for (const auto& c : clicks)
    if (!c.allFinite()) throw std::invalid_argument("ellipse prior: a clicked point is not finite");
  if (clicks.size() < 2)
    throw std::invalid_argument("ellipse prior: needs 2 or 3 clicked points, got " + std::to_string(clicks.size()));
  if (clicks.size() <= 3) return ellipse_prior(clicks, points);
  if (points < 8) throw std::invalid_argument("ellipse prior: needs >= 8 points");
  // The major axis: the two points farthest apart.
  size_t a = 0, b = 1;
  double best = -1;
  for (size_t i = 0; i < clicks.size(); ++i)
    for (size_t j = i + 1; j < clicks.size(); ++j)
      if ((clicks[i] - clicks[j]).norm() > best) best = (clicks[i] - clicks[j]).norm(), a = i, b = j;
  if (!(best > 1.0)) throw std::invalid_argument("ellipse prior: the points are less than 1 mm apart");
  const Eigen::Vector2d centre = 0.5 * (clicks[a] + clicks[b]);
  const Eigen::Vector2d ex = (clicks[b] - clicks[a]).normalized(), ey(-ex.y(), ex.x());
  const double ra = 0.5 * best;
  // 1 / b^2 by least squares: minimise sum ((x/a)^2 + y^2 k - 1)^2 over k.
  double num = 0, den = 0, far = -1;
  size_t c = a;
  for (size_t i = 0; i < clicks.size(); ++i) {
    if (i == a || i == b) continue;
    const Eigen::Vector2d q = clicks[i] - centre;
    const double x = q.dot(ex), y = q.dot(ey);
    if (std::abs(y) > far) far = std::abs(y), c = i;
    const double s = 1 - (x / ra) * (x / ra);
    if (s > 0.06 && std::abs(y) > 0.5) num += y * y * s, den += y * y * y * y;
  }
  if (!(far > 1.0)) throw std::invalid_argument("ellipse prior: the clicked points are collinear");
  if (!(den > 0) || !(num > 0)) return ellipse_prior({clicks[a], clicks[b], clicks[c]}, points);
  const double rb = 1.0 / std::sqrt(num / den);
  constexpr double kPi = 3.14159265358979323846;
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(points));
  for (int k = 0; k < points; ++k) {
    const double t = 2 * kPi * k / points;
    out.emplace_back(centre + ra * std::cos(t) * ex + rb * std::sin(t) * ey);
  }
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

std::vector<Eigen::Vector2d> surface_prior(const MeshSlicer& surface, const SlicePlane& plane) {
  const vspring::Points loop = surface.loop(plane.plane());
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(loop.rows()));
  for (Eigen::Index r = 0; r < loop.rows(); ++r) out.push_back(plane.to_plane(loop.row(r).transpose()));
  if (out.size() >= 3 && signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

namespace {

void check_image(const SliceImage& image) {
  const size_t npx = static_cast<size_t>(image.grid.width) * static_cast<size_t>(image.grid.height);
  if (image.grid.width < 2 || image.grid.height < 2 || image.pixels.size() != npx ||
      (!image.raw.empty() && image.raw.size() != npx) || !(image.grid.spacing > 0))
    throw std::invalid_argument("boundary detector: the image's pixels do not match its grid");
}

/// The detector proper, on the columns already in result.trace (prior and
/// normal): closed (wrapped round) or open (ends clamped).
void detect_on_columns(const SliceImage& image, const BoundaryDetectorOptions& o, const BeamModel* beam, bool closed,
                       BoundaryProposal& result) {
  BoundaryTrace& tr = result.trace;
  tr.closed = closed;
  const int C = static_cast<int>(tr.prior.size());

  // Profiles: M positions from -(band + window) to +(band + window).
  const int half_band = static_cast<int>(std::lround(o.band_mm / o.step_mm));
  const int half_win = static_cast<int>(std::lround(o.window_mm / o.step_mm));
  const int gap = static_cast<int>(std::lround(o.gap_mm / o.step_mm));
  const int gk = std::max(1, static_cast<int>(std::lround(o.gradient_mm / o.step_mm)));
  if (gk > half_win) throw std::invalid_argument("boundary detector: gradient_mm must not exceed window_mm");
  const int half = half_band + half_win;
  const int M = 2 * half + 1;
  Grid2 prof{C, M, std::vector<double>(static_cast<size_t>(C) * M)};
  Grid2 rawp = prof;
  std::vector<unsigned char> valid(static_cast<size_t>(C) * M, 1);
  std::vector<double> all;
  all.reserve(prof.v.size());
  for (int c = 0; c < C; ++c)
    for (int m = 0; m < M; ++m) {
      const Eigen::Vector2d q = tr.prior[static_cast<size_t>(c)] + (m - half) * o.step_mm * tr.normal[static_cast<size_t>(c)];
      const float v = image.at(q), r = image.at(q, true);
      if (std::isfinite(v) && std::isfinite(r)) {
        prof.at(c, m) = v;
        rawp.at(c, m) = r;
        all.push_back(v);
      } else {
        prof.at(c, m) = 0;
        rawp.at(c, m) = 0;
        valid[static_cast<size_t>(c) * M + m] = 0;
      }
    }
  // The band's tissue level: most of the band is gland (dark) or tissue.
  const double level = std::max(1e-6, percentile(all, 0.7));

  const std::vector<double> kc = gaussian(1.0 / o.column_spacing_mm);
  const Grid2 fine = smooth(prof, gaussian(o.fine_scale_mm / o.step_mm), kc, closed);
  const Grid2 coarse = smooth(prof, gaussian(o.coarse_scale_mm / o.step_mm), kc, closed);

  // Beam weights |cos(beam, normal)| per column (1 without a beam).
  std::vector<double> cosw(static_cast<size_t>(C), 0.5);
  if (beam)
    for (int c = 0; c < C; ++c) {
      const Eigen::Vector3d p = image.plane.to_world(tr.prior[static_cast<size_t>(c)]);
      const Eigen::Vector2d& n2 = tr.normal[static_cast<size_t>(c)];
      const Eigen::Vector3d n3 = n2.x() * image.plane.e1() + n2.y() * image.plane.e2();
      cosw[static_cast<size_t>(c)] = std::abs(beam->direction(p).dot(n3));
    }

  // Scores over the band's S states (positions -band..band).
  const int S = 2 * half_band + 1;
  if (!beam) {
    // No beam: expect a capsule where the column shows a clear bright peak
    // over both sides somewhere in the band.
    std::vector<double> w(static_cast<size_t>(C), 0.0);
    for (int c = 0; c < C; ++c) {
      double best = 0;
      for (int k = 0; k < S; ++k) {
        const int m = k + half_win;
        double si = 0, so = 0;
        int n = 0;
        for (int q = gap; q <= half_win; ++q) si += fine.at(c, m - q), so += fine.at(c, m + q), ++n;
        best = std::max(best, (fine.at(c, m) - std::max(si, so) / std::max(1, n)) / level);
      }
      w[static_cast<size_t>(c)] = ramp(best, 0.5 * o.full_capsule, 1.5 * o.full_capsule);
    }
    for (int c = 0; c < C; ++c) {
      double s = 0;
      for (int d = -2; d <= 2; ++d) s += w[static_cast<size_t>(column(c + d, C, closed))] / 5.0;
      cosw[static_cast<size_t>(c)] = s;
    }
  }
  auto window_means = [&](const Grid2& g, int c, int m, double& in, double& out) {
    double si = 0, so = 0;
    int ni = 0, no = 0;
    for (int k = gap; k <= half_win; ++k) {
      if (k == 0) continue;
      si += g.at(c, m - k), ++ni;
      so += g.at(c, m + k), ++no;
    }
    in = si / std::max(1, ni);
    out = so / std::max(1, no);
  };
  auto window_valid = [&](int c, int m) {
    for (int k = -half_win; k <= half_win; ++k)
      if (!valid[static_cast<size_t>(c) * M + m + k]) return false;
    return true;
  };
  auto make_scores = [&](const Grid2& g) {
    Grid2 s{C, S, std::vector<double>(static_cast<size_t>(C) * S)};
    for (int c = 0; c < C; ++c)
      for (int k = 0; k < S; ++k) {
        const int m = k + half_win;
        double in, out;
        window_means(g, c, m, in, out);
        const double peak = g.at(c, m);
        const double w = cosw[static_cast<size_t>(c)];
        const double grad = g.at(c, m + gk) - g.at(c, m - gk);
        s.at(c, k) =
            ((out - in) + o.capsule_weight * w * (peak - 0.5 * (in + out)) + o.gradient_weight * (1 - w) * grad) / level;
        if (!window_valid(c, m)) s.at(c, k) = -1.0;
      }
    return s;
  };
  const Grid2 sf = make_scores(fine), scs = make_scores(coarse);

  // The closed DP path at both scales, started at the most contrasted column.
  int first = 0;
  double top = kNegInf;
  for (int c = 0; c < C; ++c)
    for (int k = 0; k < S; ++k)
      if (sf.at(c, k) > top) top = sf.at(c, k), first = c;
  const int max_jump = std::max(1, static_cast<int>(std::floor(o.max_slope * o.column_spacing_mm / o.step_mm + 1e-9)));
  const double slope_per_state = o.step_mm / o.column_spacing_mm;
  const double jump_penalty = o.smoothness * slope_per_state * slope_per_state;
  const std::vector<int> pf = closed ? closed_dp(sf, first, max_jump, jump_penalty) : open_dp(sf, max_jump, jump_penalty);
  const std::vector<int> pc = closed ? closed_dp(scs, first, max_jump, jump_penalty) : open_dp(scs, max_jump, jump_penalty);

  // Offsets (sub-step by a parabola on the fine score), lightly smoothed along the path.
  std::vector<double> off(static_cast<size_t>(C));
  for (int c = 0; c < C; ++c) {
    const int k = pf[static_cast<size_t>(c)];
    double d = 0;
    if (k > 0 && k < S - 1) {
      const double a = sf.at(c, k - 1), b = sf.at(c, k), e = sf.at(c, k + 1);
      const double den = a - 2 * b + e;
      if (b >= a && b >= e && den < 0) d = std::clamp(0.5 * (a - e) / den, -0.5, 0.5);
    }
    off[static_cast<size_t>(c)] = (k - half_band + d) * o.step_mm;
  }
  tr.offset.resize(static_cast<size_t>(C));
  for (int c = 0; c < C; ++c)
    tr.offset[static_cast<size_t>(c)] =
        0.25 * off[static_cast<size_t>(column(c - 1, C, closed))] + 0.5 * off[static_cast<size_t>(c)] +
        0.25 * off[static_cast<size_t>(column(c + 1, C, closed))];

  // The raw speckle's coefficient of variation outside, per column (3 columns x the outside window).
  std::vector<double> cv(static_cast<size_t>(C), 0.0);
  for (int c = 0; c < C; ++c) {
    const int m = pf[static_cast<size_t>(c)] + half_win;
    double s = 0, s2 = 0;
    int n = 0;
    for (int dc = -1; dc <= 1; ++dc) {
      const int cc = column(c + dc, C, closed);
      for (int k = gap; k <= half_win; ++k) {
        const double v = rawp.at(cc, m + k);
        s += v, s2 += v * v, ++n;
      }
    }
    const double mean = s / n, var = std::max(0.0, s2 / n - mean * mean);
    cv[static_cast<size_t>(c)] = mean > 1e-6 * level ? std::sqrt(var) / mean : 0.0;
  }
  std::vector<double> cv_sorted = cv;
  const double cv_typical = std::max(1e-9, percentile(cv_sorted, 0.5));

  // The sharpness test: a boundary steps within the speckle's and the
  // capsule's scale (about a mm), a fade ramps over several mm. The narrow
  // step (the fine profile's mean over sharp_mm +- 0.25 mm outside minus
  // inside) over the window step (out - in), both summed over the columns
  // within +- sharp_columns_mm (a ratio of sums: the speckle averages out
  // before dividing). About 1 for a sharp step, about half for a ramp as
  // wide as the windows.
  std::vector<double> narrow(static_cast<size_t>(C)), wide(static_cast<size_t>(C));
  {
    const int ks = std::max(1, static_cast<int>(std::lround(o.sharp_mm / o.step_mm)));
    const int kw = std::max(0, static_cast<int>(std::lround(0.25 / o.step_mm)));
    const int shift = std::max(0, static_cast<int>(std::lround(0.5 / o.step_mm)));
    for (int c = 0; c < C; ++c) {
      const int m = pf[static_cast<size_t>(c)] + half_win;
      // The steepest such step centred within +-0.5 mm of the position: a
      // capsule peak a little off the position would otherwise bleed into
      // one side only and make a sharp boundary look smeared.
      double best = kNegInf;
      for (int sh = -shift; sh <= shift; ++sh) {
        double si = 0, so = 0;
        for (int d = -kw; d <= kw; ++d) {
          so += fine.at(c, std::clamp(m + sh + ks + d, 0, M - 1));
          si += fine.at(c, std::clamp(m + sh - ks + d, 0, M - 1));
        }
        best = std::max(best, (so - si) / (2 * kw + 1));
      }
      narrow[static_cast<size_t>(c)] = best;
      double in, out;
      window_means(fine, c, m, in, out);
      wide[static_cast<size_t>(c)] = out - in;
    }
  }
  const int sharp_r = static_cast<int>(std::lround(o.sharp_columns_mm / o.column_spacing_mm));

  // The confidence's factors.
  tr.point.resize(static_cast<size_t>(C));
  tr.confidence.assign(static_cast<size_t>(C), 0.0);
  tr.contrast = tr.margin = tr.stability = tr.echo = tr.capsule = tr.sharpness = tr.step_ratio = tr.inside = tr.outside =
      tr.prominence = tr.confidence;
  tr.beam_cos = cosw;
  const int exclude = std::max(1, static_cast<int>(std::lround(1.0 / o.step_mm)));
  std::vector<double> raw_conf(static_cast<size_t>(C));
  for (int c = 0; c < C; ++c) {
    const size_t ci = static_cast<size_t>(c);
    const int k = pf[ci];
    const int m = k + half_win;
    tr.point[ci] = tr.prior[ci] + tr.offset[ci] * tr.normal[ci];
    double in, out;
    window_means(fine, c, m, in, out);
    tr.contrast[ci] = ramp((out - in) / level, o.min_contrast, o.full_contrast);
    // Margin over the best local maximum more than 1 mm away.
    double second = 0;
    for (int q = 1; q < S - 1; ++q) {
      if (std::abs(q - k) <= exclude) continue;
      const double v = sf.at(c, q);
      if (v >= sf.at(c, q - 1) && v >= sf.at(c, q + 1)) second = std::max(second, v);
    }
    tr.margin[ci] = ramp(sf.at(c, k) - second, o.min_margin, o.full_margin);
    const double dd = (pf[ci] - pc[ci]) * o.step_mm / o.stability_mm;
    tr.stability[ci] = std::exp(-dd * dd);
    const double echo = window_valid(c, m) ? ramp(out / level, o.min_echo, o.full_echo) : 0.0;
    const double tissue = ramp(cv[ci] / cv_typical, o.min_cv_ratio, o.full_cv_ratio);
    tr.echo[ci] = std::min(echo, tissue);
    tr.inside[ci] = in / level;
    tr.outside[ci] = out / level;
    tr.prominence[ci] = (fine.at(c, m) - std::max(in, out)) / level;
    tr.capsule[ci] = beam ? 1.0 - ramp(cosw[ci], o.capsule_cos_lo, o.capsule_cos_hi) * (1.0 - ramp(tr.prominence[ci], 0.0, o.full_capsule)) : 1.0;
    double sn = 0, sw = 0;
    for (int d = -sharp_r; d <= sharp_r; ++d) {
      const int cc = column(c + d, C, closed);
      if (!closed && cc != c + d) continue;  // open: only the columns that exist
      sn += narrow[static_cast<size_t>(cc)], sw += wide[static_cast<size_t>(cc)];
    }
    tr.step_ratio[ci] = sw > 1e-3 * level ? std::clamp(sn / sw, -1.0, 2.0) : 0.0;
    tr.sharpness[ci] = ramp(tr.step_ratio[ci], o.min_sharpness, o.full_sharpness);
    raw_conf[ci] = tr.contrast[ci] * tr.margin[ci] * tr.stability[ci] * tr.echo[ci] * tr.capsule[ci] * tr.sharpness[ci];
  }
  // A running median over 5 columns (+-1 mm) against single-column flicker.
  for (int c = 0; c < C; ++c) {
    double w[5];
    for (int d = -2; d <= 2; ++d) w[d + 2] = raw_conf[static_cast<size_t>(column(c + d, C, closed))];
    std::nth_element(w, w + 2, w + 5);
    tr.confidence[static_cast<size_t>(c)] = std::min(w[2], raw_conf[static_cast<size_t>(c)] + 0.15);
  }

  // Runs: maximal circular stretches at or above min_confidence, >= min_run_mm.
  std::vector<char> ok(static_cast<size_t>(C));
  for (int c = 0; c < C; ++c) ok[static_cast<size_t>(c)] = tr.confidence[static_cast<size_t>(c)] >= o.min_confidence;
  int start = -1;
  for (int c = 0; c < C; ++c)
    if (!ok[static_cast<size_t>(c)]) {
      start = c;
      break;
    }
  std::vector<std::vector<int>> runs;
  if (!closed) {
    // Open: the stretches in order, from the first column to the last.
    std::vector<int> r;
    for (int c = 0; c <= C; ++c) {
      if (c < C && ok[static_cast<size_t>(c)]) {
        r.push_back(c);
      } else if (!r.empty()) {
        runs.push_back(r);
        r.clear();
      }
    }
  } else if (start < 0) {
    // Confident all round: one run, opened at the least confident column.
    int worst = 0;
    for (int c = 1; c < C; ++c)
      if (tr.confidence[static_cast<size_t>(c)] < tr.confidence[static_cast<size_t>(worst)]) worst = c;
    std::vector<int> r;
    for (int k = 1; k <= C; ++k) r.push_back((worst + k) % C);
    runs.push_back(r);
  } else {
    std::vector<int> r;
    for (int k = 1; k <= C; ++k) {
      const int c = (start + k) % C;
      if (ok[static_cast<size_t>(c)]) {
        r.push_back(c);
      } else if (!r.empty()) {
        runs.push_back(r);
        r.clear();
      }
    }
    if (!r.empty()) runs.push_back(r);
  }
  for (const auto& r : runs) {
    ProposedRun run;
    double sc = 0;
    for (size_t k = 0; k < r.size(); ++k) {
      const size_t ci = static_cast<size_t>(r[k]);
      run.plane.push_back(tr.point[ci]);
      run.world.push_back(image.plane.to_world(tr.point[ci]));
      run.confidence.push_back(tr.confidence[ci]);
      sc += tr.confidence[ci];
      if (k > 0) run.length_mm += (run.plane[k] - run.plane[k - 1]).norm();
    }
    if (run.plane.size() < 2 || run.length_mm < o.min_run_mm) continue;
    run.mean_confidence = sc / static_cast<double>(r.size());
    result.runs.push_back(std::move(run));
  }
  std::stable_sort(result.runs.begin(), result.runs.end(),
                   [](const ProposedRun& a, const ProposedRun& b) { return a.length_mm > b.length_mm; });
}

}  // namespace

BoundaryProposal detect_boundary(const SliceImage& image, const std::vector<Eigen::Vector2d>& prior,
                                 const BoundaryDetectorOptions& o, const BeamModel* beam) {
  check_options(o);
  if (prior.size() < 3) throw std::invalid_argument("boundary detector: the prior needs >= 3 points");
  if (!(closed_length(prior) >= 3.0)) throw std::invalid_argument("boundary detector: the prior is under 3 mm long");
  for (const auto& p : prior)
    if (!p.allFinite()) throw std::invalid_argument("boundary detector: the prior has a non-finite point");
  check_image(image);

  BoundaryProposal result;
  BoundaryTrace& tr = result.trace;
  tr.prior = resample_closed(prior, o.column_spacing_mm);
  tr.normal = outward_normals(tr.prior, std::max(1, static_cast<int>(std::lround(1.0 / o.column_spacing_mm))));
  detect_on_columns(image, o, beam, true, result);
  return result;
}

BoundaryProposal detect_boundary_open(const SliceImage& image, const std::vector<Eigen::Vector2d>& curve,
                                      const BoundaryDetectorOptions& o, const BeamModel* beam) {
  check_options(o);
  if (curve.size() < 2) throw std::invalid_argument("boundary detector: the open curve needs >= 2 points");
  for (const auto& p : curve)
    if (!p.allFinite()) throw std::invalid_argument("boundary detector: the open curve has a non-finite point");
  if (!(open_length(curve) >= 1.0)) throw std::invalid_argument("boundary detector: the open curve is under 1 mm long");
  check_image(image);

  BoundaryProposal result;
  BoundaryTrace& tr = result.trace;
  tr.prior = resample_open(curve, o.column_spacing_mm);
  tr.normal = right_normals(tr.prior, std::max(1, static_cast<int>(std::lround(1.0 / o.column_spacing_mm))));
  detect_on_columns(image, o, beam, false, result);
  return result;
}

BoundaryProposal propose_on_plane(const Volume& volume, const SlicePlane& plane,
                                  const std::vector<Eigen::Vector2d>& prior, const BoundaryDetectorOptions& options,
                                  const BeamModel* beam, double pixel_mm) {
  if (prior.size() < 3) throw std::invalid_argument("boundary detector: the prior needs >= 3 points");
  const SliceGrid grid = grid_around(prior, options.band_mm + options.window_mm + 1.0, pixel_mm);
  const SliceImage image = sample_slice(volume, plane, grid);
  return detect_boundary(image, prior, options, beam);
}

}  // namespace trusmesh
