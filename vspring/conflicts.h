// vspring/conflicts.h — internal to vspring: where two contours contradict
// each other (docs/method.md, "Conflicts"). Works in the fit's canonical
// frame on the resampled contour points and their residuals to the fitted
// surface; the caller maps `at` back to world coordinates.
#pragma once

#include "vspring/deform.h"

#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace vspring::detail {

/// The resampled contours: which samples belong to which contour, and where
/// along it they lie, so that sample ranges map back to the drawn points.
struct Samples {
  std::vector<int> offsets;                     ///< #contours + 1: contour c owns samples [offsets[c], offsets[c+1])
  std::vector<bool> closed;                     ///< per contour
  std::vector<double> arc;                      ///< #P: arc length of each sample along its contour, mm
  std::vector<std::vector<double>> input_arc;   ///< per contour, per drawn point: arc length, mm
};

struct ConflictInput {
  const Points& Q;                    ///< #P samples, canonical frame
  const Samples& samples;
  const Eigen::VectorXd& residual;    ///< #P signed distance to the fitted surface along its normal, mm
  const Eigen::VectorXd& weight;      ///< #P robust weights in [0, 1]
  const Points& normal;               ///< #P unit surface normals at the samples' closest surface points
  const std::vector<double>& sigma;   ///< per contour uncertainty, mm
  const std::vector<int>& ids;        ///< per contour id for messages
  double window_mm;                   ///< crossings further apart than this are not compared
  double floor_mm;                    ///< least gap ever reported
  /// Report a pair only if one of the two is off the fitted surface at the
  /// crossing by more than it may be (off_surface_threshold: what the fit
  /// could not agree with); false lists every candidate, for judging.
  bool need_residual = true;
};

/// Two contours conflict where they cross: contour a meets plane b and
/// contour b meets plane a near the same place (within window_mm), and the
/// two crossing points are further apart along the boundary normal there
/// (the cross product of the two contours' tangents) than
/// max(floor_mm, kConflictSigmas * sqrt(sigma_a^2 + sigma_b^2)). One
/// conflict per pair (its largest gap); the contour further from the fitted
/// surface is the down-weighted one, its stretch the run of samples around
/// the crossing whose weight is below 1/2. Largest gap first; `at` in the
/// canonical frame.
std::vector<Conflict> find_conflicts(const ConflictInput& in);

/// A conflict with the samples at which the two contours cross (global
/// sample indices, the nearer end of each crossing segment).
struct CrossingConflict {
  Conflict conflict;
  int sample_a = 0, sample_b = 0;
};
/// find_conflicts with the crossing samples.
std::vector<CrossingConflict> find_crossing_conflicts(const ConflictInput& in);

/// One place where two contours on intersecting planes cross: contour a
/// meets plane b near where contour b meets plane a, and how far apart the
/// two pass across the boundary there (along the cross product of their
/// tangents). Measured on the contours alone.
struct CrossingGap {
  int a = 0, b = 0;                ///< contour indices, a < b
  int sample_a = 0, sample_b = 0;  ///< the nearer sample of each crossing segment (global index)
  double gap_mm = 0;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< midway between the two crossings
};
/// Every crossing of every pair of contours drawn on two different planes,
/// each crossing of a matched with the crossing of b within window_mm that
/// is its mutual nearest one facing the same way (`normal`: a unit outward
/// normal per sample, of any surface near the contours).
std::vector<CrossingGap> crossing_gaps(const Points& Q, const Samples& samples, const Points& normal, double window_mm);

/// The drawn points (0-based indices into the contour's input points)
/// spanning samples [s0, s1] of contour c: the last drawn point at or
/// before the first sample's arc length, the first at or after the last's.
std::pair<int, int> input_points(const Samples& s, size_t c, int s0, int s1);

/// The contiguous run of samples of contour c around sample k for which
/// `in_run` holds (wrapping on closed contours): [first, last] global indices.
template <class Pred>
std::pair<int, int> run_around(const Samples& s, size_t c, int k, Pred in_run) {
  const int o0 = s.offsets[c], o1 = s.offsets[c + 1], n = o1 - o0;
  int lo = k, hi = k;
  if (!in_run(k)) return {k, k};
  for (int step = 0; step < n; ++step) {
    int prev = lo - 1;
    if (prev < o0) { if (!s.closed[c]) break; prev = o1 - 1; }
    if (!in_run(prev) || prev == hi) break;
    lo = prev;
  }
  for (int step = 0; step < n; ++step) {
    int next = hi + 1;
    if (next >= o1) { if (!s.closed[c]) break; next = o0; }
    if (!in_run(next) || next == lo) break;
    hi = next;
  }
  return {lo, hi};
}

/// How many sigmas (of the pair's combined uncertainty) a gap must exceed
/// to be reported.
constexpr double kConflictSigmas = 4.0;

/// How far one contour of a conflicting pair must be from a surface (the
/// fitted one, or the one its neighbours define without the pair) before it
/// is said to disagree with it: kConflictSigmas of its *own* uncertainty, and
/// at least half the pair's floor. A gap between two contours that are each
/// within their noise of the surface (two hands erring in opposite
/// directions, about 3 sigma each) is not a conflict: the surface averages
/// them. docs/method.md, "Robust weights and conflicts".
inline double off_surface_threshold(double sigma_mm, double floor_mm) {
  return std::max(0.5 * floor_mm, kConflictSigmas * sigma_mm);
}

}  // namespace vspring::detail
