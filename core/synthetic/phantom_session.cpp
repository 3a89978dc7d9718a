// core/synthetic/phantom_session.cpp — the phantom's demo session
// (core/synthetic/phantom_session.h).
#include "core/synthetic/phantom_session.h"

#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom_detail.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace trusmesh {

using phantom_detail::kDeg;
using phantom_detail::stream;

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
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector3d p = line.at(i * ds);
      bool v;
      if (sc.tangential_fade > 0) {  // the normal too (the default phantom never needed it)
        const Eigen::Vector3d d = (p - C).normalized();
        v = sc.boundary_visible(C, p, phantom_detail::shape_normal(shape, d, shape.radius(d)));
      } else {
        v = sc.boundary_visible(C, p);
      }
      vis[static_cast<size_t>(i)] = v ? 1 : 0;
    }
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

  return session;
}

}  // namespace trusmesh
