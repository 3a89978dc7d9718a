// app/studio/assist/proposal.h — "Propose contours" (key P, issue 12 item 3): on the
// current slice, the boundary detector (core/assist/boundary_detector.h) searches
// about a prior curve: the points of the stroke in progress when the user
// has clicked some on the boundary in Draw mode (the ellipse through them,
// clicks_prior; the stroke is consumed, not committed), otherwise the fitted
// surface's cut (surface_prior). It works on the sampled,
// median speckle-reduced slice (io/speckle.h), with the probe's beam from the
// session's phantom metadata when it has one, off the GUI thread
// (QtConcurrent), with the assist loop's detector settings and, with a
// beam, its refusal of the points where the beam grazes the boundary
// (core/assist/assist.h accepted_pieces). The confident runs it finds wait, drawn in the 2D view as
// dashed polylines coloured by confidence (red at the detector's threshold,
// yellow, green at 1) with their length in mm; Enter accepts them all, a
// click on one accepts only it, Esc discards them. Accepted runs become
// ordinary contours (source Proposed, per-point confidence, on the plane
// proposed on) through SessionModel::addContours (one undoable change), and
// the live fit follows. Moving the plane, a new volume or a new session
// discards what is pending (and any proposal in flight).
//
// Frames: runs in plane mm (u, v) of the plane they were proposed on and
// world LPS mm (ProposedRun); the overlay in the 2D renderer's plane mm.
#pragma once

#include "core/assist/boundary_detector.h"
#include "core/session/session.h"
#include "core/geometry/slice_plane.h"

#include <QFutureWatcher>
#include <QObject>
#include <QString>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh::studio {

class LiveFit;
class ProposalOverlay;  // proposal.cpp: the dashed runs and their labels in the 2D view
class SessionModel;
class SliceCoordinator;
class SliceViewWidget;

/// The uncertainty sigma (mm) stored with each accepted run, as `trusmesh
/// assist` does by default (core/assist/assist.h AssistOptions::proposed_uncertainty_mm).
inline constexpr double kProposedUncertaintyMm = 0.5;

/// The overlay colour of a run point with `confidence` (RGB in [0, 1]):
/// red at `min_confidence` and below, yellow half way, green at 1.
std::array<double, 3> confidence_color(double confidence, double min_confidence = 0.5);

/// What the worker hands back.
struct ProposalResult {
  quint64 generation = 0;
  std::vector<ProposedRun> runs;  ///< longest first
  std::string error;              ///< the detector failed (then runs is empty)
  double ms = 0;                  ///< sampling + speckle reduction + detection, worker thread
};

class ProposalController : public QObject {
  Q_OBJECT
 public:
  ProposalController(SliceCoordinator* coordinator, SessionModel* model, LiveFit* live_fit, SliceViewWidget* slice,
                     QObject* parent = nullptr);
  ~ProposalController() override;  ///< waits for a proposal in flight

  /// Where the prior of a proposal comes from.
  enum class Prior {
    Clicks,   ///< the ellipse through the points clicked on the boundary (the stroke in progress)
    Surface,  ///< the fitted surface's cut through the slice
  };

  /// Key P: starts a proposal on the current plane. The prior: with a
  /// stroke of >= 2 points in progress (Draw mode: points clicked on the
  /// boundary), the ellipse through them (clicks_prior), whether or not a
  /// surface exists (the user is pointing); the stroke is then consumed (not
  /// committed as a contour). Otherwise the fitted surface's cut. False (and
  /// a message saying what is missing, e.g. "click 2–3 points on the
  /// boundary, then P") without an image, with a single clicked point, with
  /// neither clicks nor a surface, where the slice misses the surface, with
  /// clicks no ellipse passes through (the stroke is then kept), or while a
  /// proposal is running.
  bool propose();
  /// The tooltip of the window's Propose action (objectName "propose", key
  /// P): what P searches along. The controller sets it on that action once
  /// the window's actions exist (the first turn of the event loop).
  static QString actionToolTip();
  /// The prior of the last proposal started, and the curve (plane mm).
  Prior lastPrior() const { return last_prior_; }
  const std::vector<Eigen::Vector2d>& lastPriorCurve() const { return last_prior_curve_; }
  /// Whether a proposal is running in the worker.
  bool busy() const { return busy_; }
  /// Whether runs are waiting for Enter / a click / Esc.
  bool pending() const { return !runs_.empty(); }
  /// The waiting runs (longest first) and the plane they were proposed on.
  const std::vector<ProposedRun>& runs() const { return runs_; }
  const SlicePlane& plane() const { return plane_; }
  /// The detector's options (min_confidence: the colour scale's red end).
  const BoundaryDetectorOptions& options() const { return options_; }
  /// Whether the last proposal used a beam model (the session's phantom metadata).
  bool usedBeam() const { return used_beam_; }
  /// The last proposal's sampling + speckle reduction + detection time in the worker, ms.
  double lastMs() const { return last_ms_; }

  /// Enter: every waiting run becomes a contour, as one undoable change.
  /// Returns the new ids (none if nothing was pending).
  std::vector<int> acceptAll();
  /// A click: run `index` alone becomes a contour (one undoable change); the
  /// others stay pending. 0 if there is no such run.
  int acceptRun(int index);
  /// Esc: drops the waiting runs (and a proposal in flight); the session is
  /// not touched. False if there was nothing to discard.
  bool discard();
  /// The waiting run passing within `tol_mm` of plane point `uv` (plane mm),
  /// the nearest; -1 if none.
  int runAt(const Eigen::Vector2d& uv, double tol_mm) const;

  /// Runs the event loop until no proposal is running or `timeout_ms`;
  /// returns !busy(). For tests.
  bool waitForProposal(int timeout_ms = 30000);

 signals:
  /// A status-bar message.
  void message(const QString& text);
  /// The waiting runs changed (proposed, accepted, discarded).
  void proposalsChanged();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;  // a click on a run accepts it

 private:
  void finished();
  void clear(bool keep_in_flight);
  Contour toContour(const ProposedRun& run) const;
  void showPending();

  SliceCoordinator* coord_;
  SessionModel* model_;
  LiveFit* live_fit_;
  SliceViewWidget* slice_;
  ProposalOverlay* overlay_;
  QFutureWatcher<ProposalResult>* watcher_;
  BoundaryDetectorOptions options_;
  quint64 generation_ = 0;  // of the proposal in flight / the runs pending; bumped by clear()
  bool busy_ = false;
  bool used_beam_ = false;
  double last_ms_ = 0;
  Prior last_prior_ = Prior::Surface;
  std::vector<Eigen::Vector2d> last_prior_curve_;  // plane mm
  SlicePlane plane_;             // the plane proposed on
  SlicePlane in_flight_plane_;   // ... and of the one running
  std::vector<ProposedRun> runs_;
};

}  // namespace trusmesh::studio
