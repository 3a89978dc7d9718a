// app/studio/views/slice_view_widget.h — the 2D slice view: the volume resliced on
// the coordinator's plane at exactly the view's pixels (each screen pixel is
// the volume's trilinear value at the world point it maps to), the contours
// on the plane, faint marks where other contours cross it, the stroke being
// drawn, the plane origin's crosshair and orientation letters.
//
// Speckle reduction (View > Speckle reduction, the coordinator's speckle()):
// the resliced samples go through io/speckle.h's reduce_speckle before the
// grey mapping. While the plane moves (a drag, the wheel, pans and zooms,
// plane changes less than kSpeckleRefineMs apart) it uses the cheap variant
// (SpeckleQuality::cheap, a 3x3 median at twice the working pixel) and a
// single-shot timer refines to the chosen filter kSpeckleRefineMs after the
// last move, so reslicing stays interactive.
//
// A finished stroke becomes a contour through the contour maker
// (setContourMaker; the default is stroke_to_contour): snapping
// (app/studio/assist/snapping.h) moves it onto the boundary there.
//
// The event handler is thin: it turns a Qt mouse event into screen (device
// px) and plane (mm) coordinates once, asks core's tool_for_button() which
// tool takes it, and calls that Qt-free tool's push / drag / release
// (core/tools/navigation_tool.h, core/tools/drawing_tool.h, core/tools/window_level.h).
#pragma once

#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_reslicer.h"
#include "core/tools/drawing_tool.h"
#include "core/tools/navigation_tool.h"
#include "core/tools/slice_view.h"
#include "core/tools/window_level.h"
#include "io/speckle.h"

#include <QElapsedTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <array>
#include <functional>
#include <optional>
#include <vector>

class vtkActor;
class vtkImageActor;
class vtkImageData;
class vtkPolyData;
class vtkRenderer;
class vtkTextActor;
class vtkCornerAnnotation;
class QTimer;

namespace trusmesh::studio {

class SliceViewWidget : public QVTKOpenGLNativeWidget {
  Q_OBJECT
 public:
  SliceViewWidget(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent = nullptr);
  ~SliceViewWidget() override;

  /// The 2D camera (device pixels <-> plane mm).
  const SliceView& view() const { return view_; }
  /// Zooms to fit the plane's cut through the volume (R).
  void fitToVolume();
  /// Centres the camera on plane point `uv` (mm), keeping the zoom.
  void centerOn(const Eigen::Vector2d& uv);
  /// Widget position (logical px, as in QMouseEvent::localPos) to device px.
  Eigen::Vector2d toScreen(const QPointF& local) const;
  /// Device px to widget position (logical px).
  QPointF toLocal(const Eigen::Vector2d& screen) const;

  // Drawing actions (keyboard): each returns whether it did something.
  bool finishStroke(bool close);
  bool dropLastPoint();
  bool cancelStroke();
  const DrawingTool& drawingTool() const { return drawing_; }

  /// Performs pending updates (reslice, grey mapping, overlays) and renders now.
  void renderNow();
  /// Renders soon (after others add their own overlay actors to renderer()).
  void scheduleRender() { request(kOverlay); }
  /// Defers scheduled renders by up to `ms` from now: a result that renders
  /// anyway (the live fit's) is on its way, so one frame shows both.
  /// renderNow() ends the hold.
  void holdRendering(int ms);
  /// How many times renderNow() has run (tests, benchmarks).
  int renderCount() const { return render_count_; }
  /// The 2D renderer: plane coordinates (mm), image at z = 0, overlays at z = 0.5.
  vtkRenderer* renderer() const { return renderer_.Get(); }
  /// The volume's samples on the slice shown (grid pixels, NaN outside),
  /// before speckle reduction, and their grid.
  const float* sliceValues() const { return reslicer_.values(); }
  SliceGrid sliceGrid() const { return shown_grid_; }
  /// The values behind the grey picture: sliceValues() speckle-reduced as
  /// the coordinator's speckle() says (the same pointer when off).
  const float* shownValues() const;
  /// How the slice on screen was filtered: the chosen filter (off: none) and
  /// whether at full quality or the cheap one used while the plane moves.
  SpeckleFilter shownSpeckle() const { return shown_speckle_; }
  SpeckleQuality shownSpeckleQuality() const { return shown_quality_; }
  /// Whether a refine to full quality is due (the cheap filter is on screen).
  bool speckleRefinePending() const;
  /// Time of the last speckle reduction, ms (0 when off).
  double lastSpeckleMs() const { return last_speckle_ms_; }
  /// How long after the last move the slice is refined to the chosen filter, ms.
  static constexpr int kSpeckleRefineMs = 200;

