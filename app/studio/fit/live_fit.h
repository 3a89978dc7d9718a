// app/studio/fit/live_fit.h — the studio's live fit, wired: every change of the
// session's contours or fit settings (drawing, deleting, undo/redo, the Fit
// panel) re-fits in the FitWorker; each result goes to the 3D view (the
// surface, coloured by support, with its colour bar), the 2D view (the
// surface's cut through the current slice, updated as the plane moves) and
// the Fit panel (numbers, unsupported area and how much the last change
// reduced it, warnings, conflicts). "Next plane" (key N) orients the slice
// through the least-supported region (core/assist/guidance.h next_plane). A conflict
// clicked in the panel selects its two contours, moves the slice to the
// down-weighted one's plane and marks the down-weighted stretch (dashed red,
// 2D and 3D) until the selection changes or a result without it arrives.
//
// What other parts use: fittedMesh() — the final surface of the session as
// it is now, equal to `trusmesh fit` on the saved session — and
// waitForFit() (tests, exports, the benchmark).
#pragma once

#include "app/studio/fit/fit_overlays.h"
#include "app/studio/panels/fit_panel.h"
#include "app/studio/fit/fit_worker.h"
#include "core/assist/guidance.h"

#include <QObject>

#include <memory>
#include <optional>

class QWidget;

class QTimer;

namespace trusmesh::studio {

class SessionModel;
class SliceCoordinator;
class SliceViewWidget;
class VolumeViewWidget;

class LiveFit : public QObject {
  Q_OBJECT
 public:
  /// `window` parents the panel (dock it with panel()).
  LiveFit(SliceCoordinator* coordinator, SessionModel* model, SliceViewWidget* slice, VolumeViewWidget* volume,
          QWidget* window);
  ~LiveFit() override;

  FitWorker* worker() const { return worker_; }
  FitPanel* panel() const { return panel_; }
  SurfaceView3D* surface3D() const { return surface_.get(); }
  SurfaceCut2D* cut2D() const { return cut_.get(); }
  ConflictMark* conflictMark() const { return mark_.get(); }

  /// The final (cold-fit) surface for the session's current contours and fit
  /// settings, world LPS mm, closed and outward; nullopt while a fit is in
  /// flight, with fewer than 2 contours, or after a fit error.
  std::optional<vspring::QuadMesh> fittedMesh() const;
  /// The final outcome behind fittedMesh() (report, statistics, support map), or null.
  std::shared_ptr<const FitOutcome> fittedOutcome() const;
  /// The result on screen now (a preview, the final, a failure), or null.
  const std::shared_ptr<const FitOutcome>& shown() const { return shown_; }
  /// Whether the final result for the session as it is now is on screen.
  bool upToDate() const;
  /// Runs the event loop until upToDate() or `timeout_ms`; returns upToDate().
  bool waitForFit(int timeout_ms = 30000);

  /// Key N: the slice through the least-supported part of the shown surface,
  /// at an orientation crossing it. False (and a message) without a surface.
  bool goToNextPlane();
  const std::optional<NextPlane>& lastNextPlane() const { return next_; }

  /// Conflict `index` of the shown result (FitReport::conflicts): selects
  /// both contours (the down-weighted one current), moves the slice to the
  /// down-weighted contour's plane (as selecting it in the list does),
  /// centred on its down-weighted stretch, and marks that stretch in both
  /// views. False (and nothing changes) if there is no such conflict.
  bool showConflict(int index);
  /// A stretch of contour `contour` (drawn points first..last) with no pair
  /// behind it, e.g. one the surface did not reach: selects the contour,
  /// moves the slice to it and marks the stretch. False if not shown.
  bool showStretch(int contour, int first_point, int last_point);
  /// The conflict marked now (one of shown()'s), or nullopt.
  const std::optional<vspring::Conflict>& markedConflict() const { return conflict_; }
  /// Removes the mark (the selection stays).
  void clearConflict();

 private:
  bool showConflictValue(const vspring::Conflict& c, int index);

 public:

  /// The seed's Fig. 14c: shows the shown cold fit's convergence frames
  /// (FitOutcome::convergence, M0 -> Mf) one after another in the 3D view,
  /// then the fitted surface again. False without frames. A new result, a
  /// second call or stopConvergence() ends it.
  bool playConvergence(int frame_ms = 60);
  void stopConvergence();
  bool playingConvergence() const { return play_frame_ >= 0; }
  /// The frame shown (0 = M0), -1 when not playing.
  int convergenceFrame() const { return play_frame_; }

  /// Edit -> surface rendered, ms, of the last preview / final result shown.
  double lastPreviewMs() const { return preview_ms_; }
  double lastFinalMs() const { return final_ms_; }
  /// Time of the last result's hand-over on the GUI thread (overlays + render of both views), ms.
  double lastApplyMs() const { return apply_ms_; }
  /// Edit -> the last result reached the GUI thread (before lastApplyMs()), ms.
  double lastDeliveredMs() const { return delivered_ms_; }
  /// How long the last edit held the views' rendering for its first result, ms.
  int lastHoldMs() const { return hold_ms_; }
  /// The longest an edit holds the views' rendering for its first fit result.
  static constexpr int kEditHoldMs = 100;
  /// Change of the unsupported area (mm^2) between the last two final fits
  /// (negative: the last change reduced it); NaN if there was no previous fit.
  double lastUnsupportedChange() const { return unsupported_change_; }

 signals:
  /// A status-bar message.
  void message(const QString& text);
  /// A result was applied to the views and rendered (final = the cold fit or a failure).
  void surfaceShown(bool final);
  /// The convergence animation showed frame `index` of `count`; -1 when it ended.
  void convergenceFrameShown(int index, int count);

 private:
  void sessionChanged();
  void apply(const std::shared_ptr<const FitOutcome>& outcome);
  void updateCut();
  void syncUncertainty();  // the panel's sigma from the session
  void markConflict(const FitOutcome& o, const vspring::Conflict& c);
  bool endReplay();  // stops a replay's timer and state (no render); false if none ran

  SliceCoordinator* coord_;
  SessionModel* model_;
  SliceViewWidget* slice_;
  VolumeViewWidget* volume_;
  FitWorker* worker_;
  FitPanel* panel_;
  std::unique_ptr<SurfaceView3D> surface_;
  std::unique_ptr<SurfaceCut2D> cut_;
  std::unique_ptr<ConflictMark> mark_;
  std::optional<vspring::Conflict> conflict_;  // marked now
  std::shared_ptr<const FitOutcome> shown_;
  std::shared_ptr<const FitOutcome> previous_final_;
  std::optional<NextPlane> next_;
  double preview_ms_ = 0, final_ms_ = 0, apply_ms_ = 0, delivered_ms_ = 0;
  int hold_ms_ = 0;
  double unsupported_change_;
  QTimer* play_timer_;
  int play_frame_ = -1;
  std::shared_ptr<const FitOutcome> playing_;  // the outcome whose frames play
};

}  // namespace trusmesh::studio
