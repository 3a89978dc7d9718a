// V-Spring deformation (seed Sec. 2.2.3). The choices that make the printed
// equations sound are explained in docs/method.md; the comments here point
// to the equation each step implements.
#include "vspring/deform.h"

#include "vspring/errors.h"
#include "vspring/subdivision.h"
#include "vspring/template.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace vspring {
namespace {

constexpr double kAbsurdMm = 1e5;

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

void check_options(const FitOptions& o) {
  auto bad = [](const std::string& m) { throw InputError(InputProblem::BadOption, m); };
  if (o.resolution < 1 || o.resolution > 64) bad("resolution must be in [1, 64], got " + std::to_string(o.resolution));
  if (o.levels < 0 || o.levels > 3) bad("levels must be in [0, 3], got " + std::to_string(o.levels));
  auto in01 = [&](double v, const char* name) {
    if (!std::isfinite(v) || v < 0 || v > 1) bad(std::string(name) + " must be in [0, 1], got " + fmt(v));
  };
  in01(o.normal_spring, "normal_spring");
  in01(o.tangential_spring, "tangential_spring");
  in01(o.external_spring, "external_spring");
  if (!(o.sample_spacing_mm > 0) || !std::isfinite(o.sample_spacing_mm)) bad("sample_spacing_mm must be > 0, got " + fmt(o.sample_spacing_mm));
  if (!(o.tolerance_mm > 0) || !std::isfinite(o.tolerance_mm)) bad("tolerance_mm must be > 0, got " + fmt(o.tolerance_mm));
  if (o.max_iterations < 1) bad("max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
  if (!(o.robust_scale_mm > 0) || !std::isfinite(o.robust_scale_mm)) bad("robust_scale_mm must be > 0, got " + fmt(o.robust_scale_mm));
}

// ---------------------------------------------------------------- geometry

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
/// Detection 5.1.5); returns barycentric weights of a, b, c.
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

/// A mesh prepared for closest-point queries: its shorter-diagonal
/// triangulation and vertex -> incident triangle lists.
struct Topology {
  Adjacency adj;                  // quad-edge one-rings
  Triangles T;                    // current triangulation
  std::vector<int> vt_offsets, vt;  // vertex -> triangles
  std::vector<signed char> diag;    // per quad: 0 = split along 0-2, 1 = along 1-3
};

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

/// Where each contour point sits on the surface: triangle and barycentric
/// weights of its nearest surface point, and the nearest vertex (the start
/// of the next local search).
struct Assignment {
  std::vector<int> tri;
  std::vector<Eigen::Vector3d> bary;
  std::vector<int> hint;
};

void nearest_vertices_brute(const Points& V, const Points& Q, std::vector<int>& hint) {
  hint.resize(static_cast<size_t>(Q.rows()));
  for (Eigen::Index q = 0; q < Q.rows(); ++q) {
    Eigen::Index best;
    (V.rowwise() - Q.row(q)).rowwise().squaredNorm().minCoeff(&best);
    hint[static_cast<size_t>(q)] = static_cast<int>(best);
  }
}

/// Whether a surface point (triangle t, barycentric b) lies on the rim of
/// vertex v's star, i.e. has zero weight at v.
bool on_rim(int t, const Eigen::Vector3d& b, int v, const Topology& topo) {
  for (int k = 0; k < 3; ++k)
    if (topo.T(t, k) == v) return b(k) <= 1e-12;
  return true;
}

/// Local search: walk from the hint to the nearest vertex (greedy descent on
/// the edge graph), then test the triangles around it and around its nearest
/// neighbour.
void assign(const QuadMesh& m, const Topology& topo, const Points& Q, Assignment& a) {
  const Eigen::Index np = Q.rows();
  a.tri.resize(static_cast<size_t>(np));
  a.bary.resize(static_cast<size_t>(np));
  for (Eigen::Index q = 0; q < np; ++q) {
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

// ------------------------------------------------------------ the problem

/// The contour samples in a canonical frame (origin at the initial
/// ellipsoid's centre, axes along its principal axes): the whole fit runs
/// there, so that a rigid motion of the input moves the result with it
/// exactly, up to rounding.
struct Problem {
  Points Q;                 // #P by 3, canonical frame
  Eigen::Matrix3d R;        // world = R * local + t
  Eigen::Vector3d t;
  EllipsoidFrame local_frame;  // initial ellipsoid in the canonical frame
  std::vector<int> contour_of;     // #P: which input contour each sample came from
  int num_contours = 0;
  Eigen::VectorXd contour_weight;  // #P: consensus weight of the sample's contour, (0, 1]
  std::vector<double> contour_weights;  // per input contour
  std::vector<std::string> warnings;
};

Points to_world(const Points& local, const Problem& pb) { return (local * pb.R.transpose()).rowwise() + pb.t.transpose(); }
Points to_local(const Points& world, const Problem& pb) { return (world.rowwise() - pb.t.transpose()) * pb.R; }

QuadMesh to_world(const QuadMesh& m, const Problem& pb) { return {to_world(m.V, pb), m.F}; }

/// Consensus between crossing contours (docs/method.md, "Messy input").
/// Two contours drawn on intersecting planes both cross the planes' common
/// line, and where both cover that stretch of boundary they must cross it at
/// the same points. For every contour we collect the gaps between its
/// crossings and the nearest crossing of each other contour (gaps up to
/// `window_mm`, beyond which the two partial stretches do not cover the same
/// place); a contour whose median gap is large disagrees with most of the
/// contours that cross it. Its weight is the squared Cauchy weight of that
/// median (1 / (1 + (gap/scale)^2)^2).
/// Contours with no measurable crossings (or not planar) keep weight 1.
std::vector<double> crossing_consensus(const std::vector<Points>& parts, const std::vector<bool>& closed, double scale_mm,
                                       double window_mm) {
  const size_t nc = parts.size();
  struct PlaneFit { Eigen::Vector3d c, n; bool ok = false; };
  std::vector<PlaneFit> planes(nc);
  for (size_t i = 0; i < nc; ++i) {
    const Points& P = parts[i];
    if (P.rows() < 3) continue;
    const Eigen::RowVector3d c = P.colwise().mean();
    const Points X = P.rowwise() - c;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(X.transpose() * X);
    const Eigen::Vector3d ev = eig.eigenvalues();
    if (ev(1) <= 1e-6 * ev(2)) continue;  // a straight stroke: no plane
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    if ((X * n).cwiseAbs().maxCoeff() > 0.5) continue;  // not drawn on one slice
    planes[i] = {c.transpose(), n, true};
  }
  auto crossings = [&](size_t a, size_t b) {  // where contour a crosses plane b
    std::vector<Eigen::Vector3d> out;
    const Points& P = parts[a];
    const Eigen::Index n = P.rows(), segs = closed[a] ? n : n - 1;
    for (Eigen::Index k = 0; k < segs; ++k) {
      const Eigen::Vector3d p0 = P.row(k).transpose(), p1 = P.row((k + 1) % n).transpose();
      const double s0 = (p0 - planes[b].c).dot(planes[b].n), s1 = (p1 - planes[b].c).dot(planes[b].n);
      if ((s0 < 0) != (s1 < 0) && s0 != s1) out.push_back(p0 + (s0 / (s0 - s1)) * (p1 - p0));
    }
    return out;
  };
  struct Gap { double d; size_t partner; };
  std::vector<std::vector<Gap>> gaps(nc);
  for (size_t a = 0; a < nc; ++a) {
    if (!planes[a].ok) continue;
    for (size_t b = a + 1; b < nc; ++b) {
      if (!planes[b].ok || std::abs(planes[a].n.dot(planes[b].n)) > 0.97) continue;  // (near-)parallel slices never cross
      const auto xa = crossings(a, b), xb = crossings(b, a);
      auto collect = [&](const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to, size_t owner,
                         size_t partner) {
        for (const auto& p : from) {
          double best = std::numeric_limits<double>::infinity();
          for (const auto& q : to) best = std::min(best, (p - q).norm());
          if (best < window_mm) gaps[owner].push_back({best, partner});
        }
      };
      collect(xa, xb, a, b);
      collect(xb, xa, b, a);
    }
  }
  // Weighted median of the gaps, each gap weighted by the partner's current
  // weight, iterated: a gap to a contour already found to disagree with the
  // rest does not count against the contours it crosses.
  std::vector<double> w(nc, 1.0);
  for (int round = 0; round < 4; ++round) {
    std::vector<double> next(nc, 1.0);
    for (size_t i = 0; i < nc; ++i) {
      std::vector<Gap> g = gaps[i];
      if (g.size() < 2) continue;
      std::sort(g.begin(), g.end(), [](const Gap& x, const Gap& y) { return x.d < y.d; });
      double total = 0;
      for (const Gap& x : g) total += w[x.partner];
      double acc = 0, med = g.back().d;
      for (const Gap& x : g) {
        acc += w[x.partner];
        if (acc >= 0.5 * total) { med = x.d; break; }
      }
      const double c = 1.0 / (1.0 + (med / scale_mm) * (med / scale_mm));
      next[i] = c * c;  // squared Cauchy: a clear outlier all but drops out
    }
    w = next;
  }
  return w;
}

Problem make_problem(const std::vector<Contour>& contours, const FitOptions& o) {
  Problem pb;
  pb.warnings = check_contours(contours);
  std::vector<Points> parts;
  Eigen::Index total = 0;
  for (const Contour& c : contours) {
    parts.push_back(resample_polyline(c.points, c.closed, o.sample_spacing_mm));
    pb.contour_of.insert(pb.contour_of.end(), static_cast<size_t>(parts.back().rows()), static_cast<int>(parts.size()) - 1);
    total += parts.back().rows();
  }
  pb.num_contours = static_cast<int>(contours.size());
  pb.contour_weight = Eigen::VectorXd::Ones(total);
  if (o.robust) {
    std::vector<bool> closed;
    for (const Contour& c : contours) closed.push_back(c.closed);
    const std::vector<double> w = crossing_consensus(parts, closed, o.robust_scale_mm, o.consensus_window_mm);
    for (Eigen::Index q = 0; q < total; ++q) pb.contour_weight(q) = w[static_cast<size_t>(pb.contour_of[static_cast<size_t>(q)])];
    pb.contour_weights = w;
  }
  Points all(total, 3);
  Eigen::Index row = 0;
  for (const Points& p : parts) {
    all.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  const EllipsoidFrame world_frame = initial_frame(all);
  pb.R = world_frame.axes;
  pb.t = world_frame.center;
  pb.Q = to_local(all, pb);
  pb.local_frame.radii = world_frame.radii;
  return pb;
}

// ------------------------------------------------------------- iterations

struct LevelStats {
  int iterations = 0;
  bool converged = false;
};

/// Runs Eq. 8 iterations on `m` (canonical frame) until the largest vertex
/// move is below `tol` or `max_iter` is reached.
LevelStats deform(QuadMesh& m, const Problem& pb, Assignment& asg, const FitOptions& o, bool robust, double tol,
                  int max_iter, int level, int iteration_offset) {
  const Eigen::Index nv = m.V.rows();
  Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(nv));
  retriangulate(m, topo);
  assign(m, topo, pb.Q, asg);
  const double edge = mean_edge_length(m, topo.adj);
  // Confidence of the contour springs at a vertex: W / (W + W0), W the sum of
  // the hat weights of its points. W0 = half a point at full weight.
  const double W0 = 0.5;
  const double alpha = o.normal_spring, beta = o.tangential_spring, gamma = o.external_spring;
  const double inv_s2 = 1.0 / (o.robust_scale_mm * o.robust_scale_mm);
  const bool laplacian = o.smoothing == Smoothing::Laplacian;

  Points N(nv, 3), move(nv, 3);
  Eigen::VectorXd S(nv), W(nv);
  double drift = 0;  // largest move since the last re-assignment
  // The first call of a fit (iterations are counted across levels): the
  // placed template M0 as iteration 0, e.g. for the studio's M0 -> Mf replay.
  if (o.observer && iteration_offset == 0 && !o.observer(level, 0, to_world(m, pb))) throw Cancelled();
  LevelStats st;
  for (int it = 1; it <= max_iter; ++it) {
    N = vertex_normals(m);
    // Eqs. 5–7: contour springs along the normal. Each contour point belongs
    // to the triangle holding its nearest surface point; it pulls that
    // triangle's vertices with hat (barycentric) weights, so the pull fades
    // with tangential distance and no point pulls a vertex it is not near.
    S.setZero();
    W.setZero();
    for (Eigen::Index q = 0; q < pb.Q.rows(); ++q) {
      const int t = asg.tri[static_cast<size_t>(q)];
      const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
      const int i0 = topo.T(t, 0), i1 = topo.T(t, 1), i2 = topo.T(t, 2);
      const Eigen::Vector3d foot = b(0) * m.V.row(i0).transpose() + b(1) * m.V.row(i1).transpose() + b(2) * m.V.row(i2).transpose();
      const Eigen::Vector3d d = pb.Q.row(q).transpose() - foot;
      double w = pb.contour_weight(q);
      if (robust) w /= 1.0 + d.squaredNorm() * inv_s2;  // Cauchy weight of the point's own residual
      for (int k = 0; k < 3; ++k) {
        const int i = topo.T(t, k);
        const double wk = w * b(k);
        S(i) += wk * d.dot(N.row(i).transpose());
        W(i) += wk;
      }
    }
    double max_move = 0;
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Eigen::Vector3d pi = m.V.row(i).transpose(), ni = N.row(i).transpose();
      double h_sum = 0, h_w = 0;
      Eigen::Vector3d lap = Eigen::Vector3d::Zero();
      const int k0 = topo.adj.offsets[static_cast<size_t>(i)], k1 = topo.adj.offsets[static_cast<size_t>(i) + 1];
      for (int k = k0; k < k1; ++k) {
        const int j = topo.adj.neighbors[static_cast<size_t>(k)];
        const Eigen::Vector3d e = m.V.row(j).transpose() - pi;
        const Eigen::Vector3d nj = N.row(j).transpose();
        const double len = e.norm();
        const double denom = 1.0 + ni.dot(nj);
        // Eq. 1: the move along n_i that puts p_i and p_j on one circle
        // tangent to n_i and n_j; 1/|p_j - p_i| is its weight (Eq. 2 as a
        // weighted average). Neighbours whose normals nearly oppose (a fold)
        // say nothing reliable and are skipped.
        if (len > 0 && denom > 0.2) {
          const double w = 1.0 / len;
          h_sum += w * e.dot(ni + nj) / denom;
          h_w += w;
        }
        lap += e;  // Eq. 3 before projection
      }
      const int m_i = k1 - k0;
      Eigen::Vector3d da = Eigen::Vector3d::Zero();
      Eigen::Vector3d db = Eigen::Vector3d::Zero();
      if (laplacian) {
        if (m_i > 0) da = lap / m_i;                         // baseline: plain umbrella Laplacian
      } else {
        if (h_w > 0) da = (h_sum / h_w) * ni;                // Eq. 2
        if (m_i > 0) db = (lap - lap.dot(ni) * ni) / m_i;    // Eqs. 3–4
      }
      Eigen::Vector3d dc = Eigen::Vector3d::Zero();
      if (W(i) > 0) dc = (S(i) / W(i)) * (W(i) / (W(i) + W0)) * ni;  // Eq. 6
      const Eigen::Vector3d delta = alpha * da + beta * db + gamma * dc;  // Eq. 8
      const Eigen::Vector3d& step = delta;
      move.row(i) = step.transpose();
      // Convergence is judged on the change of shape, the move along the
      // normal (the seed: "until the change of the mesh's shape becomes less
      // than a given threshold"); tangential sliding leaves the shape as is.
      max_move = std::max(max_move, std::abs(step.dot(ni)));
    }
    m.V += move;
    st.iterations = it;
    drift += max_move;
    if (o.observer && !o.observer(level, iteration_offset + it, to_world(m, pb))) throw Cancelled();
    if (max_move < tol) {
      st.converged = true;
      break;
    }
    if (drift > 0.2 * edge || it % 10 == 0) {
      retriangulate(m, topo);
      assign(m, topo, pb.Q, asg);
      drift = 0;
    }
  }
  return st;
}

/// Distance of every sample to the surface `m` (canonical frame), mm.
Eigen::VectorXd sample_distances(const QuadMesh& m, const Problem& pb, Assignment& asg) {
  Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(m.V.rows()));
  retriangulate(m, topo);
  assign(m, topo, pb.Q, asg);
  Eigen::VectorXd dist(pb.Q.rows());
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q) {
    const int t = asg.tri[static_cast<size_t>(q)];
    const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
    const Eigen::Vector3d foot = b(0) * m.V.row(topo.T(t, 0)).transpose() + b(1) * m.V.row(topo.T(t, 1)).transpose() +
                                 b(2) * m.V.row(topo.T(t, 2)).transpose();
    dist(q) = (pb.Q.row(q).transpose() - foot).norm();
  }
  return dist;
}

void residuals(const QuadMesh& m, const Problem& pb, Assignment& asg, FitReport& rep) {
  const Eigen::VectorXd dist = sample_distances(m, pb, asg);
  rep.residual_rms_mm = dist.size() ? std::sqrt(dist.squaredNorm() / static_cast<double>(dist.size())) : 0;
  rep.residual_max_mm = dist.size() ? dist.maxCoeff() : 0;
}

/// The whole fit from a start mesh at the base resolution (warm start) or,
/// if `start` is null, from the template with a coarse-to-fine warm-up.
FitResult run_fit(const std::vector<Contour>& contours, const FitOptions& o, const QuadMesh* warm_world) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options(o);
  Problem pb = make_problem(contours, o);
  FitResult res;
  FitReport& rep = res.report;
  rep.warnings = pb.warnings;
  rep.contour_points = static_cast<int>(pb.Q.rows());
  rep.contour_weights = pb.contour_weights.empty() ? std::vector<double>(contours.size(), 1.0) : pb.contour_weights;
  for (size_t c = 0; c < rep.contour_weights.size(); ++c)
    if (rep.contour_weights[c] < 0.5)
      rep.warnings.push_back("contour " + std::to_string(c) + " disagrees with the contours that cross it (weight " +
                             fmt(rep.contour_weights[c]) + "); it counts less in the fit");
  Assignment asg;
  QuadMesh m;
  int iter_total = 0;
  if (warm_world) {
    m = {to_local(warm_world->V, pb), warm_world->F};
    rep.warm_started = true;
  } else {
    // Coarse-to-fine warm-up: fit the template at n / 2^k first and prolong
    // by Catmull–Clark, whose connectivity at 2n is that of the n-template.
    int coarse = o.resolution;
    while (coarse % 2 == 0 && coarse > 2) coarse /= 2;
    m = place_on_frame(quad_sphere(coarse), pb.local_frame);
    nearest_vertices_brute(m.V, pb.Q, asg.hint);
    for (int r = coarse; r < o.resolution; r *= 2) {
      LevelStats s = deform(m, pb, asg, o, false, 10 * o.tolerance_mm, std::min(o.max_iterations, 150), -1, iter_total);
      iter_total += s.iterations;
      m = catmull_clark(m);
    }
  }
  if (asg.hint.size() != static_cast<size_t>(pb.Q.rows()) || warm_world) nearest_vertices_brute(m.V, pb.Q, asg.hint);
  LevelStats s = deform(m, pb, asg, o, o.robust, o.tolerance_mm, o.max_iterations, 0, iter_total);
  iter_total += s.iterations;
  rep.iterations_per_level.push_back(s.iterations);
  res.base_mesh = to_world(m, pb);
  for (int level = 1; level <= o.levels; ++level) {
    m = catmull_clark(m);
    s = deform(m, pb, asg, o, o.robust, o.tolerance_mm, o.max_iterations, level, iter_total);
    iter_total += s.iterations;
    rep.iterations_per_level.push_back(s.iterations);
  }
  rep.converged = s.converged;
  rep.iterations = iter_total;
  residuals(m, pb, asg, rep);
  res.mesh = to_world(m, pb);
  rep.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

// ------------------------------------------------------------- public API

std::vector<std::string> check_contours(const std::vector<Contour>& contours) {
  if (contours.size() < 2)
    throw InputError(InputProblem::TooFewContours,
                     "at least 2 contours are needed to fit a surface, got " + std::to_string(contours.size()));
  Eigen::Index total = 0;
  for (size_t c = 0; c < contours.size(); ++c) {
    const Points& P = contours[c].points;
    if (P.rows() < 2)
      throw InputError(InputProblem::TooFewPoints,
                       "contour " + std::to_string(c) + " has " + std::to_string(P.rows()) + " point(s); a contour needs at least 2",
                       static_cast<int>(c));
    for (Eigen::Index p = 0; p < P.rows(); ++p)
      for (int k = 0; k < 3; ++k) {
        const double x = P(p, k);
        if (!std::isfinite(x))
          throw InputError(InputProblem::NonFinite,
                           "contour " + std::to_string(c) + ", point " + std::to_string(p) + ": coordinate is not a finite number",
                           static_cast<int>(c), static_cast<int>(p));
        if (std::abs(x) > kAbsurdMm)
          throw InputError(InputProblem::Absurd,
                           "contour " + std::to_string(c) + ", point " + std::to_string(p) + ": coordinate " + fmt(x) +
                               " mm is beyond +-1e5 mm (wrong units?)",
                           static_cast<int>(c), static_cast<int>(p));
      }
    total += P.rows();
  }
  Points all(total, 3);
  Eigen::Index row = 0;
  for (const Contour& c : contours) {
    all.middleRows(row, c.points.rows()) = c.points;
    row += c.points.rows();
  }
  const Eigen::RowVector3d centroid = all.colwise().mean();
  const Points X = all.rowwise() - centroid;
  const double extent = X.rowwise().norm().maxCoeff();
  if (extent == 0) throw InputError(InputProblem::AllCollinear, "all contour points are at one position");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(X.transpose() * X);
  const Eigen::Vector3d e_line = eig.eigenvectors().col(2), e_normal = eig.eigenvectors().col(0);
  const double off_line = (X - (X * e_line) * e_line.transpose()).rowwise().norm().maxCoeff();
  if (off_line <= 1e-6 * extent) throw InputError(InputProblem::AllCollinear, "all contour points lie on one line");
  const double off_plane = (X * e_normal).cwiseAbs().maxCoeff();
  if (off_plane <= 1e-6 * extent)
    throw InputError(InputProblem::AllCoplanar,
                     "all contours lie on one plane: draw on at least two differently placed or oriented slices");

  // Coverage: a side of the shape (seen from the centre of the points'
  // extent) with no contour point within 50 degrees of it is extrapolated.
  std::vector<std::string> warnings;
  const Eigen::RowVector3d mid = 0.5 * (all.colwise().minCoeff() + all.colwise().maxCoeff());
  const char* names[6] = {"-x (right, in LPS)", "+x (left)", "-y (anterior)", "+y (posterior)", "-z (inferior)", "+z (superior)"};
  std::string missing;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      dir(a) = s ? 1.0 : -1.0;
      double best = -1;
      for (Eigen::Index p = 0; p < all.rows(); ++p) {
        const Eigen::Vector3d v = (all.row(p) - mid).transpose();
        const double len = v.norm();
        if (len > 0) best = std::max(best, v.dot(dir) / len);
      }
      if (best < std::cos(50.0 * 3.14159265358979 / 180.0)) missing += (missing.empty() ? "" : ", ") + std::string(names[2 * a + s]);
    }
  if (!missing.empty())
    warnings.push_back("the contours cover only part of the shape: nothing on the " + missing +
                       " side; the surface there is extrapolated");
  return warnings;
}

