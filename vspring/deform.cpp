// V-Spring deformation (seed Sec. 2.2.3). The choices that make the printed
// equations sound are explained in docs/method.md; the comments here point
// to the equation each step implements.
//
// Long (about 1,000 lines) because it is one solver: the problem (samples,
// weights, uncertainties), the per-level linear solve (Eqs. 1-8), the shape
// prior's term inside that solve, the cold start, the judging of
// conflicting contours and the fold retries share the solver's state
// (Problem, SolveState) and run inside one loop; split, they would pass
// that state through a header of internals. What stands alone is in its own
// file: closest points (closest_point.h), conflicts (conflicts.h), the
// prior's nearest-sample search (nearest_points.h), the model (shape_model.h),
// subdivision, the template and validation.
#include "vspring/deform.h"

#include "vspring/closest_point.h"
#include "vspring/conflicts.h"
#include "vspring/errors.h"
#include "vspring/nearest_points.h"
#include "vspring/subdivision.h"
#include "vspring/template.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <numeric>

namespace vspring {
namespace {

constexpr double kAbsurdMm = kMaxCoordinateMm;  // vspring/errors.h, the bound every reader shares
/// sigma_0: the noise floor added to every contour's sigma, so that sigma = 0
/// (exact input) gives a finite data weight: the surface then interpolates
/// the contours as closely as the mesh can, which is what the old iteration did.
constexpr double kExactSigmaMm = 0.05;
/// A point's robust scale is max(robust_scale_mm, kRobustSigmas * sigma).
constexpr double kRobustSigmas = 3.0;
/// The robust scale of the first step, as a multiple of the final one.
constexpr double kRobustStartFactor = 8.0;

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
  if (!(o.uncertainty_mm >= 0) || !std::isfinite(o.uncertainty_mm)) bad("uncertainty_mm must be >= 0, got " + fmt(o.uncertainty_mm));
  if (!(o.prior_weight >= 0) || !std::isfinite(o.prior_weight)) bad("prior_weight must be >= 0, got " + fmt(o.prior_weight));
}

// ------------------------------------------------------------ the problem

/// The contour samples in a canonical frame (origin at the initial
/// ellipsoid's centre, axes along its principal axes): the whole fit runs
/// there, so that a rigid motion of the input moves the result with it
/// exactly, up to rounding.
struct Problem {
  Points Q;                    // #P by 3, canonical frame
  Eigen::Matrix3d R;           // world = R * local + t
  Eigen::Vector3d t;
  EllipsoidFrame local_frame;  // initial ellipsoid in the canonical frame
  detail::Samples samples;     // which contour, arc length, input index of every sample
  Eigen::VectorXd data_weight; // #P: ds / (sigma^2 + sigma_0^2), 1/mm (docs/method.md, "Objective")
  Eigen::VectorXd robust_scale;  // #P: mm
  Eigen::VectorXd set_aside;     // #P: 1, or kSetAsideWeight for a stretch the neighbours contradict (judge_conflicts)
  std::vector<double> contour_sigma;
  std::vector<int> ids;
  std::vector<std::string> warnings;
  const ShapeModel* prior = nullptr;  // the shape prior, if it takes part (run_fit)
};

Points to_world(const Points& local, const Problem& pb) { return (local * pb.R.transpose()).rowwise() + pb.t.transpose(); }
Points to_local(const Points& world, const Problem& pb) { return (world.rowwise() - pb.t.transpose()) * pb.R; }

QuadMesh to_world(const QuadMesh& m, const Problem& pb) { return {to_world(m.V, pb), m.F}; }

int contour_id(const std::vector<Contour>& contours, size_t c) {
  return contours[c].id > 0 ? contours[c].id : static_cast<int>(c) + 1;
}

Problem make_problem(const std::vector<Contour>& contours, const FitOptions& o) {
  Problem pb;
  pb.warnings = check_contours(contours);
  std::vector<Points> parts;
  Eigen::Index total = 0;
  detail::Samples& S = pb.samples;
  S.offsets.push_back(0);
  for (size_t c = 0; c < contours.size(); ++c) {
    parts.push_back(resample_polyline(contours[c].points, contours[c].closed, o.sample_spacing_mm));
    total += parts.back().rows();
    S.offsets.push_back(static_cast<int>(total));
    S.closed.push_back(contours[c].closed);
    pb.ids.push_back(contour_id(contours, c));
    const double u = contours[c].uncertainty_mm;
    pb.contour_sigma.push_back(std::isnan(u) ? o.uncertainty_mm : u);
  }
  // Arc length of every sample and of every input point, to map samples
  // back to the points the user drew (conflict stretches, point weights).
  S.arc.resize(static_cast<size_t>(total));
  S.input_arc.resize(contours.size());
  pb.data_weight.resize(total);
  pb.set_aside = Eigen::VectorXd::Ones(total);
  pb.robust_scale.resize(total);
  for (size_t c = 0; c < contours.size(); ++c) {
    const Points& P = parts[c];
    const Eigen::Index n = P.rows(), o0 = S.offsets[c];
    double s = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (k > 0) s += (P.row(k) - P.row(k - 1)).norm();
      S.arc[static_cast<size_t>(o0 + k)] = s;
    }
    const Points& I = contours[c].points;
    std::vector<double>& ia = S.input_arc[c];
    ia.assign(static_cast<size_t>(I.rows()), 0.0);
    for (Eigen::Index k = 1; k < I.rows(); ++k) ia[static_cast<size_t>(k)] = ia[static_cast<size_t>(k) - 1] + (I.row(k) - I.row(k - 1)).norm();
    // Each sample stands for the stretch of boundary half-way to its
    // neighbours: the data term is an integral along the contour, so a dense
    // stroke does not outweigh a sparse one.
    const double sigma = pb.contour_sigma[c];
    const double w_unit = 1.0 / (sigma * sigma + kExactSigmaMm * kExactSigmaMm);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index prev = k > 0 ? k - 1 : (contours[c].closed ? n - 1 : k);
      const Eigen::Index next = k + 1 < n ? k + 1 : (contours[c].closed ? 0 : k);
      double ds = 0.5 * ((P.row(k) - P.row(prev)).norm() + (P.row(next) - P.row(k)).norm());
      if (n == 1) ds = o.sample_spacing_mm;
      pb.data_weight(o0 + k) = ds * w_unit;
      pb.robust_scale(o0 + k) = std::max(o.robust_scale_mm, kRobustSigmas * sigma);
    }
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

// ------------------------------------------------------------- the solver

struct LevelStats {
  int iterations = 0;
  bool converged = false;
};

/// What the outer steps carry from one step (and level) to the next.
struct SolveState {
  detail::Assignment asg;
  Eigen::VectorXd rho;      // #P robust weights in [0, 1]
  double gnc = 1;           // robust scale multiplier, halved every step down to 1 (graduated non-convexity)
  ModelFit prior_fit;       // the nearest plausible shape (model -> canonical frame), base level
  bool have_prior_fit = false;
};

// ------------------------------------------------------------- the prior
// docs/method.md, "Shape prior".

/// Length (mm) over which a contour supports the surface: a vertex at
/// distance d from the nearest sample that counts has support
/// s = exp(-d^2 / 2 l^2). The prior acts on it with min(1, prior_weight
/// (1 - s)^2): not at all next to a contour, fully in a wide gap. Chosen by
/// the leave-one-out study (docs/validation.md, "The anatomical prior"):
/// with (1 - s) or everywhere, the prior cost shapes that are not glands
/// 0.03-0.1 mm at 20 contours.
constexpr double kPriorSupportMm = 6.0;
/// Weight of an unsupported vertex in the projection onto the model (a
/// supported one has 1 + this): the contours decide the plausible shape.
constexpr double kPriorFitFloor = 0.02;
/// The per-coordinate noise (mm) the projection onto the model allows, i.e.
/// how strongly the Mahalanobis penalty holds the shape near the mean. The
/// vertices of a smooth surface are strongly correlated, so they weigh like a
/// few independent observations, not hundreds: 1 and 5 mm over-fitted the
/// modes to the contours' side of the gland (leave-one-out, 5 and 10
/// contours); 15 mm was best.
constexpr double kPriorProjectionMm = 15.0;
/// Steps of the robust similarity alignment that places the mean shape.
constexpr int kPlaceSteps = 24;
/// At most this many samples take part in the placement.
constexpr int kPlaceSamples = 800;

/// The samples that count (data weight and set-aside weight > 0).
std::vector<Eigen::Index> counting_samples(const Problem& pb) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q)
    if (pb.data_weight(q) > 0 && pb.set_aside(q) >= 1) kept.push_back(q);
  return kept;
}