  /// What a finished stroke becomes (plane: the coordinator's, on which it
  /// was drawn); the contour's id is assigned by the model. Empty: the
  /// default, stroke_to_contour.
  using ContourMaker = std::function<Contour(const Stroke& stroke, const SlicePlane& plane)>;
  void setContourMaker(ContourMaker maker) { contour_maker_ = std::move(maker); }
  /// Time of the last reslice + grey mapping, ms.
  double lastUpdateMs() const { return last_update_ms_; }
  /// Window/level from the 1st–99th percentiles of the slice on screen (Ctrl+J).
  WindowLevel autoWindowLevel() const;

 signals:
  /// The pointer is over `world` (mm) where the volume has `value` (NaN outside).
  void cursorInfo(double x, double y, double z, double value);
  void cursorLeft();
  /// The stroke in progress changed (for enabling Enter / Backspace / Esc).
  void strokeChanged();
  /// A stroke became contour `id`.
  void contourCommitted(int id);

 protected:
  bool event(QEvent* e) override;
  void resizeEvent(QResizeEvent* e) override;

 private:
  enum Dirty : unsigned { kReslice = 1, kGrey = 2, kOverlay = 4, kFilter = 8 };
  void request(unsigned what);
  void renderWhenDue();  // a scheduled render: now, or when the hold ends
  int holdLeft() const;
  void onPress(QMouseEvent* e);
  void onMove(QMouseEvent* e);
  void onRelease(QMouseEvent* e);
  void onDoubleClick(QMouseEvent* e);
  void onWheel(QWheelEvent* e);
  void reportCursor(const Eigen::Vector2d& screen);
  void commit(const Stroke& s);
  void noteMotion();  // the plane or the camera moved: cheap filtering while it goes on
  void updateSlice();
  void updateFilter();
  void updateGrey();
  void updateOverlays();
  void updateCamera();
  void updateLabels();

  SliceCoordinator* coord_;
  SessionModel* model_;
  SliceView view_;
  SliceReslicer reslicer_;
  SliceGrid shown_grid_;
  NavigationTool nav_;
  DrawingTool drawing_;
  WindowLevelTool wl_tool_;
  std::optional<StudioTool> active_;  // the tool of the gesture in progress
  Qt::MouseButton active_button_ = Qt::NoButton;
  unsigned dirty_ = kReslice | kGrey | kOverlay;
  bool scheduled_ = false;
  QElapsedTimer hold_;  // holdRendering(): since when, for how long
  int hold_ms_ = 0;
  int render_count_ = 0;
  bool fit_pending_ = true;
  double last_update_ms_ = 0;
  std::optional<Eigen::Vector2d> last_cursor_;
  ContourMaker contour_maker_;
  // Speckle reduction of the shown slice.
  std::vector<float> filtered_;          // the reduced samples (unused when off)
  SpeckleFilter shown_speckle_ = SpeckleFilter::off;
  SpeckleQuality shown_quality_ = SpeckleQuality::full;
  bool moving_ = false;                  // the next filtering is cheap
  QElapsedTimer last_motion_;
  QTimer* refine_timer_ = nullptr;
  double last_speckle_ms_ = 0;

  vtkNew<vtkRenderer> renderer_;
  vtkNew<vtkImageData> grey_;
  vtkNew<vtkImageActor> image_actor_;
  vtkNew<vtkPolyData> contours_pd_, selected_pd_, crossings_pd_, stroke_pd_, stroke_pts_pd_, rubber_pd_, cross_pd_;
  vtkNew<vtkActor> contours_actor_, selected_actor_, crossings_actor_, stroke_actor_, stroke_pts_actor_, rubber_actor_,
      cross_actor_;
  std::array<vtkSmartPointer<vtkTextActor>, 4> edge_labels_;  // right, left, top, bottom
  vtkNew<vtkCornerAnnotation> corner_;
};

}  // namespace trusmesh::studio
