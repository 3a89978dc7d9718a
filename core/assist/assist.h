// core/assist/assist.h — the assisted-contouring loop (issue 12): what a user of
// the studio does with P and N, run headless. K times: fit the session's
// contours, go to the least-supported plane (core/assist/guidance.h next_plane, the
// studio's N), cut the fitted surface there as the prior (surface_prior),
// sample the plane, speckle-reduce it (a callback: the filters are ITK's,
// io/speckle.h, and core has no ITK), detect the boundary
// (core/assist/boundary_detector.h, with snapping's placement settings:
// assist_detector_options), accept every confident run (less the points
// where the beam grazes the boundary, AssistOptions::min_beam_cos) as a new
// contour (source "proposed", per-point confidence, on that plane), refit.
// Measured figures: docs/assist.md, "The assist loop". The CLI
// (`trusmesh assist`) and, later, the studio use it; the studio runs it off
// the GUI thread (progress callback, cancel flag).
//
// Frames: world LPS mm everywhere (the session's contours, planes, the
// beam); the detector works in the plane's (u, v) mm (core/geometry/slice_plane.h).
// No Qt, no ITK, no VTK.
#pragma once

#include "core/assist/boundary_detector.h"
#include "core/session/session.h"
#include "core/geometry/volume.h"
#include "vspring/deform.h"

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh {

/// Speckle reduction of a sampled slice in place: `pixels` holds
/// grid.width * grid.height floats, row-major, i fastest, NaN outside the
/// volume (io::reduce_speckle fits: see make_speckle_filter in the CLI).
using SliceFilter = std::function<void(std::vector<float>& pixels, const SliceGrid& grid)>;

/// The detector's settings for the loop: snapping's (core/assist/contour_snap.h
/// snap_detector_options: the inside/outside means over 1.5-3 mm each side
/// of a position instead of 1-2.5 mm, twice the capsule weight), so that the
/// bright capsule does not fall into the outside window of positions just
/// inside it. With the detector's defaults the accepted points lay 0.48 mm
/// inside the true boundary on average (the fit follows them: the surface
/// shrinks); with these, 0.10 mm, and more of the visible boundary passes
/// the confidence (docs/assist.md, "The end-to-end target").
BoundaryDetectorOptions assist_detector_options();

/// The stretches of a proposed run to accept as contours (the loop's step 4;
/// also the studio's P, app/studio/assist/proposal.cpp): `trim_mm` off each end;
/// with a beam, split where it grazes the boundary, |cos(beam, boundary
/// normal)| < `min_beam_cos` (no specular echo and no step there: at
/// `clinical` most of the detector's invisible points); pieces shorter than
/// `min_run_mm` dropped. The boundary normal is the run's in-plane normal
/// tilted out of the plane as `surface` leans at its nearest vertex
/// (`surface_normals`: vspring::vertex_normals of it); without a surface,
/// square to the plane. Points in world LPS mm and plane mm of `plane`; the
/// pieces' confidences are the run's, clamped to [0, 1].
std::vector<ProposedRun> accepted_pieces(const ProposedRun& run, const SlicePlane& plane, const BeamModel* beam,
                                         double min_beam_cos, double trim_mm, double min_run_mm,
                                         const vspring::QuadMesh* surface = nullptr,
                                         const vspring::Points* surface_normals = nullptr);

struct AssistOptions {
  int planes = 8;                 ///< K: planes visited (>= 1)
  double min_confidence = 0.5;    ///< a run's points all have at least this (the detector's min_confidence), in (0, 1]
  std::optional<BeamModel> beam;  ///< the probe's beam (world), if known: weights the capsule echo, refuses faded head-on parts
  BoundaryDetectorOptions detector = assist_detector_options();  ///< min_confidence is replaced by the one above
  double pixel_mm = 0.3;          ///< the slice's sampling (plane mm)
  /// The uncertainty sigma (mm) stored with each accepted contour
  /// (Contour::uncertainty_mm); NaN: none stored (the session's default applies).
  double proposed_uncertainty_mm = 0.5;
  /// With a beam: a point is refused where the beam grazes the boundary,
  /// |cos(beam, boundary normal)| below this (no specular echo, no step
  /// to see; the normal: the run's in-plane normal tilted out of the plane as
  /// the fitted surface is there). 0: off.
  double min_beam_cos = 0.25;
  /// Trimmed from each end of a run (mm; the detector's confidence is a
  /// running median over +-1 mm, so a run may reach that far into a refused
  /// stretch). Runs left shorter than detector.min_run_mm are dropped. 0 by
  /// default: trimming 1 mm lost a quarter of the coverage for little
  /// precision (docs/assist.md).
  double trim_mm = 0.0;
  vspring::FitOptions fit;        ///< the fits' options (the caller sets uncertainty_mm from the session as `trusmesh fit` does)
  SliceFilter filter;             ///< speckle reduction between sampling and detection; empty: none
};

/// One fit of the loop, in short.
struct AssistFit {
  int contours = 0;
  long points = 0;             ///< contour points as stored
  int iterations = 0;
  bool converged = false;
  double fit_ms = 0;
  double residual_rms_mm = 0;
  double volume_ml = 0;
  double unsupported_mm2 = 0;  ///< surface area farther than 5 mm from every contour point (core/assist/guidance.h)
};

/// What happened on one visited plane.
struct AssistPlane {
  int step = 0;                      ///< 0-based
  Plane plane;                       ///< world: origin and unit normal (as stored with the accepted contours)
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();  ///< its in-plane frame (e2: the surface normal at the target)
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the least-supported point it goes through, world mm
  double target_support_mm = 0;      ///< that point's distance to the nearest contour (or visited plane's cut)
  double prior_mm = 0;               ///< length of the prior (the fitted surface's cut)
  std::vector<Eigen::Vector2d> prior;  ///< the prior itself, plane mm (counter-clockwise)
  std::string skipped;               ///< why nothing was proposed ("" if the detector ran)
  std::vector<double> run_mm;        ///< the runs the detector proposed, longest first: their lengths ...
  std::vector<double> run_confidence;  ///< ... and mean confidences
  std::vector<double> accepted_run_mm;  ///< the accepted runs (trimmed, grazing-beam points refused), one per accepted id
  double mean_confidence = 0;        ///< over every proposed point (0 without a run)
  double accepted_mm = 0;            ///< total length accepted
  std::vector<int> accepted_ids;     ///< the new contours' ids, one per run
  AssistFit fit;                     ///< the refit after accepting (the previous fit if nothing was accepted)
  double seconds = 0;                ///< wall time of the step (propose + refit)
};

/// Progress: after the first fit (step -1) and after each plane.
struct AssistProgress {
  int step = -1;  ///< -1: the first fit; then 0 .. planes - 1
  int planes = 0;
  const AssistPlane* plane = nullptr;  ///< the plane just done (nullptr for step -1)
};

struct AssistResult {
  Session session;                 ///< the input with the accepted contours appended
  AssistFit initial_fit;           ///< the fit of the input session
  std::vector<AssistPlane> planes; ///< one per visited plane, in order
  vspring::FitResult final_fit;    ///< the last fit (of `session`)
  bool cancelled = false;          ///< stopped by the cancel flag (or the progress callback); `session` holds what was accepted so far
  int accepted_contours() const;
  double accepted_mm() const;
};

/// Runs the loop on `session` over `volume`. `progress`, if given, is called
/// from the calling thread after each fit; returning false cancels. `cancel`,
/// if given, is polled between steps and inside every fit (through
/// FitOptions::observer). Throws std::invalid_argument for bad options
/// (planes < 1, min_confidence outside (0, 1], pixel_mm <= 0, a negative
/// proposed sigma), vspring::InputError if the session cannot be fitted (fewer
/// than 2 contours, all on one plane). Cancellation is not an error: the
/// result says cancelled. Deterministic for given inputs.
AssistResult run_assist(const Volume& volume, const Session& session, const AssistOptions& options,
                        const std::function<bool(const AssistProgress&)>& progress = {},
                        const std::atomic<bool>* cancel = nullptr);

/// The in-plane frame the studio's N gives a NextPlane (e2 = its in_plane_up
/// made orthogonal to the normal, e1 = e2 x n), as a SlicePlane.
SlicePlane next_slice_plane(const Plane& plane, const Eigen::Vector3d& in_plane_up);

/// Whether the plane cuts the volume's voxel-centre box (core/geometry/slice_plane.h plane_box_intersection).
bool plane_cuts_volume(const VoxelGrid& grid, const Plane& plane);

}  // namespace trusmesh
