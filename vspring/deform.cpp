// V-Spring deformation (seed Sec. 2.2.3): one fit from start to report.
// The parts it is made of are listed in vspring/fit_internal.h (input,
// robust weights and the contours' disagreement, energy, outer loop, prior,
// judging); docs/method.md explains the choices, and the comments point to
// the equation each step implements.
#include "vspring/deform.h"

#include "vspring/errors.h"
#include "vspring/fit_internal.h"
#include "vspring/subdivision.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace vspring {
namespace detail {
namespace {

/// Outer steps of each coarse warm-up level.
constexpr int kWarmUpSteps = 2;
/// A folded surface is fitted again with the internal energy this many
/// times stronger, at most kFoldRetries times.
constexpr double kFoldStiffening = 4.0;
constexpr int kFoldRetries = 3;
/// Rounds of judging and refitting.
constexpr int kJudgeRounds = 3;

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

}  // namespace

/// The coarsest template resolution of the warm-up: n / 2^k, at least 2.
int template_resolution(const FitOptions& o) {
  int coarse = o.resolution;
  while (coarse % 2 == 0 && coarse > 2) coarse /= 2;
  return coarse;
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

/// The whole fit from a start mesh at the base resolution (warm start) or,
/// if `start` is null, from the template with a coarse-to-fine warm-up.
namespace {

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
  // The smoothing from the contours (docs/method.md): sigma of the contours
  // without their own, estimated from how far apart they pass where they
  // cross. A sigma the contour or the options state wins.
  const UncertaintyEstimate est = estimate_uncertainty(pb, contours, o.consensus_window_mm);
  rep.uncertainty_crossings = est.crossings;
  if (est.ok) rep.uncertainty_estimated_mm = est.sigma_mm;
  const bool any_unstated = std::find(pb.sigma_stated.begin(), pb.sigma_stated.end(), false) != pb.sigma_stated.end();
  if (!any_unstated) rep.uncertainty_source = "stated";
  else if (!std::isnan(o.uncertainty_mm)) rep.uncertainty_source = "option";
  else if (est.ok) {
    rep.uncertainty_source = "estimated";
    for (size_t c = 0; c < contours.size(); ++c)
      if (!pb.sigma_stated[c]) set_contour_sigma(pb, c, est.sigma_mm, o);
  } else {
    rep.uncertainty_source = "default";  // make_problem gave them kHandDrawnUncertaintyMm
  }
  rep.contour_uncertainty_mm = pb.contour_sigma;
  // Only where another contour contradicts a sample may its weight fall.
  const bool contested = mark_contested(pb, o) > 0;
  SolveState st;
  // Graduated non-convexity (contested stretches only): the robust scale
  // starts wide (every point counts) and halves each time the fit has
  // settled, so the first steps find the consensus and the later ones let
  // what contradicts it drop out. A warm start begins near the answer: its
  // residuals already tell the outliers, so it starts at the final scale.
  st.gnc = o.robust && contested && !warm_world ? kRobustStartFactor : 1.0;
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
  for (int round = 0; o.robust && contested && round < kJudgeRounds && judge_conflicts(m, pb, st, o); ++round) {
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
    st.gnc = o.robust && contested ? kRobustStartFactor : 1.0;
    st.rho.setOnes();
    s = fit_base(true);
  }
  rep.iterations_per_level.push_back(s.iterations);
  bool all_converged = s.converged;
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
    all_converged = all_converged && s.converged;
  }
  rep.converged = all_converged;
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
    const std::vector<int> nearest = nearest_samples(pb.samples, c);
    rep.point_weights[c].resize(nearest.size());
    for (size_t p = 0; p < nearest.size(); ++p) rep.point_weights[c][p] = rho(nearest[p]);
  }
  if (o.robust) {
    detail::ConflictInput ci{pb.Q, pb.samples, signed_dist, rho, normals, pb.contour_sigma, pb.ids, o.consensus_window_mm,
                             o.robust_scale_mm};
    rep.conflicts = detail::find_conflicts(ci);
    for (Conflict& c : rep.conflicts) c.at = pb.R * c.at + pb.t;  // canonical -> world
  }
  // Nothing drawn is left in silence: one entry per set-aside stretch, and
  // every other stretch the surface did not reach.
  summarise_stretches(pb, contours, m, st.asg, o, rep);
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
}  // namespace detail

using detail::run_fit;
using detail::template_resolution;

// ------------------------------------------------------------- public API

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
