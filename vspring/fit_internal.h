// vspring/fit_internal.h — internal to vspring: what the parts of one fit
// share. A fit (deform.cpp, run_fit) is made of:
//   problem.cpp     the input: contours -> samples in a canonical frame, their
//                   weights and sigmas; check_contours, resample_polyline
//   robust.cpp      robust weights and their schedule, and the contours'
//                   own disagreement: the estimated sigma and the stretches
//                   that another contour contradicts (the only ones a robust
//                   weight may touch)
//   energy.cpp      the energy: the linearised system of one outer step
//   solve_level.cpp the outer loop of one level (trust radius, Anderson
//                   acceleration, robust schedule, convergence)
//   prior_term.cpp  the shape prior's placement and refined target
//   judge.cpp       judging conflicts, and the report's set-aside and
//                   not-reached stretches
// Everything here works in the fit's canonical frame (Problem::R, t map it
// to world mm) unless it says otherwise.
#pragma once

#include "vspring/closest_point.h"
#include "vspring/conflicts.h"
#include "vspring/deform.h"
#include "vspring/shape_model.h"
#include "vspring/template.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace vspring::detail {

/// sigma_0: the noise floor added (in quadrature) to every contour's sigma,
/// so that sigma = 0 (exact input) gives a finite data weight: the surface
/// then interpolates the contours as closely as the mesh can. 0.15 mm: at
/// 0.05 the data term was so stiff that exact cuts of real glands made the
/// closest-point iteration cycle (13 of 32 fits at the iteration cap), with
/// the same residual (0.04 mm rms) as at 0.15, where all 32 converge
/// (docs/method.md, "The outer loop").
constexpr double kExactSigmaMm = 0.15;
/// A point's robust scale is max(robust_scale_mm, kRobustSigmas * sigma).
constexpr double kRobustSigmas = 3.0;
/// The robust scale of the first step, as a multiple of the final one.
constexpr double kRobustStartFactor = 8.0;
/// The weight left to a stretch that the neighbours contradict.
constexpr double kSetAsideWeight = 1e-3;
/// Weight of the internal energy (docs/method.md, "Objective"): lambda
/// (1/mm) per unit normal_spring.
constexpr double kMembranePerAlpha = 10.0;
/// Length (mm) over which a contour supports the surface (the prior's
/// support; docs/method.md, "Shape prior").
constexpr double kPriorSupportMm = 6.0;
/// Weight of an unsupported vertex in the projection onto the model.
constexpr double kPriorFitFloor = 0.02;
/// The per-coordinate noise (mm) the projection onto the model allows.
constexpr double kPriorProjectionMm = 15.0;

/// x with 4 significant digits, for messages.
std::string fmt(double x);
/// Throws InputError(BadOption) for an option outside its range.
void check_options(const FitOptions& o);

// ------------------------------------------------------------ problem.cpp

/// The contour samples in a canonical frame (origin at the initial
/// ellipsoid's centre, axes along its principal axes): the whole fit runs
/// there, so that a rigid motion of the input moves the result with it
/// exactly, up to rounding.
struct Problem {
  Points Q;                    ///< #P by 3, canonical frame
  Eigen::Matrix3d R;           ///< world = R * local + t
  Eigen::Vector3d t;
  EllipsoidFrame local_frame;  ///< initial ellipsoid in the canonical frame
  Samples samples;             ///< which contour, arc length, input index of every sample
  Eigen::VectorXd ds;          ///< #P: the arc length (mm) each sample stands for
  Eigen::VectorXd data_weight; ///< #P: ds / (sigma^2 + sigma_0^2), 1/mm (docs/method.md, "Objective")
  Eigen::VectorXd robust_scale;  ///< #P: mm
  Eigen::VectorXd set_aside;     ///< #P: 1, or kSetAsideWeight for a stretch the neighbours contradict (judge_conflicts)
  /// #P: 1 where another contour contradicts the sample (a crossing whose
  /// gap exceeds the pair's threshold; mark_contested): only there may a
  /// robust weight fall below 1. 0 elsewhere.
  Eigen::VectorXd contested;
  /// The crossings beyond their pair's conflict threshold (mark_contested);
  /// the report's set-aside entries name them.
  std::vector<CrossingGap> contradictions;
  std::vector<double> contour_sigma;
  std::vector<bool> sigma_stated;  ///< per contour: its own uncertainty_mm (not the fit's default)
  std::vector<int> ids;
  std::vector<std::string> warnings;
  const ShapeModel* prior = nullptr;  ///< the shape prior, if it takes part (run_fit)
};