/// M0 with a prior: the model's mean shape placed on the samples that count
/// by a robust similarity alignment (point to closest surface point, Geman–
/// McClure weights with a shrinking scale), starting from the model's
/// orientation in the patient frame (the model frame's axes are world LPS),
/// its mean size, and its centroid at the centre of the contours' extent.
ModelFit place_prior(const Problem& pb, const ShapeModel& model, const FitOptions& o) {
  std::vector<Eigen::Index> use_from = counting_samples(pb);
  if (use_from.size() < 3) {
    use_from.resize(static_cast<size_t>(pb.Q.rows()));
    std::iota(use_from.begin(), use_from.end(), Eigen::Index{0});
  }
  const size_t stride = std::max<size_t>(1, use_from.size() / kPlaceSamples);
  std::vector<Eigen::Index> use;
  for (size_t k = 0; k < use_from.size(); k += stride) use.push_back(use_from[k]);
  Points Qs(static_cast<Eigen::Index>(use.size()), 3);
  double sigma = 0;
  for (size_t k = 0; k < use.size(); ++k) Qs.row(static_cast<Eigen::Index>(k)) = pb.Q.row(use[k]);
  for (double s : pb.contour_sigma) sigma = std::max(sigma, s);
  ModelFit f;
  f.b = Eigen::VectorXd::Zero(model.mode_count());
  f.T.rotation = pb.R.transpose();  // world axes in the canonical frame
  f.T.scale = 1;
  // The frame's origin is the centre of the contours' extent.
  const Eigen::Vector3d c_model = model.mean.colwise().mean().transpose();
  f.T.translation = -(f.T.rotation * c_model);
  QuadMesh M{f.T.apply(model.mean), model.F};
  detail::Topology topo;
  topo.adj = vertex_neighbors(M.F, static_cast<int>(M.V.rows()));
  detail::Assignment asg;
  detail::nearest_vertices_brute(M.V, Qs, asg.hint);
  const double final_scale = std::max(o.robust_scale_mm, kRobustSigmas * sigma);
  Points feet(Qs.rows(), 3);
  Eigen::VectorXd w(Qs.rows());
  for (int step = 0; step < kPlaceSteps; ++step) {
    M.V = f.T.apply(model.mean);
    detail::retriangulate(M, topo);
    detail::assign(M, topo, Qs, asg);
    const double scale = final_scale * std::max(1.0, 8.0 * std::pow(0.7, step));
    for (Eigen::Index q = 0; q < Qs.rows(); ++q) {
      const int t = asg.tri[static_cast<size_t>(q)];
      const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
      Eigen::Vector3d foot = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) foot += b(k) * M.V.row(topo.T(t, k)).transpose();
      feet.row(q) = foot.transpose();
      const double u = (Qs.row(q).transpose() - foot).norm() / scale;
      const double c = 1.0 / (1.0 + u * u);
      w(q) = c * c;
    }
    if (!(w.sum() > 0)) break;
    // The closest points, taken back to the model frame, should land on the
    // samples: the new similarity maps the model onto the contours.
    const Points P = f.T.inverse().apply(feet);
    f.T = fit_similarity(P, Qs, w, true);
  }
  f.shape = f.T.apply(model.mean);
  return f;
}

