// vspring/nearest_points.h — distance from query points to the nearest of
// a fixed point set, for the shape prior's support (how far each vertex is
// from the contours, at every solver step; vspring/deform.cpp). A k-d tree
// with a per-query memo of its nearest points, so that a vertex that moved
// a little is answered without a search.
//
// Hand-written because vspring depends on Eigen only (CGAL's and VTK's
// point locators are out of reach here), and for the memo: at 10 contours
// 30,400 queries of a fit needed only 2,300 searches (docs/performance.md,
// "The anatomical prior"). Header-only so that the solver's loop inlines it.
//
// Frames: any, as long as the points and the queries share it (the fit's
// frame, mm).
#pragma once

#include "vspring/mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace vspring::detail {

/// Distance from points to the nearest of a fixed point set (a k-d tree:
/// median splits along the widest axis, searched with incremental distances
/// to the cells, Arya & Mount 1993); distances beyond `reach` are reported
/// as `reach`. Exact: the same value as a brute-force search clamped to
/// `reach`. A query remembers its few nearest points; after a small move it
/// is answered from them alone when no other point can have come nearer.
class NearestPoints {
 public:
  static constexpr int kKept = 8;  ///< nearest points a query remembers
  /// What one query (a vertex) keeps from its last search.
  struct Memo {
    Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< where it was searched
    int kept[kKept] = {};  ///< its nearest points then (places in the tree), nearest first
    int count = 0;         ///< how many of kept[] are set (those within the search radius)
    double others = -1;    ///< every other point was at least this far from `at` (< 0: no search yet)
  };
  /// The rows `use` of `P` are the point set; distances beyond `reach` (mm,
  /// > 0) are reported as `reach`.
  NearestPoints(const Points& P, std::vector<Eigen::Index> use, double reach)
      : reach_(reach), radius_(kRadiusFactor * reach), idx_(std::move(use)), axis_(idx_.size(), 0) {
    if (idx_.empty()) return;
    lo_ = hi_ = P.row(idx_.front()).transpose();
    for (Eigen::Index q : idx_) {
      lo_ = lo_.cwiseMin(P.row(q).transpose());
      hi_ = hi_.cwiseMax(P.row(q).transpose());
    }
    build(P, 0, static_cast<int>(idx_.size()));
    pts_.reserve(idx_.size());
    for (Eigen::Index q : idx_) pts_.push_back(P.row(q).transpose());
  }
  /// The distance from `x` to the nearest point, clamped to `reach`; `memo`
  /// is this query's (start from a default Memo; keep it between calls).
  double distance(const Eigen::Vector3d& x, Memo& memo) const {
    const double clamp = reach_ * reach_;
    if (idx_.empty() || !x.allFinite()) return std::sqrt(clamp);
    if (memo.others >= 0) {
      // Every point not kept was at least `others` from where the query
      // was searched, so at least others - moved from x (the triangle
      // inequality): if a kept point is nearer than that, the nearest is
      // one of the kept.
      const double reach_now = memo.others - (x - memo.at).norm() - kSlackMm;
      double d2 = clamp;
      for (int k = 0; k < memo.count; ++k) d2 = std::min(d2, (pts_[static_cast<size_t>(memo.kept[k])] - x).squaredNorm());
      if (reach_now > 0 && d2 < reach_now * reach_now) return std::sqrt(d2);
    }
    Nearest best;
    std::fill(best.d2, best.d2 + kKept + 1, radius_ * radius_);
    Eigen::Vector3d off = (lo_ - x).cwiseMax(x - hi_).cwiseMax(0.0);
    if (!prunes(off.squaredNorm(), best.d2[kKept])) search(0, static_cast<int>(idx_.size()), x, off, off.squaredNorm(), best);
    memo.at = x;
    memo.count = best.count;
    std::copy(best.at, best.at + best.count, memo.kept);
    memo.others = std::sqrt(best.d2[best.count]);
    return std::sqrt(std::min(clamp, best.d2[0]));
  }

