// Conflicts between crossing contours (vspring/conflicts.h).
#include "vspring/conflicts.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace vspring::detail {
namespace {

/// Crossings whose contours meet at a sine below this give no reliable
/// boundary normal.
constexpr double kMinCrossingSine = 0.3;
/// A common line of the two planes that meets the boundary at a cosine
/// below this (with its normal) grazes it: where it meets the boundary is
/// ill-defined along it (a gap g across the boundary moves the crossing by
/// g / cos along the line), and two partial contours matched there may
/// stand for two boundary points 15 mm apart (seen on a real gland).
constexpr double kMinLineNormalCos = 0.3;
/// A crossing's tangent is the chord over this many samples either side.
constexpr int kTangentSamples = 6;

struct PlaneFit {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::UnitZ();
  bool ok = false;
};

/// The plane a contour was drawn on, if it was drawn on one: the least-squares
/// plane of its samples, kept if no sample is more than 0.5 mm off it.
PlaneFit fit_plane(const Points& P) {
  PlaneFit f;
  if (P.rows() < 3) return f;
  const Eigen::RowVector3d c = P.colwise().mean();
  const Points X = P.rowwise() - c;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(X.transpose() * X);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (ev(1) <= 1e-6 * ev(2)) return f;  // a straight stroke: no plane
  const Eigen::Vector3d n = eig.eigenvectors().col(0);
  if ((X * n).cwiseAbs().maxCoeff() > 0.5) return f;  // not drawn on one slice
  f.c = c.transpose();
  f.n = n;
  f.ok = true;
  return f;
}

/// Where a contour crosses a plane: the position, the segment's first
/// sample (global index), the fraction along the segment, the residual there.
struct Crossing {
  Eigen::Vector3d x, tangent, surface_normal;
  int k0, k1;
  double t, r;
};

struct CrossingInput {
  const Points& Q;
  const Samples& samples;
  const Points& normal;
  const Eigen::VectorXd* residual;  // may be null
};

std::vector<Crossing> crossings(const CrossingInput& in, size_t c, const PlaneFit& pl) {
  std::vector<Crossing> out;
  const int a = in.samples.offsets[c], b = in.samples.offsets[c + 1], n = b - a;
  const int segs = in.samples.closed[c] ? n : n - 1;
  for (int s = 0; s < segs; ++s) {
    const int k0 = a + s, k1 = a + (s + 1) % n;
    const Eigen::Vector3d p0 = in.Q.row(k0).transpose(), p1 = in.Q.row(k1).transpose();
    const double s0 = (p0 - pl.c).dot(pl.n), s1 = (p1 - pl.c).dot(pl.n);
    if ((s0 < 0) == (s1 < 0) || s0 == s1) continue;
    const double t = s0 / (s0 - s1);
    // The tangent over a few mm either side: one segment's direction is
    // mostly noise for a hand-drawn line.
    const int ka = in.samples.closed[c] ? a + ((s - kTangentSamples) % n + n) % n : std::max(a, k0 - kTangentSamples);
    const int kb = in.samples.closed[c] ? a + (s + 1 + kTangentSamples) % n : std::min(b - 1, k1 + kTangentSamples);
    const Eigen::Vector3d chord = in.Q.row(kb).transpose() - in.Q.row(ka).transpose();
    if (!(chord.norm() > 0)) continue;
    const Eigen::Vector3d nrm = ((1 - t) * in.normal.row(k0) + t * in.normal.row(k1)).transpose();
    const double r = in.residual ? (1 - t) * (*in.residual)(k0) + t * (*in.residual)(k1) : 0.0;
    out.push_back({p0 + t * (p1 - p0), chord.normalized(), nrm, k0, k1, t, r});
  }
  // A jagged (noisy) line crosses a plane several times where a smooth one
  // crosses it once: crossings within kTangentSamples samples of each other
  // are one crossing, at their mean (taking the one nearest a partner would
  // measure the noise's smallest excursion).
  std::vector<Crossing> merged;
  for (size_t i = 0; i < out.size();) {
    size_t j = i + 1;
    while (j < out.size() && out[j].k0 - out[j - 1].k0 <= kTangentSamples) ++j;
    Crossing m = out[(i + j - 1) / 2];
    if (j - i > 1) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero(), tg = Eigen::Vector3d::Zero(), nr = Eigen::Vector3d::Zero();
      double r = 0;
      for (size_t k = i; k < j; ++k) {
        x += out[k].x;
        tg += out[k].tangent;
        nr += out[k].surface_normal;
        r += out[k].r;
      }
      const double cnt = static_cast<double>(j - i);
      m.x = x / cnt;
      if (tg.norm() > 0) m.tangent = tg.normalized();
      m.surface_normal = nr / cnt;
      m.r = r / cnt;
    }
    merged.push_back(m);
    i = j;
  }
  return merged;
}



