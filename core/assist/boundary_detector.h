// core/assist/boundary_detector.h — proposes the partial contours a plane shows
// (issue 12, assisted contouring): the gland's boundary found in a band
// about a prior curve, by dynamic programming over the band's columns, with a
// confidence per point; only the confident runs of >= 8 mm come back.
// Qt-free and ITK-free: the caller samples the plane (sample_slice) and may
// speckle-reduce the pixels first (io/speckle.h) before detect_boundary.
// The method and its measured figures: docs/assist.md. In short: columns
// every 0.5 mm along the prior, profiles along their outward normals; a
// score per position = step (outside mean - inside mean, leaving out +-1 mm
// for the capsule) + w * capsule peak + (1 - w) * narrow gradient, w the
// expected capsule (|cos(beam, normal)| or the column's evidence of a peak);
// the closed path maximising the score under a slope limit by exact
// dynamic programming (every start state of one column tried), at a fine and
// a coarse profile smoothing; confidence = contrast x margin x stability x
// echo (shadow / drop-out) x capsule (absent where the beam meets the
// boundary head-on: a faded boundary) x sharpness (the step within +-1 mm
// against the step over the windows: a boundary is a step at the speckle's
// scale, a faded sector's blend a ramp over several mm), each a smooth ramp
// to [0, 1].
// detect_boundary_open is the same along an open curve (a user's stroke, for
// core/assist/contour_snap.h), its ends clamped instead of wrapped round.
//
// Frames:
//   world  — LPS mm (core/geometry/volume.h): BeamModel, ProposedRun::world, priors cut from meshes
//   plane  — (u, v) mm on the SlicePlane (core/geometry/slice_plane.h): priors, the
//            SliceGrid, ProposedRun::plane, BoundaryTrace
//   pixel  — (i, j) of the SliceImage's grid, j = 0 at the bottom (core/geometry/slice_plane.h SliceGrid)
#pragma once

#include "core/geometry/mesh_slicer.h"
#include "core/geometry/slice_plane.h"
#include "core/geometry/volume.h"

#include <Eigen/Core>
#include <vector>

