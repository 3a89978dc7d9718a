// Judging conflicts, and the report's set-aside and not-reached stretches
// (vspring/fit_internal.h, judge.cpp; docs/method.md, "Robust weights and
// conflicts").
#include "vspring/fit_internal.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <set>

namespace vspring::detail {
namespace {
/// At most this many conflicts are judged per round (each costs a base-level fit).
constexpr int kMaxJudgedConflicts = 6;
/// Outer steps of a judging fit (from a template placed on what the others drew).
constexpr int kJudgeSteps = 12;
/// A sample whose weight is below this counts as set aside in the report.
constexpr double kSetAsideReportWeight = 0.5;
/// A stretch further from the surface than max(this, kFarSigmas sigma) is
/// named in the report (set aside or not reached).
constexpr double kFarFloorMm = 2.0;
constexpr double kFarSigmas = 4.0;
}  // namespace

void sample_residuals(const QuadMesh& m, const Problem& pb, detail::Assignment& asg, Eigen::VectorXd& signed_dist,
                      Eigen::VectorXd& dist, Points& normals) {
  detail::Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(m.V.rows()));
  detail::retriangulate(m, topo);
  detail::reassign(m, topo, pb.Q, asg);  // the caller's assignment is that of the last step
  const Points N = vertex_normals(m);
  signed_dist.resize(pb.Q.rows());
  dist.resize(pb.Q.rows());
  normals.resize(pb.Q.rows(), 3);
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q) {
    const int t = asg.tri[static_cast<size_t>(q)];
    const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
    Eigen::Vector3d foot = Eigen::Vector3d::Zero(), nf = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      foot += b(k) * m.V.row(topo.T(t, k)).transpose();
      nf += b(k) * N.row(topo.T(t, k)).transpose();
    }
    const Eigen::Vector3d e = pb.Q.row(q).transpose() - foot;
    dist(q) = e.norm();
    signed_dist(q) = nf.norm() > 1e-12 ? e.dot(nf.normalized()) : dist(q);
    normals.row(q) = nf.norm() > 1e-12 ? nf.normalized().transpose() : Eigen::RowVector3d(0, 0, 1);
  }
}

bool judge_conflicts(const QuadMesh& m, Problem& pb, SolveState& st, const FitOptions& o) {
  Eigen::VectorXd signed_dist, dist;
  Points normals;
  detail::Assignment asg = st.asg;
  sample_residuals(m, pb, asg, signed_dist, dist, normals);
  const Eigen::VectorXd weight = st.rho.cwiseProduct(pb.set_aside);
  const detail::ConflictInput ci{pb.Q, pb.samples, signed_dist, weight, normals, pb.contour_sigma, pb.ids, o.consensus_window_mm,
                                 o.robust_scale_mm, false};
  const std::vector<detail::CrossingConflict> found = detail::find_crossing_conflicts(ci);
  bool changed = false;
  int judged = 0;
  for (const detail::CrossingConflict& cc : found) {
    if (pb.set_aside(cc.sample_a) < 1 || pb.set_aside(cc.sample_b) < 1) continue;  // already decided there
    if (++judged > kMaxJudgedConflicts) break;
    const size_t a = static_cast<size_t>(cc.conflict.index_a), b = static_cast<size_t>(cc.conflict.index_b);
    Problem without = pb;
    for (size_t c : {a, b})
      for (int q = pb.samples.offsets[c]; q < pb.samples.offsets[c + 1]; ++q) without.data_weight(q) = 0;
    // From a template placed on what the others drew: started from the
    // current surface, the judging fit would keep a bulge the surface had
    // followed (nothing there pulls it back) and judge nothing.
    SolveState sj = st;
    sj.gnc = kRobustStartFactor;
    sj.rho.setOnes();
    QuadMesh mj = cold_start(without, sj, o, true, 1.0, nullptr);
    solve_level(mj, without, sj, o, true, 10 * o.tolerance_mm, kJudgeSteps, 0, 1);
    Eigen::VectorXd rj, dj;
    Points nj;
    detail::Assignment aj = sj.asg;
    sample_residuals(mj, pb, aj, rj, dj, nj);
    const bool a_loses = std::abs(rj(cc.sample_a)) > std::abs(rj(cc.sample_b));
    const size_t loser = a_loses ? a : b;
    const int k = a_loses ? cc.sample_a : cc.sample_b;
    const double thr = std::max(o.robust_scale_mm, detail::kConflictSigmas * std::hypot(pb.contour_sigma[a], pb.contour_sigma[b]));
    // Neither is clearly off the others' surface: the loser must be further
    // from it than its own noise allows; its stretch is then the run around
    // the crossing that stays more than half the pair's threshold away.
    if (std::abs(rj(k)) <= detail::off_surface_threshold(pb.contour_sigma[loser], o.robust_scale_mm)) continue;
    const auto [lo, hi] = detail::run_around(pb.samples, loser, k, [&](int q) { return std::abs(rj(q)) > 0.5 * thr; });
    const int o0 = pb.samples.offsets[loser], o1 = pb.samples.offsets[loser + 1];
    for (int q = lo;; q = q + 1 < o1 ? q + 1 : o0) {
      if (pb.set_aside(q) > kSetAsideWeight) changed = true;
      pb.set_aside(q) = kSetAsideWeight;
      if (q == hi) break;
    }
  }
  return changed;
}

