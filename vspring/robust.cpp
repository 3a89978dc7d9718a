// The contours' own disagreement (vspring/fit_internal.h, robust.cpp;
// docs/method.md, "The smoothing from the contours" and "Robust weights and
// conflicts"): where two contours on intersecting planes cross, they draw
// the same boundary point twice; how far apart they pass there is the
// evidence both for the noise (sigma) and for contradiction (the only place
// where a robust weight may act).
#include "vspring/fit_internal.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace vspring::detail {
namespace {

/// Outward unit normals of the initial ellipsoid at the samples (canonical
/// frame: centred, axis-aligned): enough to tell the two ends of a common
/// line apart, which is all crossing_gaps asks of them.
Points ellipsoid_normals(const Problem& pb) {
  Points N(pb.Q.rows(), 3);
  const Eigen::Vector3d r2 = pb.local_frame.radii.cwiseProduct(pb.local_frame.radii);
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q) {
    const Eigen::Vector3d g = pb.Q.row(q).transpose().cwiseQuotient(r2);
    N.row(q) = (g.norm() > 0 ? g.normalized() : Eigen::Vector3d::UnitZ()).transpose();
  }
  return N;
}

/// Marks contour c's samples within `arc_mm` of arc length of sample k.
void mark_around(const Problem& pb, size_t c, int k, double arc_mm, Eigen::VectorXd& mark) {
  const Samples& s = pb.samples;
  const int o0 = s.offsets[c], o1 = s.offsets[c + 1];
  const double at = s.arc[static_cast<size_t>(k)];
  const double len = s.arc[static_cast<size_t>(o1) - 1];
  // A closed contour's arc wraps: its length closes the loop.
  const double loop = s.closed[c] && o1 - o0 > 1
                          ? len + (pb.Q.row(o1 - 1) - pb.Q.row(o0)).norm()
                          : 0.0;
  for (int q = o0; q < o1; ++q) {
    double d = std::abs(s.arc[static_cast<size_t>(q)] - at);
    if (loop > 0) d = std::min(d, loop - d);
    if (d <= arc_mm) mark(q) = 1.0;
  }
}

/// The median of |N(0, s^2)| is this times s.
constexpr double kMadToSigma = 0.6744897501960817;
/// Roughness is measured only on contours whose drawn points are (median) at most this far apart.
constexpr double kRoughSpacingMm = 1.5;
/// The direction across which roughness is measured: the chord over this many points either side.
constexpr Eigen::Index kRoughTangentPoints = 4;

double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double med = v[mid];
  if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  return med;
}

}  // namespace

UncertaintyEstimate estimate_uncertainty(const Problem& pb, const std::vector<Contour>& contours, double window_mm) {
  UncertaintyEstimate e;
  const std::vector<CrossingGap> gaps = crossing_gaps(pb.Q, pb.samples, ellipsoid_normals(pb), window_mm);
  std::vector<double> g;
  for (const CrossingGap& x : gaps)
    if (!pb.sigma_stated[static_cast<size_t>(x.a)] && !pb.sigma_stated[static_cast<size_t>(x.b)]) g.push_back(x.gap_mm);
  e.crossings = static_cast<int>(g.size());
  if (e.crossings < kMinCrossingsForSigma) return e;
  // The median of |e_a - e_b|, e ~ N(0, sigma^2) each: 0.6745 sqrt(2) sigma
  // (robust: up to half the crossings may be contradictions).
  e.crossing_sigma_mm = median(g) / (kMadToSigma * std::sqrt(2.0));
  // A line that is rough from point to point (independent errors) is
  // averaged over a few mm where it crosses another: its roughness tells
  // that noise directly. The second difference p_{k-1} - 2 p_k + p_{k+1}
  // across the line has 6 sigma^2 of variance for independent errors (and
  // next to none for a smooth boundary, drawn exactly or with a smooth hand
  // error: its curvature at 0.5 mm spacing is ~0.01 mm).
  // On the points as drawn (resampling a jagged line at its own spacing
  // keeps most samples on one of its segments); only where neighbours are
  // close, so that a sparse polyline's corners are not taken for noise.
  std::vector<double> dd;
  for (size_t c = 0; c < contours.size(); ++c) {
    if (pb.sigma_stated[c]) continue;
    const Points& P = contours[c].points;
    if (P.rows() < 2 * kRoughTangentPoints + 1) continue;
    std::vector<double> steps;
    for (Eigen::Index k = 1; k < P.rows(); ++k) steps.push_back((P.row(k) - P.row(k - 1)).norm());
    if (median(steps) > kRoughSpacingMm) continue;  // a sparse polyline: its corners are its shape
    for (Eigen::Index k = kRoughTangentPoints; k + kRoughTangentPoints < P.rows(); ++k) {
      const Eigen::Vector3d a = P.row(k - 1).transpose(), b = P.row(k).transpose(), f = P.row(k + 1).transpose();
      // The line's direction over a few points either side: a chord between
      // two noisy neighbours would turn with the noise it should measure.
      const Eigen::Vector3d t = P.row(k + kRoughTangentPoints) - P.row(k - kRoughTangentPoints);
      if (!(t.norm() > 0)) continue;
      const Eigen::Vector3d d2 = a - 2 * b + f, tn = t.normalized();
      dd.push_back((d2 - d2.dot(tn) * tn).norm());
    }
  }
  if (dd.size() >= 8) e.roughness_sigma_mm = median(dd) / (kMadToSigma * std::sqrt(6.0));
  e.sigma_mm = std::max(e.crossing_sigma_mm, e.roughness_sigma_mm);
  e.ok = true;
  return e;
}

std::vector<CrossingGap> contradictions(const Problem& pb, const FitOptions& o) {
  std::vector<CrossingGap> out;
  for (const CrossingGap& x : crossing_gaps(pb.Q, pb.samples, ellipsoid_normals(pb), o.consensus_window_mm)) {
    const double thr = std::max(o.robust_scale_mm, kConflictSigmas * std::hypot(pb.contour_sigma[static_cast<size_t>(x.a)],
                                                                               pb.contour_sigma[static_cast<size_t>(x.b)]));
    if (x.gap_mm > thr) out.push_back(x);
  }
  return out;
}

int mark_contested(Problem& pb, const FitOptions& o) {
  pb.contested = Eigen::VectorXd::Zero(pb.Q.rows());
  pb.contradictions.clear();
  if (!o.robust) return 0;
  pb.contradictions = contradictions(pb, o);
  for (const CrossingGap& x : pb.contradictions) {
    const size_t a = static_cast<size_t>(x.a), b = static_cast<size_t>(x.b);
    mark_around(pb, a, x.sample_a, kContestArcMm, pb.contested);
    mark_around(pb, b, x.sample_b, kContestArcMm, pb.contested);
  }
  return static_cast<int>(pb.contested.sum());
}

}  // namespace vspring::detail