 private:
  static constexpr int kLeaf = 8;
  /// Searches reach further than asked, so that a query beyond reach that
  /// moves a little is still known to be beyond it.
  static constexpr double kRadiusFactor = 1.25;
  /// Covers rounding in the memo's triangle inequality (mm).
  static constexpr double kSlackMm = 1e-9;
  /// The kKept + 1 smallest squared distances found so far, ascending, and
  /// the places of the first kKept.
  struct Nearest {
    double d2[kKept + 1];
    int at[kKept];
    int count = 0;  // how many points were found within the radius (at most kKept)
  };
  /// A cell at least sqrt(lower) away cannot hold a point nearer than
  /// sqrt(best). The margin covers rounding: lower and a point's distance
  /// are summed in different orders, and a pruned point must never have
  /// been one of the (bit-exact) nearest.
  static bool prunes(double lower, double best) { return lower > best * (1 + 1e-12); }
  void build(const Points& P, int b, int e) {
    if (e - b <= kLeaf) return;
    Eigen::Vector3d lo = P.row(idx_[static_cast<size_t>(b)]).transpose(), hi = lo;
    for (int k = b; k < e; ++k) {
      lo = lo.cwiseMin(P.row(idx_[static_cast<size_t>(k)]).transpose());
      hi = hi.cwiseMax(P.row(idx_[static_cast<size_t>(k)]).transpose());
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int m = (b + e) / 2;
    std::nth_element(idx_.begin() + b, idx_.begin() + m, idx_.begin() + e,
                     [&](Eigen::Index p, Eigen::Index q) { return P(p, axis) < P(q, axis); });
    axis_[static_cast<size_t>(m)] = static_cast<signed char>(axis);
    build(P, b, m);
    build(P, m + 1, e);
  }
  void consider(int k, const Eigen::Vector3d& x, Nearest& best) const {
    const double d2 = (pts_[static_cast<size_t>(k)] - x).squaredNorm();
    if (!(d2 < best.d2[kKept])) return;
    // Insertion into the sorted list; the (kKept + 1)-th is kept as a distance only.
    int j = kKept;
    while (j > 0 && d2 < best.d2[j - 1]) {
      best.d2[j] = best.d2[j - 1];
      if (j < kKept) best.at[j] = best.at[j - 1];
      --j;
    }
    best.d2[j] = d2;
    if (j < kKept) best.at[j] = k;
    best.count = std::min(kKept, best.count + 1);
  }
  /// Searches idx_[b, e), a cell at least sqrt(lower) from x (off: per axis).
  void search(int b, int e, const Eigen::Vector3d& x, Eigen::Vector3d& off, double lower, Nearest& best) const {
    if (e - b <= kLeaf) {
      for (int k = b; k < e; ++k) consider(k, x, best);
      return;
    }
    const int m = (b + e) / 2;
    consider(m, x, best);
    // [b, m) lie at or below the split, (m, e) at or above: the near side
    // first, then the far one if its cell can still hold one of the nearest.
    const int axis = axis_[static_cast<size_t>(m)];
    const double diff = x(axis) - pts_[static_cast<size_t>(m)](axis);
    const int near_b = diff < 0 ? b : m + 1, near_e = diff < 0 ? m : e;
    const int far_b = diff < 0 ? m + 1 : b, far_e = diff < 0 ? e : m;
    search(near_b, near_e, x, off, lower, best);
    const double old = off(axis);
    const double far_lower = lower - old * old + diff * diff;
    if (prunes(far_lower, best.d2[kKept])) return;
    off(axis) = std::abs(diff);
    search(far_b, far_e, x, off, far_lower, best);
    off(axis) = old;
  }
  double reach_, radius_;
  std::vector<Eigen::Index> idx_;
  std::vector<signed char> axis_;
  std::vector<Eigen::Vector3d> pts_;  // the points in idx_'s (the tree's) order
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();  // the points' bounding box
};

}  // namespace vspring::detail
