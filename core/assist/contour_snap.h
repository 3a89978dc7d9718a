// core/assist/contour_snap.h — snapping a user's stroke onto the boundary the image
// shows (issue 12, assisted contouring, "Snap" in Draw mode): the boundary
// detector (core/assist/boundary_detector.h) runs with the stroke itself as the
// prior in a narrow band (+-2 mm), and each point of the stroke moves onto
// the detected boundary where the detector is confident and stays exactly as
// drawn where it is not, with a smooth blend between the two (no steps).
// Open strokes use the detector's open-curve mode (detect_boundary_open);
// closed ones the closed detector. Qt-free and ITK-free: the caller may
// speckle-reduce the slice (io/speckle.h) between snap_grid/sample_slice and
// snap_stroke, or let the Volume overload sample it unfiltered.
// Method and measured figures: docs/assist.md, "Snapping".
//
// Frames:
//   plane — (u, v) mm on the SlicePlane (core/geometry/slice_plane.h; u right, v up):
//           the stroke, SnapResult::plane / drawn, the grid, the trace
//   world — LPS mm (core/geometry/volume.h): SnapResult::world, BeamModel
#pragma once

#include "core/assist/boundary_detector.h"
#include "core/geometry/slice_plane.h"
#include "core/geometry/volume.h"

#include <Eigen/Core>
#include <vector>

namespace trusmesh {

/// Which side of an open stroke the gland (dark inside) lies on, looking
/// along the direction it was drawn. Closed strokes ignore it: the gland is
/// inside.
enum class SnapSide {
  automatic,   ///< both sides tried; the one the detector is more confident on (ties: the concave side)
  gland_left,  ///< the gland on the left (as for a counter-clockwise loop round it)
  gland_right, ///< on the right
};

/// The detector's settings for snapping: BoundaryDetectorOptions' defaults
/// but with the inside/outside means over 1.5-3 mm each side (gap_mm 1.5,
/// window_mm 3; default 1-2.5) and twice the capsule weight. With the
/// defaults the bright capsule falls into the outside window of positions
/// just inside it, which places the edge 0.3-0.5 mm inside the true
/// boundary on the phantom; harmless for proposing (1 mm precision), not
/// for snapping. docs/assist.md, "Snapping", has the figures.
BoundaryDetectorOptions snap_detector_options();

/// Snapping's settings; lengths in mm (plane frame).
struct SnapOptions {
  double band_mm = 2.0;          ///< search +- this across the stroke (replaces detector.band_mm)
  double min_confidence = 0.5;   ///< points whose detected boundary has at least this confidence snap (replaces detector.min_confidence)
  double min_run_mm = 6.0;       ///< ... if in a confident stretch at least this long (shorter blips stay as drawn; replaces detector.min_run_mm)
  /// A detected boundary within this of the band's edge is not trusted (the
  /// true one may lie beyond). 0: trusted up to the edge, so a point whose
  /// boundary lies a little beyond the band moves the whole band towards it.
  double edge_mm = 0.0;
  double blend_mm = 2.0;         ///< inside a confident stretch the pull rises smoothly (smoothstep) from 0 to 1 over this length
  double spacing_mm = 0.5;       ///< output: the stroke's own points plus points inserted so that none are farther apart than this
  double pixel_mm = 0.3;         ///< the sampled slice's pixel (snap_grid, the Volume overload)
  SnapSide side = SnapSide::automatic;
  /// Every other detector setting (column spacing, score, confidence ramps).
  /// band_mm, min_confidence and min_run_mm are taken from the fields above.
  BoundaryDetectorOptions detector = snap_detector_options();
};

/// A snapped stroke. The i-th entry of every per-point vector belongs to the
/// same point; points run in the drawing order (for a closed stroke without
/// the repeated closing point).
struct SnapResult {
  bool closed = false;                 ///< as drawn
  std::vector<Eigen::Vector2d> drawn;  ///< plane mm: the stroke's points plus the inserted ones (options.spacing_mm), as drawn
  std::vector<Eigen::Vector2d> plane;  ///< plane mm: the snapped polyline, = drawn where not moved
  std::vector<Eigen::Vector3d> world;  ///< world LPS mm: the same points
  std::vector<double> confidence;      ///< per point: the detector's confidence at the detected boundary there, [0, 1] (0 if not run)
  std::vector<double> weight;          ///< per point: the pull in [0, 1]; plane = drawn + weight * (detected - drawn)
  std::vector<bool> moved;             ///< per point: weight > 0 (moved at all); false: exactly as drawn
  std::vector<bool> from_stroke;       ///< per point: one of the stroke's own points (false: inserted)
  SnapSide side = SnapSide::gland_left;  ///< the side the gland was taken to be on (closed: gland_left if drawn counter-clockwise)
  double length_mm = 0;                ///< the drawn polyline's length (closed: with the closing segment)
  double moved_fraction = 0;           ///< the fraction of points moved
  bool detected = false;               ///< false: the stroke was too short to run the detector (< 1 mm open, < 3 mm or < 3 points closed)
  BoundaryTrace trace;                 ///< the detector's trace along the (oriented) stroke, plane mm
};

/// The grid (plane mm) a stroke's snap needs: grid_around(stroke, band +
/// window + 1 mm, pixel_mm). Sample it (sample_slice), speckle-reduce
/// `pixels` if wanted, then call snap_stroke.
SliceGrid snap_grid(const std::vector<Eigen::Vector2d>& stroke, const SnapOptions& options = {});

/// Snaps `stroke` (plane mm of image.plane, >= 2 points; closed: a loop,
/// >= 3 points, no repeated closing point) onto the boundary `image` shows.
/// The image must cover snap_grid(stroke) (pixels outside it count as
/// missing: the detector refuses them). `beam` (world), if given, is the
/// probe's beam as for detect_boundary. A stroke too short to detect comes
/// back as drawn (detected = false). Deterministic. Throws
/// std::invalid_argument for < 2 points (closed: < 3), a non-finite point,
/// bad options, or an image that does not match its grid.
SnapResult snap_stroke(const SliceImage& image, const std::vector<Eigen::Vector2d>& stroke, bool closed,
                       const SnapOptions& options = {}, const BeamModel* beam = nullptr);

/// The same from the volume: samples snap_grid(stroke) on `plane` without
/// speckle reduction, then snaps.
SnapResult snap_stroke(const Volume& volume, const SlicePlane& plane, const std::vector<Eigen::Vector2d>& stroke,
                       bool closed, const SnapOptions& options = {}, const BeamModel* beam = nullptr);

}  // namespace trusmesh