/// Catmull–Clark of a shape on the model's quads, as often as it takes to
/// reach `vertices` (a refined level); empty if it never does.
Points refined_prior(const ShapeModel& model, const Points& base, Eigen::Index vertices) {
  QuadMesh q{base, model.F};
  for (int k = 0; k < 4 && q.V.rows() < vertices; ++k) q = catmull_clark(q);
  return q.V.rows() == vertices ? q.V : Points();
}

/// Weight of the internal energy (docs/method.md, "Objective"): lambda
/// (1/mm) per unit normal_spring, chosen by the noise study
/// (docs/validation.md, "Noise") over four shapes, white and hand-like noise
/// and the real glands.
constexpr double kMembranePerAlpha = 10.0;
/// At most this many conflicts are judged (each costs a base-level fit).
constexpr int kMaxJudgedConflicts = 6;
/// Steps that moved no vertex by more than this many mean edge lengths
/// re-assign the samples locally (closest_point.h reassign).
constexpr double kLocalReassignEdges = 0.05;
/// Steps without a smaller largest move after which a level stops
/// unconverged.
constexpr int kStallSteps = 15;
/// Vertices further from the frame's centre than this many times the
/// farthest contour sample mean the step diverged.
constexpr double kDivergedReach = 3.0;
/// A folded surface is fitted again with the internal energy this many
/// times stronger, at most kFoldRetries times.
constexpr double kFoldStiffening = 4.0;
constexpr int kFoldRetries = 3;
/// Rounds of judging and refitting.
constexpr int kJudgeRounds = 3;
/// Outer steps of a judging fit (warm-started from the current surface).
constexpr int kJudgeSteps = 12;
/// The weight left to a stretch that the neighbours contradict.
constexpr double kSetAsideWeight = 1e-3;
/// A step moves no vertex by more than this many mean edge lengths (the
/// normals it was linearised about are only good that far).
constexpr double kMaxStepEdges = 0.5;
/// Explicit tangential (Eqs. 3–4) relaxation sweeps after every step.
constexpr int kTangentialSweeps = 1;
/// ... and only in steps that move some vertex by more than this many mean
/// edge lengths (measured: sweeping at every step kept re-perturbing the
/// converging normals, 5-10x more steps, and was less accurate).
constexpr double kTangentialStepEdges = 0.1;
/// Anderson acceleration window (outer steps mixed).
constexpr int kAndersonWindow = 3;
/// Outer steps of each coarse warm-up level.
constexpr int kWarmUpSteps = 2;

