// The outer loop of one level (vspring/fit_internal.h, solve_level.cpp;
// docs/method.md, "The outer loop"): linearise (energy.cpp), solve, move
// within a trust radius, even the spacing, accelerate (Anderson); the robust
// scale shrinks once the fit has settled at it; a stalled iteration has its
// trust radius halved, so that it comes to rest.
#include "vspring/errors.h"
#include "vspring/fit_internal.h"

#include <Eigen/Geometry>
#include "vspring/nearest_points.h"

#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace vspring::detail {
namespace {

/// Steps that moved no vertex by more than this many mean edge lengths
/// re-assign the samples locally (closest_point.h reassign).
constexpr double kLocalReassignEdges = 0.05;
/// Vertices further from the frame's centre than this many times the
/// farthest contour sample mean the step diverged.
constexpr double kDivergedReach = 3.0;
/// A step moves no vertex by more than this many mean edge lengths (the
/// normals it was linearised about are only good that far).
constexpr double kMaxStepEdges = 0.5;
/// Explicit tangential (Eqs. 3–4) relaxation sweeps after every step ...
constexpr int kTangentialSweeps = 1;
/// ... and only in steps that move some vertex by more than this many mean
/// edge lengths (measured: sweeping at every step kept re-perturbing the
/// converging normals, 5-10x more steps, and was less accurate).
constexpr double kTangentialStepEdges = 0.1;
/// Anderson acceleration window (outer steps mixed).
constexpr int kAndersonWindow = 3;
/// The robust scale shrinks (graduated non-convexity) once a step at the
/// current scale moved no vertex by more than this many mean edge lengths
/// (or 10 tolerances): the fit has settled at that scale.
constexpr double kGncSettleEdges = 0.02;
/// Steps without a smaller solver step after which the trust radius halves.
constexpr int kStallSteps = 8;

}  // namespace

