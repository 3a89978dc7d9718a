// core/session/session.h — a contour session as plain data: what the clinician drew
// and how it is to be fitted. No I/O here (io/session_json.h reads and writes
// it) and no Qt.
#pragma once

#include "core/geometry/plane.h"  // Plane: the slice a contour was drawn on
#include "vspring/deform.h"

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh {

/// Fields of a JSON object that this version does not know, kept verbatim so
/// that a re-save does not lose what another tool wrote: key -> serialized
/// JSON value (compact text).
using ExtraFields = std::map<std::string, std::string>;

/// Where a contour came from (issue 12, assisted contouring): drawn freehand,
/// drawn and snapped onto the detected boundary, or proposed by the boundary
/// detector and accepted (core/assist/boundary_detector.h, core/assist/assist.h).
enum class ContourSource { Hand, Snapped, Proposed };

/// "hand", "snapped", "proposed" (as in the session file).
const char* contour_source_name(ContourSource source);

/// The source named `name` ("hand", "snapped", "proposed"); false for any other text.
bool parse_contour_source(const std::string& name, ContourSource& out);

/// One contour as stored in a session.
struct Contour {
  int id = 0;                          ///< unique within the session, > 0
  bool closed = false;                 ///< a full loop (true) or a partial stretch (false)
  std::optional<Plane> plane;          ///< the slice it was drawn on, if known
  std::vector<Eigen::Vector3d> points; ///< world mm, in drawing order
  /// This contour's uncertainty sigma (mm, >= 0): how far the drawn line may
  /// be from the true boundary, across it. Absent: the session's default
  /// (Session::uncertainty_mm). 0: exact (the surface interpolates it).
  std::optional<double> uncertainty_mm;
  ExtraFields extra;                   ///< unknown fields of this contour object
  /// Where it came from ("source"). Absent: hand-drawn (source_of() gives
  /// Hand); kept absent on re-save, so an older session re-saves unchanged.
  std::optional<ContourSource> source;
  /// Per-point confidence in [0, 1] ("confidence"), parallel to `points`
  /// (the boundary detector's, for proposed or snapped contours). Empty:
  /// none stored (and none written).
  std::vector<double> confidence;
  /// source.value_or(ContourSource::Hand).
  ContourSource source_of() const { return source.value_or(ContourSource::Hand); }
};

/// The image the contours were drawn on.
struct ImageRef {
  std::string path;    ///< relative to the session file's folder (or absolute)
  std::string sha256;  ///< lowercase hex of the file's bytes; empty if unknown
  ExtraFields extra;
};

/// Display settings saved with the session.
struct Display {
  double window = 255;
  double level = 127.5;
  ExtraFields extra;
  /// The speckle reduction of the slice on screen ("speckle"): the name of an
  /// io/speckle.h SpeckleFilter, as speckle_filter_name() spells it ("off",
  /// "median", "curvature-flow", "anisotropic-diffusion"; the reader checks
  /// it, core/ stays ITK-free). Absent: off, and kept absent on re-save.
  std::optional<std::string> speckle;  // after `extra`: Display{window, level, extras} still means what it did
};

/// A whole session (format "trusmesh.session", version 1; see
/// docs/session-format.md).
struct Session {
  static constexpr int kFormatVersion = 1;
  std::optional<ImageRef> image;
  std::optional<Display> display;
  std::vector<Contour> contours;
  /// The default uncertainty sigma (mm, >= 0) of contours that do not state
  /// their own (top-level "uncertainty_mm"). Absent: the fit options'
  /// (vspring::FitOptions::uncertainty_mm, the hand-drawn default unless a
  /// caller such as `trusmesh fit --uncertainty` sets it).
  std::optional<double> uncertainty_mm;
  /// Fit options stored in the session ("fit" object); absent fields keep
  /// vspring's defaults. `observer` is never stored, nor `uncertainty_mm`
  /// (the session's default is Session::uncertainty_mm, at the top level).
  vspring::FitOptions fit;
  bool has_fit = false;        ///< whether the file had a "fit" object
  ExtraFields fit_extra;       ///< unknown fields inside "fit"
  ExtraFields extra;           ///< unknown top-level fields
};

/// The uncertainty sigma (mm) that contour `i` is fitted with: its own
/// Contour::uncertainty_mm, else the session's Session::uncertainty_mm, else
/// `fallback` (e.g. the FitOptions::uncertainty_mm of the fit, or NaN).
/// `i` must be < session.contours.size().
double effective_uncertainty(const Session& session, size_t i, double fallback);

/// The contours in the fitter's form (world mm), in session order. Each
/// vspring::Contour gets the session's contour id (for messages and
/// conflicts) and effective_uncertainty(session, i, NaN), so that a contour
/// with neither its own nor a session-level sigma uses the fit's
/// FitOptions::uncertainty_mm.
std::vector<vspring::Contour> to_fit_input(const Session& session);

}  // namespace trusmesh