/// Minimises the fit's energy on `m` (canonical frame) by outer steps: each
/// step linearises the V-spring about the current normals and the contour
/// samples about their current closest points, solves the resulting sparse
/// symmetric positive-definite system for one normal offset per vertex
/// (Eigen's SimplicialLDLT), moves the vertices, and evens their spacing
/// with Eqs. 3–4. Stops when the largest normal move is below `tol` (with
/// the robust scale at its final value) or after `max_steps`.
LevelStats solve_level(QuadMesh& m, const Problem& pb, SolveState& st, const FitOptions& o, bool robust, double tol,
                       int max_steps, int level, int iteration_offset, double stiffness = 1.0) {
  const Eigen::Index nv = m.V.rows(), np = pb.Q.rows();
  detail::Topology topo;
  topo.adj = vertex_neighbors(m.F, static_cast<int>(nv));
  detail::retriangulate(m, topo);
  detail::assign(m, topo, pb.Q, st.asg);
  const double edge = detail::mean_edge_length(m, topo.adj);
  const double lambda1 = stiffness * o.normal_spring * kMembranePerAlpha;
  const double gamma = o.external_spring;
  const bool laplacian = o.smoothing == Smoothing::Laplacian;
  if (st.rho.size() != np) st.rho = Eigen::VectorXd::Ones(np);
  // The shape prior (docs/method.md, "Shape prior"): at the model's
  // resolution the nearest plausible shape is re-estimated every step; at a
  // refined level it is the base level's, refined like the mesh.
  const ShapeModel* prior = level >= 0 && o.prior_weight > 0 ? pb.prior : nullptr;
  const bool prior_base = prior && nv == prior->vertices();
  Points prior_target;
  if (prior && !prior_base && st.have_prior_fit) prior_target = refined_prior(*prior, st.prior_fit.shape, nv);
  if (prior && !prior_base && prior_target.rows() != nv) prior = nullptr;
  std::unique_ptr<detail::NearestPoints> support_index;
  Eigen::VectorXd support;
  std::vector<detail::NearestPoints::Memo> support_memo;  // per vertex: its last search
  Points prior_normals;
  if (prior) {
    support_index = std::make_unique<detail::NearestPoints>(pb.Q, counting_samples(pb), 3 * kPriorSupportMm);
    support.resize(nv);
    support_memo.assign(static_cast<size_t>(nv), {});
  }

  if (o.observer && iteration_offset == 0 && !o.observer(level, 0, to_world(m, pb))) throw Cancelled();
  Points N(nv, 3), move(nv, 3);
  Eigen::VectorXd rhs(nv), d(nv);
  std::vector<Eigen::Triplet<double>> trip;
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
  double best_move = std::numeric_limits<double>::infinity();
  int best_step = 0;
  for (int step = 1; step <= max_steps; ++step) {
    const Points X0 = m.V;
    N = vertex_normals(m);
    trip.assign(pattern.begin(), pattern.end());
    rhs.setZero();
    // Data term (Eqs. 5–7 as an energy): every sample q pulls the triangle
    // holding its closest surface point along the surface normal there; its
    // residual after a move d is r_q - sum_k b_k (n_q . n_k) d_k.
    const double gnc = robust ? st.gnc : 1.0;
    for (Eigen::Index q = 0; q < np; ++q) {
      const int t = st.asg.tri[static_cast<size_t>(q)];
      const Eigen::Vector3d& b = st.asg.bary[static_cast<size_t>(q)];
      int idx[3];
      Eigen::Vector3d foot = Eigen::Vector3d::Zero(), nf = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        idx[k] = topo.T(t, k);
        foot += b(k) * m.V.row(idx[k]).transpose();
        nf += b(k) * N.row(idx[k]).transpose();
      }
      const double len = nf.norm();
      if (!(len > 1e-12)) continue;
      nf /= len;
      const double r = nf.dot(pb.Q.row(q).transpose() - foot);
      if (robust) {
        const double u = r / (gnc * pb.robust_scale(q));
        const double c = 1.0 / (1.0 + u * u);
        st.rho(q) = c * c;  // Geman–McClure: a gross outlier all but drops out
      } else {
        st.rho(q) = 1.0;
      }
      const double w = gamma * pb.data_weight(q) * pb.set_aside(q) * st.rho(q);
      double g[3];
      for (int k = 0; k < 3; ++k) g[k] = b(k) * nf.dot(N.row(idx[k]).transpose());
      for (int k = 0; k < 3; ++k) {
        rhs(idx[k]) += w * g[k] * r;
        for (int l = 0; l < 3; ++l) trip.emplace_back(idx[k], idx[l], w * g[k] * g[l]);
      }
    }
    // The nearest plausible shape for this step (docs/method.md, "Shape
    // prior"), and how far each vertex is from the contours.
    Eigen::VectorXd prior_rest;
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
    // Internal energy (Eqs. 1–2 as an energy): for every edge the V-spring
    // offset h_ij = (p_j - p_i).(n_i + n_j) / (1 + n_i.n_j) becomes
    // h_ij + d_j - d_i after the move; the membrane term is
    // lambda_1 [ 1/2 sum_ij w_ij (d_i - d_j)^2 - sum_i d_i sum_j w_ij h_ij ],
    // stationary exactly where Eq. 2's average of h_ij vanishes (the seed's
    // fixed point); w_ij = edge / |p_j - p_i| (Eq. 1's weight, made
    // dimensionless). The Laplacian baseline uses h_ij = (p_j - p_i).n_i.
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Eigen::Vector3d pi = m.V.row(i).transpose(), ni = N.row(i).transpose();
      const int k0 = topo.adj.offsets[static_cast<size_t>(i)], k1 = topo.adj.offsets[static_cast<size_t>(i) + 1];
      for (int k = k0; k < k1; ++k) {
        const int j = topo.adj.neighbors[static_cast<size_t>(k)];
        const Eigen::Vector3d e = m.V.row(j).transpose() - pi, nj = N.row(j).transpose();
        const double len = e.norm(), denom = 1.0 + ni.dot(nj);
        // Neighbours whose normals nearly oppose (a fold) say nothing
        // reliable about the circle through both; skipped, as in Eq. 1's guard.
        if (!(len > 0) || denom <= 0.2) continue;
        const double w = edge / len;
        const double h = laplacian ? e.dot(ni) : e.dot(ni + nj) / denom;
        const double c = laplacian ? ni.dot(nj) : 1.0;
        trip.emplace_back(static_cast<int>(i), static_cast<int>(i), lambda1 * w);
        trip.emplace_back(static_cast<int>(i), j, -lambda1 * w * c);
        rhs(i) += lambda1 * w * h;
        // With a prior, the membrane's rest state is the plausible shape's
        // offset instead of 0: in the gaps the surface continues with the
        // prior's curvature (not its position).
        if (prior && !laplacian) {
          const Eigen::Vector3d ep = (prior_target.row(j) - prior_target.row(i)).transpose();
          const Eigen::Vector3d npi = prior_normals.row(i).transpose(), npj = prior_normals.row(j).transpose();
          const double dp = 1.0 + npi.dot(npj);
          if (dp > 0.2) rhs(i) -= lambda1 * w * prior_rest(i) * ep.dot(npi + npj) / dp;
        }
      }
    }
    // A small diagonal keeps the system definite where nothing else pins a
    // vertex (it also damps the step, as in Levenberg–Marquardt).
    const double damp = 1e-6 * (lambda1 + gamma);
    for (Eigen::Index i = 0; i < nv; ++i) trip.emplace_back(static_cast<int>(i), static_cast<int>(i), damp);
    H.setFromTriplets(trip.begin(), trip.end());
    if (!analysed) {
      ldlt.analyzePattern(H);
      analysed = true;
    }
    ldlt.factorize(H);
    if (ldlt.info() != Eigen::Success) break;
    d = ldlt.solve(rhs);
    const double dmax = d.cwiseAbs().maxCoeff();
    if (!std::isfinite(dmax)) break;
    const double scale = dmax > kMaxStepEdges * edge ? kMaxStepEdges * edge / dmax : 1.0;
    for (Eigen::Index i = 0; i < nv; ++i) m.V.row(i) += (scale * d(i)) * N.row(i);
    // Eqs. 3–4: tangential springs even the vertex spacing; they change
    // the shape only to second order.
    // Only while the shape still changes a lot: once the steps are small,
    // sliding vertices would only perturb the converging normals.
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
    const bool final_scale = gnc <= 1.0;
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
    out.iterations = step;
    if (!m.V.allFinite() || m.V.rowwise().norm().maxCoeff() > reach) {
      m.V = X0;
      break;
    }
    if (o.observer && !o.observer(level, iteration_offset + step, to_world(m, pb))) throw Cancelled();
    // Graduated non-convexity: the scale shrinks once the fit at the
    // current scale has (nearly) settled.
    if (robust && st.gnc > 1.0) {
      st.gnc = std::max(1.0, 0.5 * st.gnc);
      aa_dG.clear();  // a new map: forget the mixing history
      aa_dF.clear();
      aa_have = false;
    }
    detail::retriangulate(m, topo);
    // After a small step almost every sample keeps its triangle.
    if (scale * dmax < kLocalReassignEdges * edge) detail::reassign(m, topo, pb.Q, st.asg);
    else detail::assign(m, topo, pb.Q, st.asg);
    if (scale * dmax < tol && final_scale) {
      out.converged = true;
      break;
    }
    // A limit cycle (closest-point assignments flipping, noisy exact input)
    // does not converge however long it runs: stop once the largest move has
    // not improved for kStallSteps steps at the final robust scale.
    if (final_scale) {
      if (scale * dmax < best_move) { best_move = scale * dmax; best_step = step; }
      else if (step - best_step >= kStallSteps) break;
    }
  }
  return out;
}