namespace trusmesh {

/// An image sampled on a plane: grid.width * grid.height floats, pixel (i, j)
/// at pixels[j * width + i] = the image at plane point grid.point(i, j)
/// (plane mm); NaN outside the volume. `pixels` may be speckle-reduced;
/// `raw`, if not empty, is the unfiltered image on the same grid (used for
/// the speckle statistics of the drop-out test; `pixels` otherwise).
struct SliceImage {
  SlicePlane plane;
  SliceGrid grid;
  std::vector<float> pixels;
  std::vector<float> raw;
  /// Bilinear value at a plane point (mm); NaN outside the grid or next to a NaN pixel.
  float at(const Eigen::Vector2d& uv, bool from_raw = false) const;
};

/// A grid (plane mm) covering the polygon `curve` (plane mm) widened by
/// `margin_mm`, with square pixels of `pixel_mm`. Throws
/// std::invalid_argument for an empty curve or a non-positive pixel size.
SliceGrid grid_around(const std::vector<Eigen::Vector2d>& curve, double margin_mm, double pixel_mm = 0.3);

/// sample_plane (core/geometry/plane_sampling.h) into a SliceImage; raw = pixels.
SliceImage sample_slice(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid);

/// Where the beam comes from, if known (a rotating side-fire TRUS probe): the
/// beam at a point p runs from the probe axis outwards, perpendicular to it.
struct BeamModel {
  Eigen::Vector3d probe_origin = Eigen::Vector3d::Zero();  ///< a point on the probe axis, world mm
  Eigen::Vector3d probe_axis = Eigen::Vector3d::UnitZ();   ///< unit, world
  /// Unit beam direction at p (world); zero on the axis.
  Eigen::Vector3d direction(const Eigen::Vector3d& p) const;
};

/// The detector's settings; lengths in mm (plane frame).
struct BoundaryDetectorOptions {
  double band_mm = 6.0;            ///< search +- this along the prior's normals
  double column_spacing_mm = 0.5;  ///< columns along the prior
  double step_mm = 0.25;           ///< positions along each column
  double window_mm = 2.5;          ///< inside/outside means over [gap, window] each side of a position
  double gap_mm = 1.0;             ///< ... leaving out the capsule's own +- gap
  double capsule_weight = 1.0;     ///< weight of the bright-capsule term (times w: |cos| with a beam, else the column's capsule evidence)
  double gradient_weight = 1.0;    ///< weight of the narrow step (+-gradient_mm) that places a capsule-less edge (times 1 - w)
  double gradient_mm = 0.5;        ///< its half-width
  double max_slope = 0.5;          ///< the path moves at most this many mm along the normal per mm along the prior
  double smoothness = 0.5;         ///< penalty per (mm / mm of slope)^2, in units of the normalised score
  double fine_scale_mm = 0.4;      ///< profile smoothing (Gaussian sigma along the normal) of the fine trace
  double coarse_scale_mm = 1.0;    ///< ... of the coarse trace (stability test)
  double stability_mm = 1.0;       ///< fine and coarse traces this far apart: stability exp(-1)
  double min_contrast = 0.12;      ///< (out - in) / level below which contrast confidence is 0 ...
  double full_contrast = 0.35;     ///< ... and above which it is 1
  double min_margin = 0.03;        ///< score margin over the column's second-best position: confidence 0 ...
  double full_margin = 0.18;       ///< ... 1
  double min_echo = 0.45;          ///< outside echo / the band's tissue level (70th percentile): shadow below (confidence 0) ...
  double full_echo = 0.7;          ///< ... tissue above (1)
  double min_cv_ratio = 0.35;      ///< raw speckle's coefficient of variation outside / the band's median: drop-out below (0) ...
  double full_cv_ratio = 0.6;      ///< ... tissue-like above (1)
  double capsule_cos_lo = 0.4;     ///< with a beam: where |cos(beam, normal)| is below this no capsule echo is expected ...
  double capsule_cos_hi = 0.8;     ///< ... above this one is, and its absence (a faded boundary) refuses the point
  double full_capsule = 0.1;       ///< capsule prominence (peak over the brighter side, / tissue level) that counts as present
  /// The sharpness test (a boundary is a step at the speckle scale, a fade
  /// a ramp over several mm): the narrow step, the profile's mean over
  /// sharp_mm +- 0.25 mm outside minus that inside (the steepest such step
  /// centred within +-0.5 mm of the position), over the window step
  /// (out - in), both summed over the columns within +- sharp_columns_mm.
  /// Only refuses (the path is unchanged); min_sharpness < full_sharpness
  /// <= -1 switches it off.
  double sharp_mm = 1.0;
  double sharp_columns_mm = 2.0;
  double min_sharpness = 0.7;      ///< that ratio below which the step is a ramp (confidence 0) ...
  double full_sharpness = 0.9;     ///< ... above which it is a boundary's step (1)
  double min_confidence = 0.5;     ///< a run's points all have at least this confidence
  double min_run_mm = 8.0;         ///< runs shorter than this are dropped
};

/// A proposed partial contour: an open polyline along the gland's boundary.
struct ProposedRun {
  std::vector<Eigen::Vector2d> plane;   ///< plane mm, in the prior's direction (counter-clockwise on the plane)
  std::vector<Eigen::Vector3d> world;   ///< the same points, world LPS mm
  std::vector<double> confidence;       ///< per point, in [min_confidence, 1]
  double length_mm = 0;                 ///< polyline length
  double mean_confidence = 0;
};

/// The whole DP path (closed, or open for detect_boundary_open) with every
/// column's parts of the confidence, for snapping, diagnostics and tests.
/// Plane mm.
struct BoundaryTrace {
  bool closed = true;                    ///< false: from detect_boundary_open (the columns run from the curve's first point to its last)
  /// The prior resampled at equal arc-length steps, one point per column:
  /// closed, counter-clockwise, C columns from its first point (after
  /// orienting) at arc length k L / C; open, in the curve's own direction,
  /// C columns at k L / (C - 1), both ends included.
  std::vector<Eigen::Vector2d> prior;
  /// Unit normals there: outward for a closed prior; to the right of the
  /// direction of travel for an open one (the side where the detector
  /// expects the brighter outside).
  std::vector<Eigen::Vector2d> normal;
  std::vector<double> offset;            ///< the path's offset along the normal, mm
  std::vector<Eigen::Vector2d> point;    ///< prior + offset * normal
  std::vector<double> confidence;        ///< combined, [0, 1]
  std::vector<double> contrast, margin, stability, echo, capsule, sharpness;  ///< its factors, [0, 1] each
  std::vector<double> step_ratio;        ///< the narrow step over the window step (the sharpness test's measure; about 1 for a sharp step)
  std::vector<double> inside, outside;   ///< mean echo inside / outside the point, over the band's tissue level
  std::vector<double> prominence;        ///< the capsule's peak over the brighter side, over the tissue level
  std::vector<double> beam_cos;          ///< |cos(beam, normal)|; without a beam, the column's evidence of a capsule peak, [0, 1]
};

struct BoundaryProposal {
  std::vector<ProposedRun> runs;  ///< longest first
  BoundaryTrace trace;
};

/// Finds the gland's boundary near `prior` (a closed polygon, plane mm, >= 3
/// points, either orientation, without the repeated closing point) on
/// `image`, and returns the confident runs. `beam` (world), if given, weights
/// the capsule echo by |cos(beam, normal)|. Deterministic. Throws
/// std::invalid_argument for a prior of < 3 points or under 3 mm long, an
/// image whose pixel count does not match its grid, or bad options.
BoundaryProposal detect_boundary(const SliceImage& image, const std::vector<Eigen::Vector2d>& prior,
                                 const BoundaryDetectorOptions& options = {}, const BeamModel* beam = nullptr);

/// The open-curve mode, for snapping a stroke (core/assist/contour_snap.h): the
/// same detection along an open polyline `curve` (plane mm, >= 2 points,
/// >= 1 mm long), with the columns from its first point to its last (both
/// included) and everything that wraps round a closed prior (smoothing
/// across columns, the DP, the running median, the runs) clamped at the
/// ends instead. The DP path is open: exact, with free ends. The outside
/// (dark inside, capsule, brighter outside) is to the RIGHT of the
/// direction of travel (u to the right, v up), as on a counter-clockwise
/// closed prior; the curve is not reoriented: reverse it to look the other
/// way. Runs come in the curve's direction, longest first. Throws
/// std::invalid_argument for < 2 points, a non-finite point, a curve under
/// 1 mm long, an image that does not match its grid, or bad options.
BoundaryProposal detect_boundary_open(const SliceImage& image, const std::vector<Eigen::Vector2d>& curve,
                                      const BoundaryDetectorOptions& options = {}, const BeamModel* beam = nullptr);

/// A prior from 2 or 3 points the user clicked on the boundary (plane mm):
/// 2 points: the circle with them as a diameter. 3 points: the ellipse
/// whose major axis is the segment between the two farthest apart and that
/// passes through the third (the circle through all three if that cannot
/// be). Counter-clockwise, `points` points. Throws std::invalid_argument
/// for another count, coincident points or a degenerate ellipse.
std::vector<Eigen::Vector2d> ellipse_prior(const std::vector<Eigen::Vector2d>& clicks, int points = 128);

/// A prior from the points of a stroke the user clicked on the boundary
/// before a surface exists (plane mm; the studio's P in Draw mode): 2 or 3
/// points give ellipse_prior(clicks). 4 or more: the ellipse whose major
/// axis joins the two points farthest apart (as for 3) and whose minor
/// radius fits the other points' (x / a)^2 + (y / b)^2 = 1 by least squares
/// over those within the axis's span (|x| < 0.97 a); if none is, the
/// 3-point ellipse through the two ends and the point farthest from their
/// chord. Counter-clockwise, `points` points. Throws std::invalid_argument
/// for fewer than 2 points, a non-finite point, points less than 1 mm apart,
/// collinear points or a degenerate ellipse (the message says which).
std::vector<Eigen::Vector2d> clicks_prior(const std::vector<Eigen::Vector2d>& clicks, int points = 128);

/// A prior from a surface: the longest loop where the plane cuts it
/// (MeshSlicer::loop), in plane mm, counter-clockwise. Empty if the plane
/// misses the surface.
std::vector<Eigen::Vector2d> surface_prior(const MeshSlicer& surface, const SlicePlane& plane);

/// The closed polygon (plane mm) moved by `mm` along its outward normals
/// (positive: larger), counter-clockwise. For tests and for widening priors.
std::vector<Eigen::Vector2d> offset_curve(const std::vector<Eigen::Vector2d>& curve, double mm);

/// Proposes on a plane from the volume: samples the band's grid
/// (grid_around(prior, band + window + 1 mm, pixel_mm)) and runs
/// detect_boundary, without speckle reduction (the io layer's
/// reduce_speckle goes between sample_slice and detect_boundary when wanted).
BoundaryProposal propose_on_plane(const Volume& volume, const SlicePlane& plane,
                                  const std::vector<Eigen::Vector2d>& prior,
                                  const BoundaryDetectorOptions& options = {}, const BeamModel* beam = nullptr,
                                  double pixel_mm = 0.3);

}  // namespace trusmesh