namespace {

/// Runs of consecutive drawn points of one contour for which `in` holds,
/// [first, last] (0-based); a closed contour's run may wrap (first > last).
template <class Pred>
std::vector<std::pair<int, int>> runs_of(int n, bool closed, Pred in) {
  std::vector<std::pair<int, int>> out;
  for (int k = 0; k < n; ++k) {
    if (!in(k)) continue;
    const int first = k;
    while (k + 1 < n && in(k + 1)) ++k;
    out.push_back({first, k});
  }
  // A closed contour's first and last runs are one if they meet at its ends.
  if (closed && out.size() > 1 && out.front().first == 0 && out.back().second == n - 1) {
    out.front().first = out.back().first;
    out.pop_back();
  }
  return out;
}

/// Distance of contour c's drawn points (canonical frame) to the mesh: the
/// local closest-point search, started from the nearest vertex of the
/// sample nearest along the arc (the samples' assignment `asg`), instead of
/// a brute-force nearest vertex (10 ms at 1,536 quads and 3,000 points).
std::vector<double> drawn_distances(const QuadMesh& m, const Topology& topo, const Problem& pb, size_t c, const Points& P,
                                    const Assignment& asg) {
  Assignment pa;
  for (int k : nearest_samples(pb.samples, c)) pa.hint.push_back(asg.hint[static_cast<size_t>(k)]);
  assign(m, topo, P, pa);
  std::vector<double> d(static_cast<size_t>(P.rows()));
  for (Eigen::Index p = 0; p < P.rows(); ++p) {
    const int t = pa.tri[static_cast<size_t>(p)];
    const Eigen::Vector3d& w = pa.bary[static_cast<size_t>(p)];
    Eigen::Vector3d foot = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) foot += w(j) * m.V.row(topo.T(t, j)).transpose();
    d[static_cast<size_t>(p)] = (P.row(p).transpose() - foot).norm();
  }
  return d;
}

bool in_run(int p, const std::pair<int, int>& r) { return r.first <= r.second ? p >= r.first && p <= r.second : p >= r.first || p <= r.second; }

}  // namespace