/// Whether the planes' common line grazes the boundary whose normal is
/// along `nrm` (the two contours' tangents' cross product).
bool grazing(const PlaneFit& a, const PlaneFit& b, const Eigen::Vector3d& nrm) {
  const Eigen::Vector3d line = a.n.cross(b.n);
  return line.norm() > 0 && std::abs(line.normalized().dot(nrm.normalized())) < kMinLineNormalCos;
}

/// The crossing of b that stands for the same boundary point as crossing
/// `ca` of a: the nearest facing one, if `ca` is also its nearest facing one
/// (mutual nearest neighbours). Where contour a meets plane b twice and
/// contour b covers only one of the two places, the other crossing of a has
/// no partner (it would be compared with another boundary point).
const Crossing* mutual_nearest(const Crossing& ca, const std::vector<Crossing>& xa, const std::vector<Crossing>& xb) {
  const auto nearest = [](const Crossing& from, const std::vector<Crossing>& among) {
    const Crossing* best = nullptr;
    double dmin = std::numeric_limits<double>::infinity();
    for (const Crossing& c : among) {
      if (from.surface_normal.dot(c.surface_normal) <= 0) continue;
      const double d = (from.x - c.x).norm();
      if (d < dmin) { dmin = d; best = &c; }
    }
    return best;
  };
  const Crossing* cb = nearest(ca, xb);
  return cb && nearest(*cb, xa) == &ca ? cb : nullptr;
}

}  // namespace

std::pair<int, int> input_points(const Samples& s, size_t c, int s0, int s1) {
  const std::vector<double>& ia = s.input_arc[c];
  const double a0 = s.arc[static_cast<size_t>(s0)], a1 = s.arc[static_cast<size_t>(s1)];
  int first = 0, last = static_cast<int>(ia.size()) - 1;
  for (int p = 0; p < static_cast<int>(ia.size()); ++p)
    if (ia[static_cast<size_t>(p)] <= a0 + 1e-9) first = p;
  for (int p = static_cast<int>(ia.size()) - 1; p >= 0; --p)
    if (ia[static_cast<size_t>(p)] >= a1 - 1e-9) last = p;
  if (last < first) std::swap(first, last);
  return {first, last};
}

std::vector<Conflict> find_conflicts(const ConflictInput& in) {
  std::vector<Conflict> out;
  for (const CrossingConflict& c : find_crossing_conflicts(in)) out.push_back(c.conflict);
  return out;
}