Points to_world(const Points& local, const Problem& pb);
Points to_local(const Points& world, const Problem& pb);
QuadMesh to_world(const QuadMesh& m, const Problem& pb);
/// The id messages use: Contour::id, or the 1-based position.
int contour_id(const std::vector<Contour>& contours, size_t c);
/// The problem of a fit. A contour without its own sigma gets
/// FitOptions::uncertainty_mm, or (NaN: to be estimated) the hand-drawn
/// default until set_contour_sigma gives it the estimate.
Problem make_problem(const std::vector<Contour>& contours, const FitOptions& o);
/// Gives contour c the sigma `sigma_mm` (data weights and robust scales).
void set_contour_sigma(Problem& pb, size_t c, double sigma_mm, const FitOptions& o);
/// Per drawn point of contour c: its nearest sample along the arc (global
/// sample index), how a drawn point takes a sample's weight or closest point.
std::vector<int> nearest_samples(const Samples& s, size_t c);
/// The samples that count (data weight and set-aside weight > 0).
std::vector<Eigen::Index> counting_samples(const Problem& pb);

// ------------------------------------------------------------- robust.cpp

/// Geman–McClure weight of a residual r at scale s: (1 / (1 + (r/s)^2))^2.
inline double robust_weight(double r, double scale) {
  const double u = r / scale;
  const double c = 1.0 / (1.0 + u * u);
  return c * c;
}

/// The contours' own disagreement (docs/method.md, "The smoothing from the
/// contours"): at every place where two contours on intersecting planes
/// cross, how far apart they pass across the boundary.
struct UncertaintyEstimate {
  double sigma_mm = 0;  ///< robust spread of one contour's error across the boundary: the larger of the two below
  double crossing_sigma_mm = 0;   ///< from the gaps where contours cross
  double roughness_sigma_mm = 0;  ///< from the lines' point-to-point roughness (independent errors)
  int crossings = 0;    ///< how many crossings it was measured at
  bool ok = false;      ///< enough crossings (kMinCrossingsForSigma)
};
/// At least this many crossings are needed to estimate sigma.
constexpr int kMinCrossingsForSigma = 5;
/// sigma from the crossings' gaps: g = |e_a - e_b| with e ~ N(0, sigma^2)
/// each, so median(g) = 0.6745 sqrt(2) sigma; and from the lines' own
/// roughness (median second difference across the line, 0.6745 sqrt(6)
/// sigma for independent errors); the larger. Uses the initial ellipsoid's
/// normals only to tell the two ends of a common line apart.
UncertaintyEstimate estimate_uncertainty(const Problem& pb, const std::vector<Contour>& contours, double window_mm);
/// The crossings whose gap exceeds the pair's conflict threshold
/// max(robust_scale_mm, kConflictSigmas sqrt(sigma_a^2 + sigma_b^2)): where
/// one contour contradicts another.
std::vector<CrossingGap> contradictions(const Problem& pb, const FitOptions& o);
/// Fills pb.contradictions, and pb.contested: the samples within
/// kContestArcMm of arc of a contradiction, on both contours. Returns how
/// many samples are contested.
int mark_contested(Problem& pb, const FitOptions& o);
/// Contested samples keep this arc length (mm) either side of the crossing.
constexpr double kContestArcMm = 10.0;

// ------------------------------------------------------------- energy.cpp

struct LevelStats {
  int iterations = 0;
  bool converged = false;
};

/// What the outer steps carry from one step (and level) to the next.
struct SolveState {
  Assignment asg;
  Eigen::VectorXd rho;      ///< #P robust weights in [0, 1] (1 wherever nothing contradicts the sample)
  double gnc = 1;           ///< robust scale multiplier (graduated non-convexity), 1 = final
  ModelFit prior_fit;       ///< the nearest plausible shape (model -> canonical frame), base level
  bool have_prior_fit = false;
};

