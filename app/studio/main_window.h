// app/studio/main_window.h — the studio's window: the 2D slice view and the
// 3D view side by side, the contour/display panel, menus (View > Speckle
// reduction, Draw > Snap to Boundary), the toolbar of modes, the status bar
// (world position and intensity under the cursor, the current plane, load
// progress). It wires parts together and shows the
// Document (app/studio/model/document.h: the files open, their checksum and
// initial window/level, what opening and saving change); the logic lives in
// core/ (tools, geometry), the model/ library and the views.
#pragma once

#include "app/studio/panels/contour_panel.h"
#include "app/studio/model/document.h"
#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/views/volume_view_widget.h"

#include "vspring/mesh.h"

#include <QFutureWatcher>
#include <QMainWindow>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QAction;
class QLabel;
class QMenu;
class QProgressBar;
class QToolButton;

namespace trusmesh::studio {
class ExportActions;  // app/studio/export_actions.h
class Recovery;       // app/studio/recovery.h
class LiveFit;        // app/studio/fit/live_fit.h
class ProposalController;  // app/studio/assist/proposal.h
class SnapController;      // app/studio/assist/snapping.h
}  // namespace trusmesh::studio

namespace trusmesh::studio {

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens an image as a new session (loaded off the GUI thread; loaded() follows).
  void openImage(const QString& path);
  /// Opens a session and the image it names (relative to the session's
  /// folder), or `image` instead if given. A session without an image keeps
  /// the current one. On any error the current session and image stay.
  void openSession(const QString& path, const QString& image = QString());
  /// The embedded default: kDefaultSession if it exists, else the built-in phantom.
  void openDefault();
  /// Saves the session (contours, image path + checksum, window/level) atomically.
  bool saveSession(const QString& path);
  bool isLoading() const { return loading_; }

  /// Batch mode (--screenshot, --benchmark-reslice): errors go to stderr, no dialogs.
  void setBatchMode(bool on) { batch_ = on; }
  bool batchMode() const { return batch_; }
  /// Ask before discarding unsaved contours (off in tests).
  void setConfirmDiscard(bool on) { confirm_discard_ = on; }

  SliceCoordinator* coordinator() { return &coord_; }
  SessionModel* sessionModel() { return &model_; }
  SliceViewWidget* sliceView() { return slice_; }
  VolumeViewWidget* volumeView() { return volume_; }
  ContourPanel* panel() { return panel_; }
  /// File > Export / Import (mesh, label map, screenshots, Slicer markups).
  ExportActions* exportActions() { return export_actions_; }
  /// The recovery copy of unsaved changes and the restore offer.
  Recovery* recovery() { return recovery_; }
  /// The live fit: worker thread, Fit panel, surface in 3D, outline in 2D, next plane (N).
  LiveFit* liveFit() { return live_fit_; }
  /// Propose contours (P): the detector's runs on the current slice, pending until Enter / a click / Esc.
  ProposalController* proposals() { return proposals_; }
  /// Snapping in Draw mode (G): finished strokes move onto the detected boundary where it is clear.
  SnapController* snapping() { return snap_; }
  /// View > Speckle reduction (K cycles): shows the slice with `f` and marks
  /// the session modified (saved in its display settings; not an undo step,
  /// as window/level is not).
  void setSpeckle(SpeckleFilter f);
  /// The final fitted surface of the session as it is now (world LPS mm,
  /// closed, outward; equal to `trusmesh fit` on the saved session), or
  /// nullopt while a fit is in flight, with fewer than 2 contours, or after a
  /// fit error. LiveFit::waitForFit() waits for it.
  std::optional<vspring::QuadMesh> fittedMesh() const;
  /// The files open now and what they opened with (Qt-free).
  const Document& document() const { return doc_; }
  QString imagePath() const { return QString::fromStdString(doc_.image_path()); }
  QString imageSha256() const { return QString::fromStdString(doc_.image_sha256()); }
  QString sessionPath() const { return QString::fromStdString(doc_.session_path()); }
  QString lastError() const { return last_error_; }
  QString statusPosition() const;
  QString statusPlane() const;
  /// The action with this objectName (e.g. "draw", "axial", "save"), or nullptr.
  QAction* action(const QString& name) const;
  /// Renders both views now and grabs the whole window, 3D content included.
  QImage grabWindow();

 signals:
  /// A load (image or session) finished; ok = false if it failed or was cancelled.
  void loaded(bool ok);

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void buildActions();
  void buildMenus();
  void buildStatusBar();
  void startLoad(const QString& what, std::function<LoadedImage(const io::Progress&)> work,
                 std::function<void(LoadedImage&)> apply);
  void setVolume(std::shared_ptr<const Volume> v, const std::optional<Display>& display);
  void showError(const QString& text);
  void showWarning(const QString& text);
  bool maybeDiscard();
  void addRecent(const QString& path);
  void rebuildRecentMenu();
  void updateTitle();
  void updateStrokeActions();
  void updatePlaneStatus();
  void snap(Orientation o);
  void resetView();
  void selectionMoved(int id);
  void applyDisplaySpeckle(const std::optional<Display>& display);  // a session's (absent: off), not a change
  QAction* makeAction(const QString& name, const QString& text, const QKeySequence& key, std::function<void()> fn);

  SliceCoordinator coord_;
  SessionModel model_;
  SliceViewWidget* slice_ = nullptr;
  VolumeViewWidget* volume_ = nullptr;
  ContourPanel* panel_ = nullptr;
  QLabel* pos_label_ = nullptr;
  QLabel* value_label_ = nullptr;
  QLabel* plane_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QToolButton* cancel_button_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QFutureWatcher<LoadedImage>* watcher_ = nullptr;
  std::function<void(LoadedImage&)> pending_apply_;
  std::shared_ptr<std::atomic<bool>> cancel_flag_;
  bool loading_ = false;
  bool batch_ = false;
  bool confirm_discard_ = true;
  Document doc_;
  QString last_error_;
  ExportActions* export_actions_ = nullptr;  // children of the window
  Recovery* recovery_ = nullptr;
  LiveFit* live_fit_ = nullptr;
  ProposalController* proposals_ = nullptr;
  SnapController* snap_ = nullptr;
};

}  // namespace trusmesh::studio
