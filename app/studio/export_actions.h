// app/studio/export_actions.h — the studio's File menu exports and imports:
//   - Export Mesh: the fitted surface as STL (binary), OBJ, PLY or VTP at a
//     chosen refinement level, world mm in LPS or RAS (the space stated in
//     the file's header/comment the way 3D Slicer reads it), checked first
//     with the logic of `trusmesh check` (watertight, no self-intersections)
//     and refused with the reason otherwise;
//   - Export Label Map: the enclosed volume voxelised on the loaded image's
//     grid (NRRD or NIfTI, the image's origin, spacing and direction);
//   - Save Screenshot of the 2D / 3D view (PNG);
//   - Import / Export 3D Slicer markups curves (.mrk.json).
// The surface is the live fit's final surface when that is the fit of the
// session as it is at the chosen level (LiveFit::fittedOutcome); otherwise
// it is fitted here, off the GUI thread, exactly as `trusmesh fit` fits the
// session (its "fit" options, the chosen level): the export may use another
// level than the live fit, or run while the live fit is still working. Every write is atomic (io/atomic_file.h):
// a refused, failed or cancelled export leaves the disk as it was.
// The menu actions open dialogs; the public functions below are what they
// call once the user has chosen (tests and the command line call them too).
// The rules and the jobs are Qt-free (app/studio/model/export_jobs.h); this
// class keeps the dialogs, the actions and the worker thread's watcher.
#pragma once

#include "app/studio/model/export_jobs.h"

#include <QFutureWatcher>
#include <QObject>
#include <QPointer>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

class QAction;
class QProgressDialog;

namespace trusmesh::studio {

class MainWindow;

// The parts without Qt (refusal rules, space conversion, the jobs) are in
// app/studio/model/export_jobs.h, tested headless.

// ---- the studio's actions -------------------------------------------------------

class ExportActions : public QObject {
  Q_OBJECT
 public:
  /// Creates the actions (objectNames "exportMesh", "exportLabelMap",
  /// "screenshot2D", "screenshot3D", "importMarkups", "exportMarkups") and
  /// puts them in the window's File menu, before Quit.
  explicit ExportActions(MainWindow* window);
  ~ExportActions() override;

  enum class View { Slice2D, Volume3D };

  /// Starts a mesh export (fit in a worker thread, progress dialog with
  /// Cancel); finished() follows. Returns false (and shows why) if it could
  /// not start: an unsupported extension, a folder that does not exist, an
  /// export already running.
  bool exportMesh(const QString& path, const MeshExportOptions& options);
  /// Starts a label map export on the loaded image's grid; finished() follows.
  bool exportLabelMap(const QString& path);
  /// Writes a PNG of one view, as it is on screen. Synchronous.
  bool saveScreenshot(View view, const QString& path);
  /// Adds the curves of a Slicer markups file to the session as contours
  /// (one undo step). The file's coordinate system (LPS or RAS) is honoured.
  bool importMarkups(const QString& path);
  /// Writes the session's contours as Slicer markups curves in `space`.
  bool exportMarkups(const QString& path, io::Space space);

  bool isBusy() const { return busy_; }
  /// The last error, refusal or success message.
  QString lastMessage() const { return last_message_; }

 signals:
  /// An export started by exportMesh / exportLabelMap ended (ok = written).
  void finished(bool ok, const QString& message);

 private:
  void chooseMesh();
  void chooseLabelMap();
  void chooseScreenshot(View view);
  void chooseImportMarkups();
  void chooseExportMarkups();
  bool start(const QString& what, std::function<ExportJobResult(const JobProgress&)> job);
  void jobDone();
  void fail(const QString& text);
  void report(const QString& text);
  QAction* make(const char* name, const QString& text, std::function<void()> fn);

  MainWindow* window_;
  QFutureWatcher<ExportJobResult>* watcher_ = nullptr;
  QPointer<QProgressDialog> progress_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  QString job_what_;
  QString last_message_;
  bool busy_ = false;
};

}  // namespace trusmesh::studio