Points resample_polyline(const Points& points, bool closed, double spacing_mm) {
  const Eigen::Index n = points.rows();
  if (n == 0) return points;
  if (!(spacing_mm > 0)) throw std::invalid_argument("resample_polyline: spacing must be > 0");
  const Eigen::Index segs = closed ? n : n - 1;
  std::vector<double> cum(static_cast<size_t>(segs) + 1, 0.0);
  for (Eigen::Index s = 0; s < segs; ++s)
    cum[static_cast<size_t>(s) + 1] = cum[static_cast<size_t>(s)] + (points.row((s + 1) % n) - points.row(s)).norm();
  const double L = cum.back();
  if (L == 0) return points.topRows(1);
  Eigen::Index count;
  if (closed) count = std::max<Eigen::Index>(3, static_cast<Eigen::Index>(std::llround(L / spacing_mm)));
  else count = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::llround(L / spacing_mm)));
  const Eigen::Index out_n = closed ? count : count + 1;
  Points out(out_n, 3);
  Eigen::Index seg = 0;
  for (Eigen::Index k = 0; k < out_n; ++k) {
    const double s = L * static_cast<double>(k) / static_cast<double>(count);
    while (seg + 1 < segs && cum[static_cast<size_t>(seg) + 1] < s) ++seg;
    const double len = cum[static_cast<size_t>(seg) + 1] - cum[static_cast<size_t>(seg)];
    const double t = len > 0 ? std::clamp((s - cum[static_cast<size_t>(seg)]) / len, 0.0, 1.0) : 0.0;
    out.row(k) = (1 - t) * points.row(seg) + t * points.row((seg + 1) % n);
  }
  if (!closed) out.row(out_n - 1) = points.row(n - 1);
  return out;
}

