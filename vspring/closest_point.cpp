// Closest points of contour samples on the fitted mesh (vspring/closest_point.h).
#include "vspring/closest_point.h"

#include <limits>

namespace vspring::detail {
namespace {
/// Whether a surface point (triangle t, barycentric b) lies on the rim of
/// vertex v's star, i.e. has zero weight at v.
bool on_rim(int t, const Eigen::Vector3d& b, int v, const Topology& topo) {
  for (int k = 0; k < 3; ++k)
    if (topo.T(t, k) == v) return b(k) <= 1e-12;
  return true;
}

}  // namespace

Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}


/// Fills topo's vertex -> incident triangle lists from topo.T.
void index_vertex_triangles(Topology& topo, int nv) {
  topo.vt_offsets.assign(static_cast<size_t>(nv) + 1, 0);
  for (Eigen::Index t = 0; t < topo.T.rows(); ++t)
    for (int k = 0; k < 3; ++k) ++topo.vt_offsets[static_cast<size_t>(topo.T(t, k)) + 1];
  for (int v = 0; v < nv; ++v) topo.vt_offsets[static_cast<size_t>(v) + 1] += topo.vt_offsets[static_cast<size_t>(v)];
  topo.vt.assign(static_cast<size_t>(topo.vt_offsets.back()), 0);
  std::vector<int> fill(topo.vt_offsets.begin(), topo.vt_offsets.end() - 1);
  for (Eigen::Index t = 0; t < topo.T.rows(); ++t)
    for (int k = 0; k < 3; ++k) topo.vt[static_cast<size_t>(fill[static_cast<size_t>(topo.T(t, k))]++)] = static_cast<int>(t);
}

/// Triangulates along the shorter diagonal, with hysteresis: a quad keeps
/// its diagonal until the other one is 5 % shorter, so that near-square quads
/// do not flip back and forth between re-assignments (a limit cycle that
/// would stop the iteration from converging).
void retriangulate(const QuadMesh& m, Topology& topo) {
  const Eigen::Index nf = m.F.rows();
  if (topo.diag.size() != static_cast<size_t>(nf)) topo.diag.assign(static_cast<size_t>(nf), -1);
  topo.T.resize(2 * nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto q = m.F.row(f);
    const double d02 = (m.V.row(q(0)) - m.V.row(q(2))).squaredNorm();
    const double d13 = (m.V.row(q(1)) - m.V.row(q(3))).squaredNorm();
    signed char& d = topo.diag[static_cast<size_t>(f)];
    if (d < 0) d = d02 <= d13 ? 0 : 1;
    else if (d == 0 && d13 < 0.9025 * d02) d = 1;  // 0.95^2
    else if (d == 1 && d02 < 0.9025 * d13) d = 0;
    if (d == 0) {
      topo.T.row(2 * f) << q(0), q(1), q(2);
      topo.T.row(2 * f + 1) << q(0), q(2), q(3);
    } else {
      topo.T.row(2 * f) << q(0), q(1), q(3);
      topo.T.row(2 * f + 1) << q(1), q(2), q(3);
    }
  }
  index_vertex_triangles(topo, static_cast<int>(m.V.rows()));
}


void nearest_vertices_brute(const Points& V, const Points& Q, std::vector<int>& hint) {
  hint.resize(static_cast<size_t>(Q.rows()));
  for (Eigen::Index q = 0; q < Q.rows(); ++q) {
    Eigen::Index best;
    (V.rowwise() - Q.row(q)).rowwise().squaredNorm().minCoeff(&best);
    hint[static_cast<size_t>(q)] = static_cast<int>(best);
  }
}


