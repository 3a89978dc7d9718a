// The fit's energy (vspring/fit_internal.h, energy.cpp): the linearised
// system of one outer step (data term and V-spring). docs/method.md,
// "Objective" and "The outer loop".
#include "vspring/fit_internal.h"

#include <Eigen/Geometry>

#include <cmath>

namespace vspring::detail {
namespace {

/// Neighbours whose normals nearly oppose (a fold) say nothing reliable
/// about the circle through both; skipped, as in Eq. 1's guard.
constexpr double kFoldGuard = 0.2;

/// The data term's foot, normal and residual of sample q.
struct Foot {
  int idx[3];
  double g[3];
  double r = 0;
  bool ok = false;
};

Foot foot_of(const QuadMesh& m, const Points& N, const Topology& topo, const Problem& pb, const Assignment& asg,
             Eigen::Index q) {
  Foot f;
  const int t = asg.tri[static_cast<size_t>(q)];
  const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
  Eigen::Vector3d foot = Eigen::Vector3d::Zero(), nf = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    f.idx[k] = topo.T(t, k);
    foot += b(k) * m.V.row(f.idx[k]).transpose();
    nf += b(k) * N.row(f.idx[k]).transpose();
  }
  const double len = nf.norm();
  if (!(len > 1e-12)) return f;
  nf /= len;
  f.r = nf.dot(pb.Q.row(q).transpose() - foot);
  for (int k = 0; k < 3; ++k) f.g[k] = b(k) * nf.dot(N.row(f.idx[k]).transpose());
  f.ok = true;
  return f;
}

/// Calls fn(i, j, w_ij, h_ij, c_ij, rest_ij) for every directed edge of the
/// V-spring (Eqs. 1–2): h_ij = (p_j - p_i).(n_i + n_j) / (1 + n_i.n_j), the
/// offset of p_j from the circle through p_i with normal n_i...;
/// w_ij = edge / |p_j - p_i| (Eq. 1's weight, made dimensionless). The
/// Laplacian baseline uses h_ij = (p_j - p_i).n_i and c_ij = n_i.n_j.
template <class Fn>
void for_each_spring(const QuadMesh& m, const Points& N, const Topology& topo, bool laplacian, double edge,
                     const PriorRest& prior, Fn fn) {
  const Eigen::Index nv = m.V.rows();
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d pi = m.V.row(i).transpose(), ni = N.row(i).transpose();
    const int k0 = topo.adj.offsets[static_cast<size_t>(i)], k1 = topo.adj.offsets[static_cast<size_t>(i) + 1];
    for (int k = k0; k < k1; ++k) {
      const int j = topo.adj.neighbors[static_cast<size_t>(k)];
      const Eigen::Vector3d e = m.V.row(j).transpose() - pi, nj = N.row(j).transpose();
      const double len = e.norm(), denom = 1.0 + ni.dot(nj);
      if (!(len > 0) || denom <= kFoldGuard) continue;
      const double w = edge / len;
      const double h = laplacian ? e.dot(ni) : e.dot(ni + nj) / denom;
      const double c = laplacian ? ni.dot(nj) : 1.0;
      // With a prior, the membrane's rest state is the plausible shape's
      // offset instead of 0: in the gaps the surface continues with the
      // prior's curvature (not its position).
      double rest = 0;
      if (prior.target && !laplacian) {
        const Eigen::Vector3d ep = (prior.target->row(j) - prior.target->row(i)).transpose();
        const Eigen::Vector3d npi = prior.normals->row(i).transpose(), npj = prior.normals->row(j).transpose();
        const double dp = 1.0 + npi.dot(npj);
        if (dp > kFoldGuard) rest = (*prior.rest)(i) * ep.dot(npi + npj) / dp;
      }
      fn(static_cast<int>(i), j, w, h, c, rest);
    }
  }
}

}  // namespace

void assemble_step(const QuadMesh& m, const Points& N, const Topology& topo, const Problem& pb, SolveState& st,
                   const FitOptions& o, bool robust, bool update_rho, double lambda1, double edge, const PriorRest& prior,
                   const std::vector<Eigen::Triplet<double>>& pattern, StepSystem& out) {
  const Eigen::Index nv = m.V.rows(), np = pb.Q.rows();
  const double gamma = o.external_spring;
  out.trip.assign(pattern.begin(), pattern.end());
  out.rhs.setZero(nv);
  // Data term (Eqs. 5–7 as an energy): every sample q pulls the triangle
  // holding its closest surface point along the surface normal there; its
  // residual after a move d is r_q - sum_k b_k (n_q . n_k) d_k.
  const double gnc = robust ? st.gnc : 1.0;
  for (Eigen::Index q = 0; q < np; ++q) {
    const Foot f = foot_of(m, N, topo, pb, st.asg, q);
    if (!f.ok) continue;
    // A robust weight only where another contour contradicts the sample
    // (Problem::contested): a point the surface has not reached yet keeps
    // its full weight (docs/method.md, "Robust weights and conflicts").
    const double w0 = gamma * pb.data_weight(q) * pb.set_aside(q);
    if (update_rho) st.rho(q) = robust && pb.contested(q) > 0 ? robust_weight(f.r, gnc * pb.robust_scale(q)) : 1.0;
    const double w = w0 * st.rho(q);
    for (int k = 0; k < 3; ++k) {
      out.rhs(f.idx[k]) += w * f.g[k] * f.r;
      for (int l = 0; l < 3; ++l) out.trip.emplace_back(f.idx[k], f.idx[l], w * f.g[k] * f.g[l]);
    }
  }
  // Internal energy (Eqs. 1–2 as an energy): for every edge the offset h_ij
  // becomes h_ij + d_j - d_i after the move; the membrane term is
  // lambda_1 [ 1/2 sum_ij w_ij (d_i - d_j)^2 - sum_i d_i sum_j w_ij (h_ij - rest_ij) ],
  // stationary exactly where Eq. 2's average of h_ij vanishes (the seed's
  // fixed point).
  const bool laplacian = o.smoothing == Smoothing::Laplacian;
  for_each_spring(m, N, topo, laplacian, edge, prior, [&](int i, int j, double w, double h, double c, double rest) {
    out.trip.emplace_back(i, i, lambda1 * w);
    out.trip.emplace_back(i, j, -lambda1 * w * c);
    out.rhs(i) += lambda1 * w * (h - rest);
  });
  // A small diagonal keeps the system definite where nothing else pins a
  // vertex (it also damps the step, as in Levenberg–Marquardt).
  const double damp = 1e-6 * (lambda1 + gamma);
  for (Eigen::Index i = 0; i < nv; ++i) out.trip.emplace_back(static_cast<int>(i), static_cast<int>(i), damp);
}

}  // namespace vspring::detail
