// app/studio/assist/snapping.h — snapping in Draw mode (issue 12 item 3, key G):
// with snapping on, a finished freehand stroke or clicked polyline is moved
// onto the boundary the image shows within +-2 mm where the boundary
// detector is confident, and stays exactly as drawn where it is not
// (core/assist/contour_snap.h, docs/assist.md "Snapping"). The slice is sampled and
// median speckle-reduced as for proposing (app/studio/assist/detector_slice.h), with
// the probe's beam from the session's phantom metadata when it has one. The
// snapped contour records source "snapped" and the detector's per-point
// confidence; it is added like any stroke (one SessionModel::addContour, so
// one undo step restores the session as it was before the stroke).
//
// Snapping runs on the GUI thread, inside the stroke's commit: it takes
// 2-11 ms per 25-30 mm stroke (sampling + median + snap; bench/snap_bench.cpp and the
// GUI test print it), well under a frame, and staying synchronous keeps a
// stroke one undoable change with no in-between state.
//
// The toggle is a studio setting (QSettings "draw/snapping", off by
// default), not a session field: it is how this user likes to draw, not a
// property of the data, and every contour records how it was made
// (`source`), so a session needs nothing more.
//
// Frames: strokes in plane mm (u, v) of the plane drawn on; contours in world LPS mm.
#pragma once

#include "core/assist/contour_snap.h"
#include "core/tools/drawing_tool.h"
#include "core/session/session.h"
#include "core/geometry/slice_plane.h"

#include <QObject>
#include <QString>

namespace trusmesh::studio {

class SessionModel;
class SliceCoordinator;
class SliceViewWidget;

/// What the last snap did (for the status bar, tests and measurements).
struct SnapReport {
  bool snapped = false;        ///< the contour was recorded as snapped (some point moved)
  bool detected = false;       ///< the detector ran (the stroke was long enough)
  bool used_beam = false;      ///< with the probe's beam (the session's phantom metadata)
  int points = 0;              ///< points of the contour made
  double moved_fraction = 0;   ///< of its points, the fraction moved
  double mean_shift_mm = 0;    ///< mean distance moved over the moved points, mm
  double ms = 0;               ///< sampling + speckle reduction + snapping, GUI thread
  std::string error;           ///< the detector threw (the stroke was kept as drawn)
};

class SnapController : public QObject {
  Q_OBJECT
 public:
  /// Installs itself as `slice`'s contour maker; reads the toggle from QSettings.
  SnapController(SliceCoordinator* coordinator, SessionModel* model, SliceViewWidget* slice, QObject* parent = nullptr);

  bool enabled() const { return enabled_; }
  /// Turns snapping on or off (saved in QSettings); emits enabledChanged and a message.
  void setEnabled(bool on);

  /// The contour `stroke` (plane mm of `plane`) becomes: snapped when
  /// snapping is on and the detector is confident somewhere along it
  /// (source Snapped, the snapped polyline's points and per-point confidence),
  /// else stroke_to_contour (source unset: hand). Id 0 (the model assigns one).
  Contour contourFor(const Stroke& stroke, const SlicePlane& plane);

  const SnapReport& last() const { return last_; }
  /// The last snap in a sentence, for the status bar ("" before the first).
  const QString& summary() const { return summary_; }
  /// The snapping settings (band +-2 mm, confidence 0.5, runs of 6 mm; core/assist/contour_snap.h).
  const SnapOptions& options() const { return options_; }

 signals:
  void enabledChanged(bool on);
  /// A status-bar message.
  void message(const QString& text);

 private:
  SliceCoordinator* coord_;
  SessionModel* model_;
  SnapOptions options_;
  SnapReport last_;
  QString summary_;
  bool enabled_ = false;
};

}  // namespace trusmesh::studio