namespace {

/// assign() for one point q.
void assign_point(const QuadMesh& m, const Topology& topo, const Points& Q, Eigen::Index q, Assignment& a) {
  const Eigen::Vector3d p = Q.row(q).transpose();
  int v = a.hint[static_cast<size_t>(q)];
  double dv = (m.V.row(v).transpose() - p).squaredNorm();
  for (int step = 0; step < 100000; ++step) {
    int best = v;
    for (int k = topo.adj.offsets[static_cast<size_t>(v)]; k < topo.adj.offsets[static_cast<size_t>(v) + 1]; ++k) {
      const int u = topo.adj.neighbors[static_cast<size_t>(k)];
      const double du = (m.V.row(u).transpose() - p).squaredNorm();
      if (du < dv) { dv = du; best = u; }
    }
    if (best == v) break;
    v = best;
  }
  a.hint[static_cast<size_t>(q)] = v;
  int second = -1;
  double d2 = std::numeric_limits<double>::infinity();
  for (int k = topo.adj.offsets[static_cast<size_t>(v)]; k < topo.adj.offsets[static_cast<size_t>(v) + 1]; ++k) {
    const int u = topo.adj.neighbors[static_cast<size_t>(k)];
    const double du = (m.V.row(u).transpose() - p).squaredNorm();
    if (du < d2) { d2 = du; second = u; }
  }
  double best_d = std::numeric_limits<double>::infinity();
  int best_t = -1;
  Eigen::Vector3d best_b(1, 0, 0);
  for (int w : {v, second}) {
    // The star of the nearest vertex holds the nearest surface point unless
    // that point lies on the star's rim; only then look one step further.
    if (w < 0 || (w == second && best_t >= 0 && !on_rim(best_t, best_b, v, topo))) continue;
    for (int k = topo.vt_offsets[static_cast<size_t>(w)]; k < topo.vt_offsets[static_cast<size_t>(w) + 1]; ++k) {
      const int t = topo.vt[static_cast<size_t>(k)];
      const Eigen::Vector3d A = m.V.row(topo.T(t, 0)).transpose(), B = m.V.row(topo.T(t, 1)).transpose(),
                            C = m.V.row(topo.T(t, 2)).transpose();
      const Eigen::Vector3d b = closest_barycentric(p, A, B, C);
      const double d = (b(0) * A + b(1) * B + b(2) * C - p).squaredNorm();
      if (d < best_d) { best_d = d; best_t = t; best_b = b; }
    }
  }
  a.tri[static_cast<size_t>(q)] = best_t;
  a.bary[static_cast<size_t>(q)] = best_b;
}

}  // namespace

/// Local search: walk from the hint to the nearest vertex (greedy descent on
/// the edge graph), then test the triangles around it and around its nearest
/// neighbour.
void assign(const QuadMesh& m, const Topology& topo, const Points& Q, Assignment& a) {
  const Eigen::Index np = Q.rows();
  a.tri.resize(static_cast<size_t>(np));
  a.bary.resize(static_cast<size_t>(np));
  for (Eigen::Index q = 0; q < np; ++q) assign_point(m, topo, Q, q, a);
}

void reassign(const QuadMesh& m, const Topology& topo, const Points& Q, Assignment& a) {
  const Eigen::Index np = Q.rows();
  if (a.tri.size() != static_cast<size_t>(np)) return assign(m, topo, Q, a);
  for (Eigen::Index q = 0; q < np; ++q) {
    const int t = a.tri[static_cast<size_t>(q)];
    if (t >= 0 && t < topo.T.rows()) {
      const Eigen::Vector3d A = m.V.row(topo.T(t, 0)).transpose(), B = m.V.row(topo.T(t, 1)).transpose(),
                            C = m.V.row(topo.T(t, 2)).transpose();
      const Eigen::Vector3d b = closest_barycentric(Q.row(q).transpose(), A, B, C);
      if (b.minCoeff() > 1e-9) {  // strictly inside: still its triangle
        a.bary[static_cast<size_t>(q)] = b;
        continue;
      }
    }
    assign_point(m, topo, Q, q, a);
  }
}

double mean_edge_length(const QuadMesh& m, const Adjacency& adj) {
  double sum = 0;
  long n = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int k = adj.offsets[static_cast<size_t>(v)]; k < adj.offsets[static_cast<size_t>(v) + 1]; ++k) {
      sum += (m.V.row(adj.neighbors[static_cast<size_t>(k)]) - m.V.row(v)).norm();
      ++n;
    }
  return n ? sum / static_cast<double>(n) : 1.0;
}

}  // namespace vspring::detail