void sample_residuals(const QuadMesh& m, const Problem& pb, detail::Assignment& asg, Eigen::VectorXd& signed_dist,
                      Eigen::VectorXd& dist, Points& normals);

/// The coarsest template resolution of the warm-up: n / 2^k, at least 2.
int template_resolution(const FitOptions& o) {
  int coarse = o.resolution;
  while (coarse % 2 == 0 && coarse > 2) coarse /= 2;
  return coarse;
}

/// The template at the warm-up's coarsest resolution, placed on the samples
/// that count (data weight and set-aside weight > 0; all if fewer than 3).
QuadMesh cold_template(const Problem& pb, const FitOptions& o) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q)
    if (pb.data_weight(q) > 0 && pb.set_aside(q) >= 1) kept.push_back(q);
  EllipsoidFrame frame = pb.local_frame;  // all samples count: the frame of make_problem
  if (kept.size() >= 3 && kept.size() < static_cast<size_t>(pb.Q.rows())) {
    Points K(static_cast<Eigen::Index>(kept.size()), 3);
    for (size_t k = 0; k < kept.size(); ++k) K.row(static_cast<Eigen::Index>(k)) = pb.Q.row(kept[k]);
    frame = initial_frame(K);
  }
  return place_on_frame(quad_sphere(template_resolution(o)), frame);
}

