// app/studio/views/volume_view_widget.h — the 3D view: the volume's outline, the
// current slice as a textured plane in place (its own coarser reslice of the
// plane's whole cut through the volume), every visible contour as a coloured
// polyline (those on the current plane thicker), and an orientation marker
// (L, P, S). The mouse rotates it freely (VTK trackball camera). While the
// user drags in the 2D view it renders at most every `throttle_ms` so that
// it never costs the 2D view frames.
//
// Framing: after a new volume or a new session the camera shows the whole
// volume; then, once, it frames the content (issue 12 item 6): when visible
// contours first appear it frames them (with the fitted surface, if one is
// on show), and when the first final fitted surface appears (LiveFit calls
// setSurfaceBounds) it frames contours and surface together, keeping the
// direction of view, with a margin (kFrameMargin). It never moves a camera
// the user has moved (rotated, panned, zoomed: any change since the view
// last placed it), never after R with content on show, and never on a refit.
// R (resetCamera) shows the whole volume. Frames: world LPS mm.
#pragma once

#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_reslicer.h"

#include <Eigen/Geometry>
#include <QElapsedTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkNew.h>

#include <array>
#include <optional>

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
  /// With content on show (and not as part of loading a volume) it also
  /// ends the automatic framing of the content (see the file comment).
  void resetCamera();
  /// The bounds (world mm) of the fitted surface on show, or none; `final`:
  /// the cold fit, not a preview. LiveFit calls it with every result.
  void setSurfaceBounds(const std::optional<Eigen::AlignedBox3d>& bounds, bool final);
  /// What the automatic framing waits for: nothing (done, or the user moved
  /// the camera), contours to appear, or the first final surface.
  enum class AutoFrame { Off, Contours, Surface };
  AutoFrame autoFrame() const { return auto_frame_; }
  /// The content the automatic framing frames (world mm): the visible
  /// contours' points and the surface's bounds; empty if there is none.
  Eigen::AlignedBox3d contentBounds() const;
  /// How many times the camera was placed on the content (tests).
  int contentFramings() const { return content_framings_; }
  /// The content box's projection fills at most 1 / kFrameMargin of the view's height or width.
  static constexpr double kFrameMargin = 1.15;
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
  /// The camera's position, focal point, view up, view angle and parallel scale.
  using Pose = std::array<double, 11>;
  Pose pose() const;
  /// Places the camera so that `box` (world mm) fits the view with the margin, keeping the direction of view.
  void frameBox(const Eigen::AlignedBox3d& box);

  SliceCoordinator* coord_;
  SessionModel* model_;
  SliceReslicer reslicer_;
  SliceGrid grid_;
  unsigned dirty_ = kVolume | kSlice | kColor | kContours;
  bool scheduled_ = false;
  bool camera_pending_ = true;
  AutoFrame auto_frame_ = AutoFrame::Contours;
  std::optional<Pose> placed_;  // the camera as the view last placed it (a change since: the user moved it)
  std::optional<Eigen::AlignedBox3d> surface_box_;
  bool surface_final_ = false;
  int content_framings_ = 0;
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
