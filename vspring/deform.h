// vspring/deform.h — V-Spring fitting of the quad-sphere template to 3D
// contour polylines (seed Sec. 2.2.3, Eqs. 1–8), with Catmull–Clark
// refinement and a re-fit at each level. docs/method.md says how the printed
// equations were made sound and why.
#pragma once

#include "vspring/mesh.h"
#include "vspring/shape_model.h"

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vspring {

/// One user-drawn contour: a 3D polyline in world mm, open (a partial
/// stretch of boundary) or closed (a full loop).
struct Contour {
  Points points;        ///< #P by 3, world mm, in drawing order
  bool closed = false;  ///< true if the last point connects to the first
  /// Standard deviation (mm) of the points' position across the boundary:
  /// how far the drawn line may be from the true boundary. NaN (default):
  /// FitOptions::uncertainty_mm. 0: exact (the surface interpolates it).
  double uncertainty_mm = std::numeric_limits<double>::quiet_NaN();
  /// The id that messages and conflicts use (the session's contour id);
  /// <= 0: the contour's 1-based position in the input.
  int id = 0;
};

/// The hand-drawn default contour uncertainty (mm), chosen by the noise
/// study in docs/validation.md ("Noise"): used for contours without their
/// own sigma when the fit cannot estimate one (fewer than 5 crossings of
/// contours on intersecting planes, e.g. only parallel slices).
constexpr double kHandDrawnUncertaintyMm = 1.0;

/// FitOptions::uncertainty_mm's default: estimate sigma from the contours'
/// own disagreement where they cross (docs/method.md, "The smoothing from
/// the contours").
constexpr double kEstimateUncertainty = std::numeric_limits<double>::quiet_NaN();

/// The internal (smoothing) springs.
enum class Smoothing {
  VSpring,    ///< the seed's V-spring: normal spring (Eqs. 1–2) + tangential spring (Eqs. 3–4)
  Laplacian,  ///< baseline: plain umbrella Laplacian smoothing (full vector, weight normal_spring), same external springs
};

/// Everything that steers a fit. Every field has a working default.
struct FitOptions {
  Smoothing smoothing = Smoothing::VSpring;  ///< internal springs; Laplacian is a baseline for comparisons
  int resolution = 8;               ///< template quads per cube-face edge: 6 n^2 quads (8 -> 384)
  int levels = 1;                   ///< Catmull–Clark levels after the base fit (0, 1, 2: 384 / 1,536 / 6,144 quads)
  double normal_spring = 0.5;       ///< alpha: weight of the V-spring internal energy, Eqs. 1–2 (curvature equalising; docs/method.md)
  double tangential_spring = 0.3;   ///< beta: step of the tangential spacing sweep, Eqs. 3–4
  double external_spring = 0.8;     ///< gamma: weight of the data term (contour springs, Eqs. 5–7)
  double sample_spacing_mm = 0.5;   ///< contours are resampled to this even arc-length spacing
  double tolerance_mm = 1e-3;       ///< stop when no vertex moved more than this (along its normal) in one step
  int max_iterations = 400;         ///< cap on the solver's outer steps per level
  /// Default uncertainty sigma (mm) of contours that do not state their own
  /// (Contour::uncertainty_mm); 0 = exact interpolation (synthetic input).
  /// NaN (the default, kEstimateUncertainty): estimated from where the
  /// contours cross (FitReport::uncertainty_estimated_mm), or
  /// kHandDrawnUncertaintyMm where they cross too rarely.
  double uncertainty_mm = kEstimateUncertainty;
  bool robust = true;               ///< down-weight, point by point, contour stretches that disagree with their neighbours
  double robust_scale_mm = 2.0;     ///< least robust scale (mm): a point's weight falls off beyond max(this, 3 sigma)
  double consensus_window_mm = 15;  ///< crossings of two contours further apart than this are not compared (conflicts)
  /// Anatomical prior (docs/method.md, "Shape prior"): the fit starts from
  /// the model's mean placed on the contours (instead of the ellipsoid), and
  /// a term pulls the surface toward the nearest plausible shape where no
  /// contour is near. Null: no prior. Used only when the model's resolution
  /// is the fit's (otherwise the report warns and the fit runs without it).
  /// The model's frame is the patient's (world LPS axes): contours must be
  /// in patient coordinates.
  std::shared_ptr<const ShapeModel> prior;
  double prior_weight = 1.0;        ///< strength of the prior term (0 = only the mean as start shape)
  /// Called once with (first level, 0, the placed template M0) before the
  /// first iteration, then with (level, iteration, current mesh) after every
  /// iteration (iterations counted across levels), world mm; return false
  /// to cancel (the fit then throws vspring::Cancelled). Level -1 is the
  /// coarse warm-up before the template level.
  std::function<bool(int level, int iteration, const QuadMesh& mesh)> observer;
};

/// Two contours that disagree where they cross by more than their
/// uncertainties allow (docs/method.md, "Conflicts").
struct Conflict {
  int contour_a = 0, contour_b = 0;  ///< ids (Contour::id, or 1-based position), a < b
  int index_a = 0, index_b = 0;      ///< 0-based positions in the input
  double gap_mm = 0;                 ///< how far apart the two contours pass, across the surface
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< where (world mm): between the two crossings
  int downweighted = 0;              ///< id of the contour whose stretch counts less (the one the others contradict)
  int downweighted_index = 0;        ///< its 0-based position
  /// The down-weighted stretch: input points [first_point, last_point] of
  /// that contour (indices into its Contour::points).
  int first_point = 0, last_point = 0;
};

/// A stretch of one contour that counts (almost) nothing in the fit,
/// because other contours contradict it (docs/method.md, "Robust weights and
/// conflicts"). One per stretch; the pairs are in FitReport::conflicts.
struct SetAside {
  int contour = 0;            ///< id
  int index = 0;              ///< 0-based position in the input
  int first_point = 0, last_point = 0;  ///< drawn points [first, last] (0-based; a closed contour's may wrap: first > last)
  double max_gap_mm = 0;      ///< the largest gap to a contour it disagrees with (where they cross)
  double distance_mm = 0;     ///< the stretch's largest distance from the fitted surface
  std::vector<int> against;   ///< ids of the contours it disagrees with, ascending
};

/// A stretch of a contour with its full weight that the surface did not
/// reach: further from it than max(2 mm, 4 sigma). Nothing contradicts it;
/// the fit could not follow it (FitReport::not_reached).
struct NotReached {
  int contour = 0;            ///< id
  int index = 0;              ///< 0-based position in the input
  int first_point = 0, last_point = 0;  ///< drawn points [first, last] (0-based; a closed contour's may wrap: first > last)
  double distance_mm = 0;     ///< largest distance from the fitted surface
  std::string cause;          ///< why, in words, with what may help
  int suggested_levels = -1;  ///< a Catmull–Clark level count that may reach it (-1: none suggested)
};

/// What a fit did.
struct FitReport {
  int iterations = 0;                 ///< all levels, warm-up included
  std::vector<int> iterations_per_level;  ///< base level first
  bool converged = false;             ///< every level reached tolerance_mm before max_iterations
  double residual_rms_mm = 0;         ///< RMS distance of the (resampled) contour points to the final surface
  double residual_max_mm = 0;         ///< largest such distance
  double fit_ms = 0;                  ///< wall time of the fit in this process
  int contour_points = 0;             ///< points after resampling
  std::vector<double> contour_weights;  ///< per input contour: mean robust weight of its points, (0, 1] (1 = agrees everywhere)
  std::vector<double> contour_uncertainty_mm;  ///< per input contour: the sigma used
  std::vector<Conflict> conflicts;    ///< largest gap first
  /// One entry per stretch that counts less, with the contours it disagrees
  /// with (the pairs are in `conflicts`), largest gap first.
  std::vector<SetAside> set_aside;
  /// Every stretch further from the surface than max(2 mm, 4 sigma) that is
  /// not set aside (largest distance first): nothing drawn is left in silence.
  std::vector<NotReached> not_reached;
  /// Sigma (mm) estimated from the contours' disagreement where they cross
  /// (NaN if fewer than 5 crossings); used for every contour without its own
  /// sigma when FitOptions::uncertainty_mm is NaN.
  double uncertainty_estimated_mm = std::numeric_limits<double>::quiet_NaN();
  int uncertainty_crossings = 0;      ///< crossings it was measured at
  /// Where the sigma of contours without their own came from: "estimated",
  /// "default" (too few crossings: kHandDrawnUncertaintyMm), "option"
  /// (FitOptions::uncertainty_mm), or "stated" (every contour has its own).
  std::string uncertainty_source;
  std::vector<std::vector<double>> point_weights;  ///< per input contour, per drawn point: robust weight in [0, 1]
  bool warm_started = false;          ///< started from a previous result (Solver only)
  bool prior_used = false;            ///< the shape prior took part (FitOptions::prior)
  /// Fitted mode coefficients of the prior, in standard deviations of each
  /// mode (b_k / sqrt(variance_k)), largest mode first; empty without prior.
  std::vector<double> prior_mode_sd;
  double prior_scale = 0;             ///< size of the fitted prior shape relative to the model's mean size
  std::vector<std::string> warnings;  ///< e.g. contours cover only part of the shape
};

struct FitResult {
  QuadMesh mesh;       ///< the refined surface, world mm, closed, outward
  QuadMesh base_mesh;  ///< the fitted template before refinement (resolution n)
  FitReport report;
};

/// Checks contours the way a fit would and throws InputError for: fewer
/// than 2 contours, a contour with fewer than 2 points, a non-finite or
/// absurd (|x| > 1e5 mm) coordinate, all points collinear, all points on one
/// plane. Returns the warnings a fit would report (partial coverage).
std::vector<std::string> check_contours(const std::vector<Contour>& contours);

/// Resamples a polyline (world mm) to an even arc-length spacing, keeping
/// its end points (open) or closing the loop (closed). A polyline shorter
/// than the spacing is returned as its two end points (open) or its points.
Points resample_polyline(const Points& points, bool closed, double spacing_mm);

/// Fits the template to the contours, one shot (seed Step 2): initial
/// ellipsoid from the contours, then the surface minimising the data term
/// (each contour weighted by 1/sigma^2) plus the V-spring energy (Eq. 8's
/// fixed point), coarse to fine, with per-point robust weights and the
/// conflicts between crossing contours judged by their neighbours; then
/// `levels` Catmull–Clark steps each followed by a re-fit (docs/method.md).
/// Throws InputError (see check_contours) or Cancelled.
FitResult fit_contours(const std::vector<Contour>& contours, const FitOptions& options = {});

/// A reusable fitter for interactive use: it keeps its last base mesh and
/// starts the next fit from it when the resolution is unchanged, so that
/// adding one contour costs a few iterations instead of a fit from scratch.
/// Not thread-safe: use one Solver per thread.
class Solver {
 public:
  explicit Solver(FitOptions options = {});
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  /// Fits, warm-starting from the previous result where possible. Same
  /// errors as fit_contours; on an error the previous state is kept.
  FitResult fit(const std::vector<Contour>& contours);
  /// Forgets the previous result: the next fit starts from the template.
  void reset();
  const FitOptions& options() const;
  /// Changes options; a changed resolution drops the warm start.
  void set_options(const FitOptions& options);
  /// The previous result's base mesh, if any.
  const std::optional<QuadMesh>& last_base_mesh() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The unit quad sphere with the vertex order of a fit's base mesh at this
/// resolution (the template at the warm-up's coarsest resolution refined by
/// Catmull–Clark up to `resolution`, its vertices put back on the sphere):
/// the connectivity FitResult::base_mesh has, and a ShapeModel must have.
QuadMesh base_template(int resolution);

/// Distance from each point (#P by 3, world mm) to a closed triangle mesh,
/// by local search from the nearest vertex; exact for points whose nearest
/// surface point lies in a triangle incident to a vertex within two rings of
/// the nearest vertex (always the case for points near a smooth fitted
/// surface). Used for residuals; use core's metrics for evaluation.
std::vector<double> point_surface_distances(const TriMesh& mesh, const Points& points);

}  // namespace vspring