/// The base level's start, canonical frame, with st.asg.hint set for pb.Q:
/// with a prior, M0 is its mean shape placed on the samples that count (and
/// st's prior fit starts there); otherwise the template at the coarsest
/// resolution (cold_template) fitted coarse to fine up to the base
/// resolution (the warm-up, level -1). iter_total (if not null) counts the
/// warm-up's steps.
QuadMesh cold_start(const Problem& pb, SolveState& st, const FitOptions& o, bool robust, double stiffness, int* iter_total) {
  QuadMesh m;
  if (pb.prior) {
    st.prior_fit = place_prior(pb, *pb.prior, o);
    st.have_prior_fit = true;
    // The warm-up starts from the placed mean at the coarsest resolution:
    // Catmull–Clark keeps the coarse vertices first, so the first vertices
    // of the base mesh are the coarse template's.
    m = quad_sphere(template_resolution(o));
    m.V = st.prior_fit.shape.topRows(m.V.rows());
  } else {
    m = cold_template(pb, o);
  }
  detail::nearest_vertices_brute(m.V, pb.Q, st.asg.hint);
  for (int r = template_resolution(o); r < o.resolution; r *= 2) {
    const LevelStats w = solve_level(m, pb, st, o, robust, 10 * o.tolerance_mm, std::min(o.max_iterations, kWarmUpSteps), -1,
                                     iter_total ? *iter_total : 1, stiffness);
    if (iter_total) *iter_total += w.iterations;
    m = catmull_clark(m);  // keeps the old vertices first: the nearest-vertex hints stay valid
  }
  return m;
}

/// Where two contours cross and contradict each other by more than their
/// uncertainties allow, the fitted surface may have sided with the wrong
/// one (a smooth bulge costs the V-spring little). Let the neighbours
/// decide: fit the base level again without either contour, and the one
/// further from that surface at the crossing loses; its stretch around the
/// crossing that stays more than half the conflict threshold away from that
/// surface is set aside (Problem::set_aside), the other keeps its weight.
/// Returns whether anything was set aside.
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

/// Whether the mesh folds somewhere: two quads sharing an edge whose normals
/// (diagonal cross products) point more than 90 degrees apart. A fold is
/// never a plausible organ; it precedes self-intersection.
bool folded(const QuadMesh& m) {
  const Eigen::Index nf = m.F.rows();
  Points FN(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d d0 = (m.V.row(m.F(f, 2)) - m.V.row(m.F(f, 0))).transpose();
    const Eigen::Vector3d d1 = (m.V.row(m.F(f, 3)) - m.V.row(m.F(f, 1))).transpose();
    const Eigen::Vector3d n = d0.cross(d1);
    FN.row(f) = (n.norm() > 0 ? n.normalized() : n).transpose();
  }
  std::vector<std::pair<std::pair<int, int>, int>> edges;
  edges.reserve(static_cast<size_t>(4 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 4; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 4);
      edges.push_back({{std::min(a, b), std::max(a, b)}, static_cast<int>(f)});
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i + 1 < edges.size(); ++i)
    if (edges[i].first == edges[i + 1].first && FN.row(edges[i].second).dot(FN.row(edges[i + 1].second)) < 0) return true;
  return false;
}

/// Signed distance of every sample to the surface `m` along the surface
/// normal at its closest point (canonical frame, mm; > 0 outside), and that
/// normal.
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