/// The prior's part of one step (empty target: no prior).
struct PriorRest {
  const Points* target = nullptr;   ///< the nearest plausible shape, #V by 3
  const Points* normals = nullptr;  ///< its vertex normals
  const Eigen::VectorXd* rest = nullptr;  ///< per vertex: how much its curvature counts, [0, 1]
};

/// One outer step's linearisation about the current mesh (normals N,
/// assignment st.asg): the triplets and right-hand side of the symmetric
/// positive-definite system for one normal offset per vertex (data term
/// Eqs. 5–7, V-spring Eqs. 1–2; docs/method.md, "Objective"). The V-spring
/// term is linearised with the normals held: the outer loop is the seed's
/// fixed-point iteration (Eq. 8), not the descent of one energy (the
/// offsets h_ij move with the normals). `update_rho`: recompute st.rho from
/// the residuals first (robust, at scale st.gnc * robust_scale, contested
/// samples only; 1 elsewhere).
struct StepSystem {
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs;
};
void assemble_step(const QuadMesh& m, const Points& N, const Topology& topo, const Problem& pb, SolveState& st,
                   const FitOptions& o, bool robust, bool update_rho, double lambda1, double edge, const PriorRest& prior,
                   const std::vector<Eigen::Triplet<double>>& pattern, StepSystem& out);

// -------------------------------------------------------- solve_level.cpp

/// Minimises the fit's energy on `m` (canonical frame) by outer steps
/// (docs/method.md, "The outer loop"). Stops when the largest normal move is
/// below `tol` with the robust scale at its final value, or after
/// `max_steps`.
LevelStats solve_level(QuadMesh& m, const Problem& pb, SolveState& st, const FitOptions& o, bool robust, double tol,
                       int max_steps, int level, int iteration_offset, double stiffness = 1.0);

// -------------------------------------------------------- prior_term.cpp

/// M0 with a prior: the model's mean shape placed on the samples that count.
ModelFit place_prior(const Problem& pb, const ShapeModel& model, const FitOptions& o);
/// Catmull–Clark of a shape on the model's quads up to `vertices`; empty if
/// it never reaches it.
Points refined_prior(const ShapeModel& model, const Points& base, Eigen::Index vertices);

// -------------------------------------------------------------- deform.cpp

/// The coarsest template resolution of the warm-up: n / 2^k, at least 2.
int template_resolution(const FitOptions& o);
/// The base level's start (cold): the template placed on the samples that
/// count, fitted coarse to fine, or the prior's placed mean.
QuadMesh cold_start(const Problem& pb, SolveState& st, const FitOptions& o, bool robust, double stiffness, int* iter_total);

// -------------------------------------------------------------- judge.cpp

/// Signed distance of every sample to the surface `m` along the surface
/// normal at its closest point (mm; > 0 outside), its absolute value, and
/// that normal.
void sample_residuals(const QuadMesh& m, const Problem& pb, Assignment& asg, Eigen::VectorXd& signed_dist,
                      Eigen::VectorXd& dist, Points& normals);
/// Judges the crossing conflicts: the neighbours decide which of two
/// contradicting contours is set aside. Returns whether anything was.
bool judge_conflicts(const QuadMesh& m, Problem& pb, SolveState& st, const FitOptions& o);
/// The report's set_aside and not_reached entries (and their warnings),
/// on the points as drawn: a run of points whose weight (rep.point_weights)
/// is below 1/2 is set aside, with the contours it disagrees with; a run
/// further from the final surface `m` (canonical frame) than max(2 mm,
/// 4 sigma) and not set aside is not reached. `asg`: the samples'
/// assignment on `m` (the drawn points' closest-point search starts there).
/// Needs rep.point_weights and rep.conflicts.
void summarise_stretches(const Problem& pb, const std::vector<Contour>& contours, const QuadMesh& m, const Assignment& asg,
                         const FitOptions& o, FitReport& rep);

}  // namespace vspring::detail