LevelStats solve_level(QuadMesh& m, const Problem& pb, SolveState& st, const FitOptions& o, bool robust, double tol,
                       int max_steps, int level, int iteration_offset, double stiffness) {
  const Eigen::Index nv = m.V.rows(), np = pb.Q.rows();
  Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(nv));
  retriangulate(m, topo);
  assign(m, topo, pb.Q, st.asg);
  const double edge = mean_edge_length(m, topo.adj);
  const double lambda1 = stiffness * o.normal_spring * kMembranePerAlpha;
  if (st.rho.size() != np) st.rho = Eigen::VectorXd::Ones(np);
  // Nothing contested: no robust weight can change, and no schedule is needed.
  const bool any_contested = robust && pb.contested.size() == np && (pb.contested.array() > 0).any();
  if (!any_contested) {
    st.rho.setOnes();
    st.gnc = 1.0;
  }
  // The shape prior (docs/method.md, "Shape prior"): at the model's
  // resolution the nearest plausible shape is re-estimated every step; at a
  // refined level it is the base level's, refined like the mesh.
  const ShapeModel* prior = level >= 0 && o.prior_weight > 0 ? pb.prior : nullptr;
  const bool prior_base = prior && nv == prior->vertices();
  Points prior_target;
  if (prior && !prior_base && st.have_prior_fit) prior_target = refined_prior(*prior, st.prior_fit.shape, nv);
  if (prior && !prior_base && prior_target.rows() != nv) prior = nullptr;
  std::unique_ptr<NearestPoints> support_index;
  Eigen::VectorXd support, prior_rest;
  std::vector<NearestPoints::Memo> support_memo;  // per vertex: its last search
  Points prior_normals;
  if (prior) {
    support_index = std::make_unique<NearestPoints>(pb.Q, counting_samples(pb), 3 * kPriorSupportMm);
    support.resize(nv);
    support_memo.assign(static_cast<size_t>(nv), {});
  }

  if (o.observer && iteration_offset == 0 && !o.observer(level, 0, to_world(m, pb))) throw Cancelled();
  Points N(nv, 3), move(nv, 3);
  Eigen::VectorXd d(nv);
  StepSystem sys;
  Eigen::SparseMatrix<double> H(nv, nv);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  bool analysed = false;
  // The matrix's pattern is fixed for the level, so that it is analysed
  // (ordered) once: explicit zeros for every pair of vertices of one quad
  // (the data term's triangles and the membrane's edges lie in quads).
  std::vector<Eigen::Triplet<double>> pattern;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l) pattern.emplace_back(m.F(f, k), m.F(f, l), 0.0);
  LevelStats out;
  // A step that throws vertices far beyond the contours has diverged (seen
  // only with the Laplacian baseline on noisy exact input): undone, and the
  // level stops unconverged.
  const double reach = kDivergedReach * std::max(1.0, pb.Q.rowwise().norm().maxCoeff());
  // Anderson acceleration of the outer fixed-point iteration X <- G(X)
  // (Walker & Ni 2011, type II, window kAndersonWindow): the normals the
  // V-spring is linearised about converge linearly; mixing the last few
  // steps removes most of that slow mode.
  std::vector<Eigen::VectorXd> aa_dG, aa_dF;
  Eigen::VectorXd aa_G, aa_F;
  bool aa_have = false;
  const auto aa_forget = [&]() {
    aa_dG.clear();
    aa_dF.clear();
    aa_have = false;
  };
  // A trust region on the step: a step moves no vertex by more than
  // `radius` (at first kMaxStepEdges edges). Where the solver's own step has
  // not shrunk for kStallSteps steps (a limit cycle: closest points flipping
  // between triangles), the radius halves, so the iteration comes to rest
  // instead of cycling until the iteration cap.
  double radius = kMaxStepEdges * edge;
  double best_step_mm = std::numeric_limits<double>::infinity();
  int best_at = 0;
  for (int step = 1; step <= max_steps; ++step) {
    out.iterations = step;
    const Points X0 = m.V;
    N = vertex_normals(m);
    // The nearest plausible shape for this step, and how far each vertex is
    // from the contours.
    if (prior) {
      for (Eigen::Index i = 0; i < nv; ++i) {
        const double dist = support_index->distance(m.V.row(i).transpose(), support_memo[static_cast<size_t>(i)]);
        support(i) = std::exp(-0.5 * dist * dist / (kPriorSupportMm * kPriorSupportMm));
      }
      if (prior_base) {
        const Eigen::VectorXd fit_w = support.array() + kPriorFitFloor;
        st.prior_fit = project_to_model(*prior, m.V, fit_w, kPriorProjectionMm, st.have_prior_fit ? &st.prior_fit : nullptr, 1);
        st.have_prior_fit = true;
        prior_target = st.prior_fit.shape;
      }
      // At a refined level the plausible shape is fixed for the level: its
      // normals once; at the base level it changes every step.
      if (prior_base || prior_normals.rows() == 0) prior_normals = vertex_normals(QuadMesh{prior_target, m.F});
      prior_rest = (o.prior_weight * (1.0 - support.array()).square()).min(1.0).matrix();
    }
    const PriorRest rest{prior ? &prior_target : nullptr, prior ? &prior_normals : nullptr, prior ? &prior_rest : nullptr};
    assemble_step(m, N, topo, pb, st, o, robust, true, lambda1, edge, rest, pattern, sys);
    H.setFromTriplets(sys.trip.begin(), sys.trip.end());
    if (!analysed) {
      ldlt.analyzePattern(H);
      analysed = true;
    }
    ldlt.factorize(H);
    if (ldlt.info() != Eigen::Success) break;
    d = ldlt.solve(sys.rhs);
    const double dmax = d.cwiseAbs().maxCoeff();
    if (!std::isfinite(dmax)) break;
    const double scale = dmax > radius ? radius / dmax : 1.0;
    for (Eigen::Index i = 0; i < nv; ++i) m.V.row(i) += (scale * d(i)) * N.row(i);
    // Eqs. 3–4: tangential springs even the vertex spacing; they change
    // the shape only to second order. Only while the shape still changes a
    // lot: once the steps are small, sliding vertices would only perturb
    // the converging normals.
    const bool big_step = scale * dmax > kTangentialStepEdges * edge;
    for (int sweep = 0; big_step && sweep < kTangentialSweeps && o.tangential_spring > 0; ++sweep) {
      for (Eigen::Index i = 0; i < nv; ++i) {
        const int k0 = topo.adj.offsets[static_cast<size_t>(i)], k1 = topo.adj.offsets[static_cast<size_t>(i) + 1];
        Eigen::Vector3d lap = Eigen::Vector3d::Zero();
        for (int k = k0; k < k1; ++k) lap += (m.V.row(topo.adj.neighbors[static_cast<size_t>(k)]) - m.V.row(i)).transpose();
        if (k1 > k0) lap /= (k1 - k0);
        const Eigen::Vector3d ni = N.row(i).transpose();
        move.row(i) = (o.tangential_spring * (lap - lap.dot(ni) * ni)).transpose();
      }
      m.V += move;
    }
    const bool final_scale = !robust || st.gnc <= 1.0;
    if (kAndersonWindow > 0 && final_scale) {
      const Eigen::Index n3 = 3 * nv;
      const Eigen::VectorXd G = Eigen::Map<const Eigen::VectorXd>(m.V.data(), n3);
      const Eigen::VectorXd F = G - Eigen::Map<const Eigen::VectorXd>(X0.data(), n3);
      if (aa_have && F.norm() > 2 * aa_F.norm()) { aa_dG.clear(); aa_dF.clear(); }  // diverging: start over
      else if (aa_have) {
        aa_dG.push_back(G - aa_G);
        aa_dF.push_back(F - aa_F);
        if (static_cast<int>(aa_dG.size()) > kAndersonWindow) { aa_dG.erase(aa_dG.begin()); aa_dF.erase(aa_dF.begin()); }
      }
      aa_G = G;
      aa_F = F;
      aa_have = true;
      if (!aa_dF.empty()) {
        Eigen::MatrixXd DF(n3, static_cast<Eigen::Index>(aa_dF.size())), DG(n3, static_cast<Eigen::Index>(aa_dG.size()));
        for (size_t k = 0; k < aa_dF.size(); ++k) { DF.col(static_cast<Eigen::Index>(k)) = aa_dF[k]; DG.col(static_cast<Eigen::Index>(k)) = aa_dG[k]; }
        const Eigen::VectorXd gam = DF.colPivHouseholderQr().solve(F);
        if (gam.allFinite()) {
          // Accept the mixed step only if it folds nothing: every vertex
          // normal within 60 degrees of the plain step's.
          const Points NG = vertex_normals(m);
          const Eigen::VectorXd X = G - DG * gam;
          Eigen::Map<Eigen::VectorXd>(m.V.data(), n3) = X;
          const Points NX = vertex_normals(m);
          if ((NG.cwiseProduct(NX).rowwise().sum().array() < 0.5).any()) {
            Eigen::Map<Eigen::VectorXd>(m.V.data(), n3) = G;
            aa_dG.clear();
            aa_dF.clear();
          }
        }
      }
    }
    if (!m.V.allFinite() || m.V.rowwise().norm().maxCoeff() > reach) {
      m.V = X0;
      break;
    }
    if (o.observer && !o.observer(level, iteration_offset + step, to_world(m, pb))) throw Cancelled();
    const double moved = scale * dmax;
    // Graduated non-convexity: the scale shrinks once the fit at the
    // current scale has settled; the energy is another one after it.
    if (robust && st.gnc > 1.0 && moved < std::max(10 * tol, kGncSettleEdges * edge)) {
      st.gnc = std::max(1.0, 0.5 * st.gnc);
      aa_forget();  // a new map: forget the mixing history
      radius = kMaxStepEdges * edge;
      best_step_mm = std::numeric_limits<double>::infinity();
    } else if (final_scale) {
      if (dmax < best_step_mm) {
        best_step_mm = dmax;
        best_at = step;
      } else if (step - best_at >= kStallSteps) {
        radius = 0.5 * std::min(radius, moved);
        best_step_mm = dmax;
        best_at = step;
        aa_forget();
      }
    }
    retriangulate(m, topo);
    // After a small step almost every sample keeps its triangle.
    if (moved < kLocalReassignEdges * edge) reassign(m, topo, pb.Q, st.asg);
    else assign(m, topo, pb.Q, st.asg);
    if (moved < tol && final_scale) {
      out.converged = true;
      break;
    }
  }
  return out;
}

}  // namespace vspring::detail