/// The whole fit from a start mesh at the base resolution (warm start) or,
/// if `start` is null, from the template with a coarse-to-fine warm-up.
FitResult run_fit(const std::vector<Contour>& contours, const FitOptions& o, const QuadMesh* warm_world) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options(o);
  Problem pb = make_problem(contours, o);
  FitResult res;
  FitReport& rep = res.report;
  rep.warnings = pb.warnings;
  if (o.prior && o.prior->resolution == o.resolution) pb.prior = o.prior.get();
  else if (o.prior)
    rep.warnings.push_back("the shape prior was not used: it is built for template resolution " +
                           std::to_string(o.prior->resolution) + ", the fit's is " + std::to_string(o.resolution));
  // A warm start from a mesh of other connectivity than the model's cannot
  // use the model's correspondence: start cold.
  if (pb.prior && warm_world &&
      (warm_world->F.rows() != pb.prior->F.rows() || (warm_world->F.array() != pb.prior->F.array()).any()))
    warm_world = nullptr;
  rep.contour_points = static_cast<int>(pb.Q.rows());
  rep.contour_uncertainty_mm = pb.contour_sigma;
  SolveState st;
  // Graduated non-convexity: the robust scale starts wide (every point
  // counts) and halves each step, so the first steps find the consensus
  // and the later ones let what contradicts it drop out.
  // A warm start begins near the answer: its residuals already tell the
  // outliers, so it starts at the final scale.
  st.gnc = o.robust && !warm_world ? kRobustStartFactor : 1.0;
  QuadMesh m;
  int iter_total = 0;
  // The base level from the template (cold) or from the previous surface.
  double stiffness = 1.0;  // raised where the contours would fold the surface
  auto fit_base = [&](bool cold) {
    if (!cold) {
      m = {to_local(warm_world->V, pb), warm_world->F};
      detail::nearest_vertices_brute(m.V, pb.Q, st.asg.hint);
    } else {
      // Coarse-to-fine warm-up: fit the template at n / 2^k first and prolong
      // by Catmull–Clark, whose connectivity at 2n is that of the n-template;
      // or, with a prior, its placed mean shape.
      m = cold_start(pb, st, o, o.robust, stiffness, &iter_total);
    }
    LevelStats b = solve_level(m, pb, st, o, o.robust, o.tolerance_mm, o.max_iterations, 0, iter_total, stiffness);
    iter_total += b.iterations;
    return b;
  };
  const auto stiffen = [&]() {
    stiffness *= kFoldStiffening;
    rep.warnings.push_back("the contours would fold the surface (a sharp bulge between nearby contours); the surface was "
                           "stiffened " + fmt(stiffness) + "x there to keep it a plausible, self-intersection-free shape");
  };
  rep.warm_started = warm_world != nullptr;
  LevelStats s = fit_base(warm_world == nullptr);
  for (int round = 0; o.robust && round < kJudgeRounds && judge_conflicts(m, pb, st, o); ++round) {
    // Contradicted stretches were set aside: fit the base level again, from
    // the template (pulling a surface back out of a bulge it had followed,
    // along normals that point sideways there, could fold it), with the
    // robust scale wide again. A stretch the surface had followed may now
    // show conflicts of its own: another round.
    st.gnc = kRobustStartFactor;
    st.rho.setOnes();
    // ... from a template placed on what is kept (cold_template): where
    // nothing else is drawn the surface stays near its start, and a start
    // sized to include the set-aside stretch would keep its bulge.
    s = fit_base(true);
  }
  for (int attempt = 0; attempt < kFoldRetries && folded(m); ++attempt) {
    stiffen();
    // A warm start begins near the answer: its residuals already tell the
  // outliers, so it starts at the final scale.
  st.gnc = o.robust && !warm_world ? kRobustStartFactor : 1.0;
    st.rho.setOnes();
    s = fit_base(true);
  }
  rep.iterations_per_level.push_back(s.iterations);
  res.base_mesh = to_world(m, pb);
  for (int level = 1; level <= o.levels; ++level) {
    const QuadMesh coarser = m;
    const SolveState before = st;
    m = catmull_clark(coarser);
    s = solve_level(m, pb, st, o, o.robust, o.tolerance_mm, o.max_iterations, level, iter_total, stiffness);
    iter_total += s.iterations;
    for (int attempt = 0; attempt < kFoldRetries && folded(m); ++attempt) {
      stiffen();
      st = before;
      m = catmull_clark(coarser);
      s = solve_level(m, pb, st, o, o.robust, o.tolerance_mm, o.max_iterations, level, iter_total, stiffness);
      iter_total += s.iterations;
    }
    rep.iterations_per_level.push_back(s.iterations);
  }
  rep.converged = s.converged;
  rep.iterations = iter_total;
  Eigen::VectorXd signed_dist, dist;
  Points normals;
  sample_residuals(m, pb, st.asg, signed_dist, dist, normals);
  rep.residual_rms_mm = dist.size() ? std::sqrt(dist.squaredNorm() / static_cast<double>(dist.size())) : 0;
  rep.residual_max_mm = dist.size() ? dist.maxCoeff() : 0;
  // Per contour: mean robust weight; per drawn point: the weight of the
  // nearest sample along the arc.
  const Eigen::VectorXd rho = o.robust ? Eigen::VectorXd(st.rho.cwiseProduct(pb.set_aside)) : Eigen::VectorXd::Ones(pb.Q.rows());
  rep.contour_weights.assign(contours.size(), 1.0);
  rep.point_weights.resize(contours.size());
  for (size_t c = 0; c < contours.size(); ++c) {
    const int a = pb.samples.offsets[c], b = pb.samples.offsets[c + 1];
    if (b > a) rep.contour_weights[c] = rho.segment(a, b - a).mean();
    const std::vector<double>& ia = pb.samples.input_arc[c];
    rep.point_weights[c].resize(ia.size());
    int k = a;
    for (size_t p = 0; p < ia.size(); ++p) {
      while (k + 1 < b && std::abs(pb.samples.arc[static_cast<size_t>(k) + 1] - ia[p]) <= std::abs(pb.samples.arc[static_cast<size_t>(k)] - ia[p])) ++k;
      rep.point_weights[c][p] = rho(k);
    }
  }
  if (o.robust) {
    detail::ConflictInput ci{pb.Q, pb.samples, signed_dist, rho, normals, pb.contour_sigma, pb.ids, o.consensus_window_mm,
                             o.robust_scale_mm};
    rep.conflicts = detail::find_conflicts(ci);
    for (Conflict& c : rep.conflicts) c.at = pb.R * c.at + pb.t;  // canonical -> world
    for (const Conflict& c : rep.conflicts) {
      const int other = c.downweighted == c.contour_a ? c.contour_b : c.contour_a;
      rep.warnings.push_back("contours " + std::to_string(c.contour_a) + " and " + std::to_string(c.contour_b) + " disagree by " +
                             fmt(c.gap_mm) + " mm near (" + fmt(c.at.x()) + ", " + fmt(c.at.y()) + ", " + fmt(c.at.z()) +
                             ") mm; contour " + std::to_string(c.downweighted) + " (points " + std::to_string(c.first_point + 1) +
                             "-" + std::to_string(c.last_point + 1) + ") counts less there, contour " + std::to_string(other) +
                             " and its neighbours agree");
    }
  }
  if (pb.prior && st.have_prior_fit) {
    rep.prior_used = true;
    rep.prior_scale = st.prior_fit.T.scale;
    for (Eigen::Index k = 0; k < st.prior_fit.b.size(); ++k)
      rep.prior_mode_sd.push_back(st.prior_fit.b(k) / std::sqrt(pb.prior->variances(k)));
  }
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
    const std::string name = "contour " + std::to_string(contour_id(contours, c));
    const double u = contours[c].uncertainty_mm;
    if (!std::isnan(u) && !(u >= 0 && std::isfinite(u)))
      throw InputError(InputProblem::BadOption, name + ": uncertainty must be a finite number >= 0 mm, got " + fmt(u),
                       static_cast<int>(c));
    if (P.rows() < 2)
      throw InputError(InputProblem::TooFewPoints,
                       name + " has " + std::to_string(P.rows()) + " point(s); a contour needs at least 2",
                       static_cast<int>(c));
    for (Eigen::Index p = 0; p < P.rows(); ++p)
      for (int k = 0; k < 3; ++k) {
        const double x = P(p, k);
        if (!std::isfinite(x))
          throw InputError(InputProblem::NonFinite,
                           name + ", point " + std::to_string(p + 1) + ": coordinate is not a finite number",
                           static_cast<int>(c), static_cast<int>(p));
        if (std::abs(x) > kAbsurdMm)
          throw InputError(InputProblem::Absurd,
                           name + ", point " + std::to_string(p + 1) + ": coordinate " + fmt(x) +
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

QuadMesh base_template(int resolution) {
  FitOptions o;
  o.resolution = resolution;
  QuadMesh m = quad_sphere(template_resolution(o));
  for (int r = template_resolution(o); r < resolution; r *= 2) {
    m = catmull_clark(m);
    m.V.rowwise().normalize();
  }
  return m;
}

FitResult fit_contours(const std::vector<Contour>& contours, const FitOptions& options) {
  return run_fit(contours, options, nullptr);
}

std::vector<double> point_surface_distances(const TriMesh& mesh, const Points& points) {
  // Reuse the fitter's local search on a quad-free topology: triangles only.
  std::vector<double> out(static_cast<size_t>(points.rows()), 0.0);
  if (points.rows() == 0) return out;
  detail::Topology topo;
  topo.adj = vertex_neighbors(mesh.F, static_cast<int>(mesh.V.rows()));
  topo.T = mesh.F;
  detail::index_vertex_triangles(topo, static_cast<int>(mesh.V.rows()));
  detail::Assignment a;
  detail::nearest_vertices_brute(mesh.V, points, a.hint);
  QuadMesh holder;  // assign() reads positions only
  holder.V = mesh.V;
  detail::assign(holder, topo, points, a);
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