FitResult fit_contours(const std::vector<Contour>& contours, const FitOptions& options) {
  return run_fit(contours, options, nullptr);
}

std::vector<double> point_surface_distances(const TriMesh& mesh, const Points& points) {
  // Reuse the fitter's local search on a quad-free topology: triangles only.
  std::vector<double> out(static_cast<size_t>(points.rows()), 0.0);
  if (points.rows() == 0) return out;
  Topology topo;
  topo.adj = vertex_neighbors(mesh.F, static_cast<int>(mesh.V.rows()));
  topo.T = mesh.F;
  index_vertex_triangles(topo, static_cast<int>(mesh.V.rows()));
  Assignment a;
  nearest_vertices_brute(mesh.V, points, a.hint);
  QuadMesh holder;  // assign() reads positions only
  holder.V = mesh.V;
  assign(holder, topo, points, a);
  for (Eigen::Index q = 0; q < points.rows(); ++q) {
    const int t = a.tri[static_cast<size_t>(q)];
    const Eigen::Vector3d& b = a.bary[static_cast<size_t>(q)];
    const Eigen::Vector3d foot = b(0) * mesh.V.row(mesh.F(t, 0)).transpose() + b(1) * mesh.V.row(mesh.F(t, 1)).transpose() +
                                 b(2) * mesh.V.row(mesh.F(t, 2)).transpose();
    out[static_cast<size_t>(q)] = (points.row(q).transpose() - foot).norm();
  }
  return out;
}

// ------------------------------------------------------------------ Solver

struct Solver::State {
  FitOptions options;
  std::optional<QuadMesh> last;
};

Solver::Solver(FitOptions options) : state_(std::make_unique<State>()) { state_->options = std::move(options); }
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

FitResult Solver::fit(const std::vector<Contour>& contours) {
  FitResult r = run_fit(contours, state_->options, state_->last ? &*state_->last : nullptr);
  state_->last = r.base_mesh;
  return r;
}
void Solver::reset() { state_->last.reset(); }
const FitOptions& Solver::options() const { return state_->options; }
void Solver::set_options(const FitOptions& options) {
  if (options.resolution != state_->options.resolution) state_->last.reset();
  state_->options = options;
}
const std::optional<QuadMesh>& Solver::last_base_mesh() const { return state_->last; }

}  // namespace vspring