std::vector<CrossingConflict> find_crossing_conflicts(const ConflictInput& in) {
  const size_t nc = in.samples.offsets.size() - 1;
  std::vector<PlaneFit> planes(nc);
  for (size_t c = 0; c < nc; ++c) {
    const int a = in.samples.offsets[c], b = in.samples.offsets[c + 1];
    planes[c] = fit_plane(in.Q.middleRows(a, b - a));
  }
  std::vector<CrossingConflict> out;
  for (size_t a = 0; a < nc; ++a) {
    if (!planes[a].ok) continue;
    for (size_t b = a + 1; b < nc; ++b) {
      if (!planes[b].ok || std::abs(planes[a].n.dot(planes[b].n)) > 0.97) continue;  // (near-)parallel slices never cross
      const CrossingInput ci{in.Q, in.samples, in.normal, &in.residual};
      const std::vector<Crossing> xa = crossings(ci, a, planes[b]), xb = crossings(ci, b, planes[a]);
      if (xa.empty() || xb.empty()) continue;
      const double thr = std::max(in.floor_mm, kConflictSigmas * std::hypot(in.sigma[a], in.sigma[b]));
      double best_gap = 0;
      const Crossing *best_a = nullptr, *best_b = nullptr;
      for (const Crossing& ca : xa) {
        const Crossing* near = mutual_nearest(ca, xa, xb);
        const double dmin = near ? (ca.x - near->x).norm() : std::numeric_limits<double>::infinity();
        if (!near || dmin > in.window_mm) continue;
        // Across the boundary: both crossings stand for the same boundary
        // point, so they should agree within their noise along the
        // boundary's normal there, which the two contours' own tangents give
        // (both are tangent to the boundary, on different planes); along the
        // boundary they may slide (a contour meeting the other plane at a
        // grazing angle), which says nothing. Measured on the contours
        // alone, so a surface that bends to pass through both does not hide
        // the conflict.
        const Eigen::Vector3d nrm = ca.tangent.cross(near->tangent);
        if (nrm.norm() < kMinCrossingSine) continue;  // tangents nearly parallel: no normal to measure along
        if (grazing(planes[a], planes[b], nrm)) continue;
        // The two crossings must face the same way: where the planes' common
        // line enters and leaves the gland, two partial contours cover
        // different boundary points.
        if (ca.surface_normal.dot(near->surface_normal) <= 0) continue;
        const double gap = std::abs((ca.x - near->x).dot(nrm.normalized()));
        if (gap > best_gap) { best_gap = gap; best_a = &ca; best_b = near; }
      }
      if (!best_a || best_gap <= thr) continue;
      if (in.need_residual && std::abs(best_a->r) <= off_surface_threshold(in.sigma[a], in.floor_mm) &&
          std::abs(best_b->r) <= off_surface_threshold(in.sigma[b], in.floor_mm))
        continue;
      Conflict k;
      k.index_a = static_cast<int>(a);
      k.index_b = static_cast<int>(b);
      k.contour_a = in.ids[a];
      k.contour_b = in.ids[b];
      k.gap_mm = best_gap;
      k.at = 0.5 * (best_a->x + best_b->x);
      const bool down_a = std::abs(best_a->r) > std::abs(best_b->r);
      const size_t dc = down_a ? a : b;
      const Crossing& x = down_a ? *best_a : *best_b;
      k.downweighted_index = static_cast<int>(dc);
      k.downweighted = in.ids[dc];
      // The stretch: out from the crossing while the samples count less
      // than half (open contours stop at their ends, closed ones wrap). A
      // wrapped stretch of a closed contour is reported between its ends in
      // drawing order.
      const int k0 = x.t < 0.5 ? x.k0 : x.k1;
      auto [lo, hi] = run_around(in.samples, dc, k0, [&](int k) { return in.weight(k) < 0.5; });
      if (hi < lo) std::swap(lo, hi);
      const auto [first, last] = input_points(in.samples, dc, lo, hi);
      k.first_point = first;
      k.last_point = last;
      const int sa = best_a->t < 0.5 ? best_a->k0 : best_a->k1, sb = best_b->t < 0.5 ? best_b->k0 : best_b->k1;
      out.push_back({k, sa, sb});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const CrossingConflict& x, const CrossingConflict& y) { return x.conflict.gap_mm > y.conflict.gap_mm; });
  return out;
}

std::vector<CrossingGap> crossing_gaps(const Points& Q, const Samples& samples, const Points& normal, double window_mm) {
  const size_t nc = samples.offsets.size() - 1;
  std::vector<PlaneFit> planes(nc);
  for (size_t c = 0; c < nc; ++c) {
    const int a = samples.offsets[c], b = samples.offsets[c + 1];
    planes[c] = fit_plane(Q.middleRows(a, b - a));
  }
  const CrossingInput ci{Q, samples, normal, nullptr};
  std::vector<CrossingGap> out;
  for (size_t a = 0; a < nc; ++a) {
    if (!planes[a].ok) continue;
    for (size_t b = a + 1; b < nc; ++b) {
      if (!planes[b].ok || std::abs(planes[a].n.dot(planes[b].n)) > 0.97) continue;
      const std::vector<Crossing> xa = crossings(ci, a, planes[b]), xb = crossings(ci, b, planes[a]);
      // Each crossing of a with the nearest facing crossing of b: the same
      // boundary point drawn twice (as in find_crossing_conflicts).
      for (const Crossing& ca : xa) {
        const Crossing* near = mutual_nearest(ca, xa, xb);
        const double dmin = near ? (ca.x - near->x).norm() : std::numeric_limits<double>::infinity();
        if (!near || dmin > window_mm) continue;
        const Eigen::Vector3d nrm = ca.tangent.cross(near->tangent);
        if (nrm.norm() < kMinCrossingSine) continue;
        if (grazing(planes[a], planes[b], nrm)) continue;
        CrossingGap g;
        g.a = static_cast<int>(a);
        g.b = static_cast<int>(b);
        g.sample_a = ca.t < 0.5 ? ca.k0 : ca.k1;
        g.sample_b = near->t < 0.5 ? near->k0 : near->k1;
        g.gap_mm = std::abs((ca.x - near->x).dot(nrm.normalized()));
        g.at = 0.5 * (ca.x + near->x);
        out.push_back(g);
      }
    }
  }
  return out;
}

}  // namespace vspring::detail
