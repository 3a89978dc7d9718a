// app/studio/volume_view_widget.h — the 3D view: the volume's outline, the
// current slice as a textured plane in place (its own coarser reslice of the
// plane's whole cut through the volume), every visible contour as a coloured
// polyline (those on the current plane thicker), and an orientation marker
// (L, P, S). The mouse rotates it freely (VTK trackball camera). While the
// user drags in the 2D view it renders at most every `throttle_ms` so that
// it never costs the 2D view frames.
#pragma once

#include "app/studio/session_model.h"
#include "app/studio/slice_coordinator.h"
#include "app/studio/slice_reslicer.h"

#include <QElapsedTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkNew.h>

class QTimer;
class vtkActor;
class vtkAxesActor;
class vtkImageActor;
class vtkImageData;
class vtkMatrix4x4;
class vtkOrientationMarkerWidget;
class vtkPolyData;
class vtkRenderer;

namespace trusmesh::studio {

class VolumeViewWidget : public QVTKOpenGLNativeWidget {
  Q_OBJECT
 public:
  VolumeViewWidget(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent = nullptr);
  ~VolumeViewWidget() override;

  /// Looks at the whole volume from the front (anterior), superior up (R).
  void resetCamera();
  /// Performs pending updates and renders now (ignores the throttle).
  void renderNow();
  /// Renders soon (throttled while dragging), e.g. after a change to an actor
  /// that another part added to renderer().
  void scheduleRender() { request(0); }
  /// Defers scheduled renders by up to `ms` from now: a result that renders
  /// anyway (the live fit's) is on its way, so one frame shows both.
  /// renderNow() ends the hold.
  void holdRendering(int ms);
  /// How many times renderNow() has run (tests, benchmarks).
  int renderCount() const { return render_count_; }
  /// The 3D renderer (world mm).
  vtkRenderer* renderer() const { return renderer_.Get(); }
  /// The layer above renderer() (same camera, no depth test against the
  /// scene) where the contours show faintly through the slice and the
  /// surface; others add faint copies of their marks here.
  vtkRenderer* overlayRenderer() const { return ghosts_.Get(); }
  /// Time of the last slice reslice + colour mapping, ms.
  double lastUpdateMs() const { return last_update_ms_; }
  /// Minimum time between renders while the user drags in the 2D view.
  int throttle_ms = 150;
  /// How many renders were skipped or deferred by the throttle.
  int throttledCount() const { return throttled_; }

 protected:
  bool event(QEvent* e) override;

 private:
  enum Dirty : unsigned { kSlice = 1, kColor = 2, kContours = 4, kVolume = 8 };
  void request(unsigned what);
  void updateVolume();
  void updateSlice();
  void updateColor();
  void updateContours();

  SliceCoordinator* coord_;
  SessionModel* model_;
  SliceReslicer reslicer_;
  SliceGrid grid_;
  unsigned dirty_ = kVolume | kSlice | kColor | kContours;
  bool scheduled_ = false;
  bool camera_pending_ = true;
  QTimer* timer_;
  QElapsedTimer since_render_;
  QElapsedTimer hold_;  // holdRendering(): since when, for how long
  int hold_ms_ = 0;
  int render_count_ = 0;
  int holdLeft() const;
  int throttled_ = 0;
  double last_update_ms_ = 0;

  vtkNew<vtkRenderer> renderer_;
  vtkNew<vtkRenderer> ghosts_;
  vtkNew<vtkPolyData> outline_pd_, contours_pd_, current_pd_, slice_edge_pd_;
  vtkNew<vtkActor> outline_actor_, contours_actor_, current_actor_, slice_edge_actor_;
  vtkNew<vtkImageData> rgba_;
  vtkNew<vtkImageActor> slice_actor_;
  vtkNew<vtkMatrix4x4> slice_matrix_;
  vtkNew<vtkAxesActor> axes_;
  vtkNew<vtkOrientationMarkerWidget> marker_;
};

}  // namespace trusmesh::studio