void summarise_stretches(const Problem& pb, const std::vector<Contour>& contours, const QuadMesh& m, const Assignment& asg,
                         const FitOptions& o, FitReport& rep) {
  const Samples& S = pb.samples;
  const size_t nc = contours.size();
  Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(m.V.rows()));
  retriangulate(m, topo);
  const double edge_mm = mean_edge_length(m, topo.adj);
  // Who disagrees with whom, where (as mark_contested found it).
  const std::vector<CrossingGap>& disagreements = pb.contradictions;
  for (size_t c = 0; c < nc; ++c) {
    const int n = static_cast<int>(contours[c].points.rows());
    if (n == 0) continue;
    // The points as drawn, in the fit's frame, and their distance to the surface.
    const std::vector<double> d = drawn_distances(m, topo, pb, c, to_local(contours[c].points, pb), asg);
    const std::vector<double>& w = rep.point_weights[c];
    const double far = std::max(kFarFloorMm, kFarSigmas * pb.contour_sigma[c]);
    const auto low = [&](int p) { return w[static_cast<size_t>(p)] < kSetAsideReportWeight; };
    const auto off = [&](int p) { return d[static_cast<size_t>(p)] > far && !low(p); };
    const std::vector<double>& ia = S.input_arc[c];
    // Where a stretch is and how far its points are from the surface.
    const auto place = [&](auto& e, const std::pair<int, int>& r) {
      e.contour = pb.ids[c];
      e.index = static_cast<int>(c);
      e.first_point = r.first;
      e.last_point = r.second;
      for (int p = 0; p < n; ++p)
        if (in_run(p, r)) e.distance_mm = std::max(e.distance_mm, d[static_cast<size_t>(p)]);
    };
    for (const auto& r : runs_of(n, contours[c].closed, low)) {
      SetAside a;
      place(a, r);
      std::set<int> against;
      // A crossing counts for the stretch if it lies within the contested
      // arc of one of its points.
      const auto near_run = [&](int sample) {
        const double at = S.arc[static_cast<size_t>(sample)];
        for (int p = 0; p < n; ++p)
          if (in_run(p, r) && std::abs(ia[static_cast<size_t>(p)] - at) <= kContestArcMm) return true;
        return false;
      };
      for (const CrossingGap& x : disagreements) {
        if (static_cast<size_t>(x.a) == c && near_run(x.sample_a)) {
          against.insert(pb.ids[static_cast<size_t>(x.b)]);
          a.max_gap_mm = std::max(a.max_gap_mm, x.gap_mm);
        } else if (static_cast<size_t>(x.b) == c && near_run(x.sample_b)) {
          against.insert(pb.ids[static_cast<size_t>(x.a)]);
          a.max_gap_mm = std::max(a.max_gap_mm, x.gap_mm);
        }
      }
      for (const Conflict& k : rep.conflicts)
        if (k.downweighted_index == static_cast<int>(c) && (in_run(k.first_point, r) || in_run(k.last_point, r))) {
          against.insert(k.downweighted == k.contour_a ? k.contour_b : k.contour_a);
          a.max_gap_mm = std::max(a.max_gap_mm, k.gap_mm);
        }
      a.against.assign(against.begin(), against.end());
      rep.set_aside.push_back(a);
    }
    for (const auto& r : runs_of(n, contours[c].closed, off)) {
      NotReached u;
      place(u, r);
      // The template's quads are about edge_mm across; a bend sharper than
      // they allow, or a bulge narrower than a few of them, is cut.
      if (o.levels < 3) {
        u.suggested_levels = o.levels + 1;
        u.cause = "the template cannot bend that far at this resolution (edges about " + fmt(edge_mm) +
                  " mm); a finer surface (levels " + std::to_string(o.levels + 1) + ") may reach it";
      } else {
        u.cause = "the template cannot bend that far even at the finest level (edges about " + fmt(edge_mm) +
                  " mm): the stretch bends more sharply than a smooth surface through the other contours allows";
      }
      rep.not_reached.push_back(u);
    }
  }
  std::sort(rep.set_aside.begin(), rep.set_aside.end(),
            [](const SetAside& x, const SetAside& y) { return x.max_gap_mm > y.max_gap_mm; });
  std::sort(rep.not_reached.begin(), rep.not_reached.end(),
            [](const NotReached& x, const NotReached& y) { return x.distance_mm > y.distance_mm; });
  for (const SetAside& a : rep.set_aside) {
    std::string ids;
    for (size_t k = 0; k < a.against.size(); ++k) ids += (k ? ", " : "") + std::to_string(a.against[k]);
    rep.warnings.push_back("contour " + std::to_string(a.contour) + ", points " + std::to_string(a.first_point + 1) + "-" +
                           std::to_string(a.last_point + 1) + ", counts less: it disagrees with " +
                           std::to_string(a.against.size()) + (a.against.size() == 1 ? " contour" : " contours") +
                           (ids.empty() ? "" : " (" + ids + ")") + " by up to " + fmt(a.max_gap_mm) + " mm");
  }
  for (const NotReached& n : rep.not_reached)
    rep.warnings.push_back("contour " + std::to_string(n.contour) + ", points " + std::to_string(n.first_point + 1) + "-" +
                           std::to_string(n.last_point + 1) + ", not reached: the surface passes up to " + fmt(n.distance_mm) +
                           " mm from it; " + n.cause);
}

}  // namespace vspring::detail
