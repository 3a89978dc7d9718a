#include "app/studio/views/slice_view_widget.h"

#include "app/studio/views/colors.h"
#include "app/studio/views/vtk_helpers.h"
#include "core/session/contour_list.h"

#include <QMouseEvent>
#include <QTimer>
#include <QWheelEvent>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCornerAnnotation.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkImageProperty.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace trusmesh::studio {

namespace {

constexpr double kOverlayZ = 0.5;  // overlays lie just in front of the image (z = 0)

std::optional<MouseButton> to_button(Qt::MouseButton b) {
  switch (b) {
    case Qt::LeftButton: return MouseButton::Left;
    case Qt::MiddleButton: return MouseButton::Middle;
    case Qt::RightButton: return MouseButton::Right;
    default: return std::nullopt;
  }
}

KeyModifiers to_mods(Qt::KeyboardModifiers m) { return KeyModifiers{(m & Qt::ShiftModifier) != 0, (m & Qt::ControlModifier) != 0}; }

Eigen::Vector3d lift(const Eigen::Vector2d& p) { return {p.x(), p.y(), kOverlayZ}; }

void setup_overlay(vtkActor* actor, vtkPolyData* pd, double width, double opacity, bool use_scalars, const Rgb& color = {1, 1, 1}) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd);
  mapper->SetScalarVisibility(use_scalars);
  mapper->SetColorModeToDirectScalars();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->SetPointSize(static_cast<float>(width));
  actor->GetProperty()->SetOpacity(opacity);
  actor->GetProperty()->SetColor(color[0], color[1], color[2]);
  actor->GetProperty()->SetLighting(false);
  actor->PickableOff();
}

const char* tool_name(StudioTool t) {
  switch (t) {
    case StudioTool::Navigate: return "Navigate";
    case StudioTool::Draw: return "Draw";
    case StudioTool::WindowLevel: return "Window/level";
  }
  return "";
}

}  // namespace

SliceViewWidget::SliceViewWidget(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent)
    : QVTKOpenGLNativeWidget(parent), coord_(coordinator), model_(model) {
  setMinimumSize(200, 200);
  setMouseTracking(true);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  setRenderWindow(window);
  renderWindow()->AddRenderer(renderer_);
  renderer_->SetBackground(0, 0, 0);
  renderer_->GetActiveCamera()->ParallelProjectionOn();
  renderer_->InteractiveOff();

  grey_->SetExtent(0, 0, 0, 0, 0, 0);
  grey_->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  *static_cast<unsigned char*>(grey_->GetScalarPointer()) = 0;
  image_actor_->GetMapper()->SetInputData(grey_);
  image_actor_->InterpolateOff();  // one texel per screen pixel: show the samples as they are
  image_actor_->GetProperty()->SetColorWindow(255);
  image_actor_->GetProperty()->SetColorLevel(127.5);
  image_actor_->PickableOff();
  renderer_->AddViewProp(image_actor_);

  setup_overlay(crossings_actor_, crossings_pd_, 7, 0.55, true);
  setup_overlay(contours_actor_, contours_pd_, 2, 1.0, true);
  setup_overlay(selected_actor_, selected_pd_, 4, 1.0, false, {1, 1, 1});
  setup_overlay(rubber_actor_, rubber_pd_, 1, 0.6, false, {1, 1, 0.3});
  setup_overlay(stroke_actor_, stroke_pd_, 2, 1.0, false, {1, 1, 0.3});
  setup_overlay(stroke_pts_actor_, stroke_pts_pd_, 5, 1.0, false, {1, 1, 0.3});
  setup_overlay(cross_actor_, cross_pd_, 1, 0.8, false, {0.3, 1.0, 0.3});
  for (vtkActor* a : {crossings_actor_.Get(), selected_actor_.Get(), contours_actor_.Get(), rubber_actor_.Get(),
                      stroke_actor_.Get(), stroke_pts_actor_.Get(), cross_actor_.Get()})
    renderer_->AddActor(a);

  for (auto& label : edge_labels_) {
    label = vtkSmartPointer<vtkTextActor>::New();
    label->GetTextProperty()->SetFontSize(15);
    label->GetTextProperty()->SetColor(1.0, 0.85, 0.3);
    label->GetTextProperty()->SetJustificationToCentered();
    label->GetTextProperty()->SetVerticalJustificationToCentered();
    label->GetTextProperty()->BoldOn();
    label->PickableOff();
    renderer_->AddActor2D(label);
  }
  corner_->SetMaximumFontSize(13);
  corner_->SetLinearFontScaleFactor(2);
  corner_->SetNonlinearFontScaleFactor(1);
  corner_->GetTextProperty()->SetColor(0.85, 0.85, 0.85);
  corner_->PickableOff();
  renderer_->AddViewProp(corner_);

  refine_timer_ = new QTimer(this);
  refine_timer_->setSingleShot(true);
  refine_timer_->setInterval(kSpeckleRefineMs);
  connect(refine_timer_, &QTimer::timeout, this, [this] {
    moving_ = false;
    if (shown_quality_ == SpeckleQuality::cheap) request(kFilter);
  });
  connect(coord_, &SliceCoordinator::planeChanged, this, [this] {
    noteMotion();
    request(kReslice | kOverlay);
  });
  connect(coord_, &SliceCoordinator::speckleChanged, this, [this] { request(kFilter | kOverlay); });
  connect(coord_, &SliceCoordinator::windowLevelChanged, this, [this] { request(kGrey | kOverlay); });
  connect(coord_, &SliceCoordinator::volumeChanged, this, [this] {
    reslicer_.set_volume(coord_->volume());
    fit_pending_ = true;
    request(kReslice | kOverlay);
  });
  connect(coord_, &SliceCoordinator::toolChanged, this, [this](StudioTool t) {
    if (t != StudioTool::Draw) cancelStroke();
    setCursor(t == StudioTool::Draw ? Qt::CrossCursor : t == StudioTool::WindowLevel ? Qt::SizeAllCursor : Qt::ArrowCursor);
    request(kOverlay);
  });
  connect(model_, &SessionModel::contoursChanged, this, [this] { request(kOverlay); });
  connect(model_, &SessionModel::selectionChanged, this, [this] { request(kOverlay); });
}

SliceViewWidget::~SliceViewWidget() = default;

Eigen::Vector2d SliceViewWidget::toScreen(const QPointF& local) const {
  const double r = devicePixelRatioF();
  return {local.x() * r, local.y() * r};
}

QPointF SliceViewWidget::toLocal(const Eigen::Vector2d& screen) const {
  const double r = devicePixelRatioF();
  return {screen.x() / r, screen.y() / r};
}

void SliceViewWidget::request(unsigned what) {
  dirty_ |= what;
  if (scheduled_) return;
  scheduled_ = true;
  QTimer::singleShot(0, this, [this] { renderWhenDue(); });
}

void SliceViewWidget::renderWhenDue() {
  if (!scheduled_) return;  // rendered meanwhile
  if (const int left = holdLeft(); left > 0) {
    QTimer::singleShot(left, this, [this] { renderWhenDue(); });
    return;
  }
  renderNow();
}

void SliceViewWidget::holdRendering(int ms) {
  hold_.start();
  hold_ms_ = ms;
}

int SliceViewWidget::holdLeft() const {
  return hold_ms_ > 0 && hold_.isValid() ? static_cast<int>(hold_ms_ - hold_.elapsed()) : 0;
}

void SliceViewWidget::resizeEvent(QResizeEvent* e) {
  QVTKOpenGLNativeWidget::resizeEvent(e);
  const double r = devicePixelRatioF();
  view_.resize(static_cast<int>(std::lround(width() * r)), static_cast<int>(std::lround(height() * r)));
  request(kReslice | kOverlay);
}

void SliceViewWidget::fitToVolume() {
  fit_pending_ = true;
  request(kReslice | kOverlay);
}

void SliceViewWidget::centerOn(const Eigen::Vector2d& uv) {
  view_.center = uv;
  request(kReslice | kOverlay);
}

// ---- events: turn Qt events into tool calls ---------------------------------

bool SliceViewWidget::event(QEvent* e) {
  switch (e->type()) {
    case QEvent::MouseButtonPress: onPress(static_cast<QMouseEvent*>(e)); return true;
    case QEvent::MouseMove: onMove(static_cast<QMouseEvent*>(e)); return true;
    case QEvent::MouseButtonRelease: onRelease(static_cast<QMouseEvent*>(e)); return true;
    case QEvent::MouseButtonDblClick: onDoubleClick(static_cast<QMouseEvent*>(e)); return true;
    case QEvent::Wheel: onWheel(static_cast<QWheelEvent*>(e)); return true;
    case QEvent::Leave:
      last_cursor_.reset();
      emit cursorLeft();
      return QOpenGLWidget::event(e);
    // Keys never reach VTK's interactor: the studio's actions own the keyboard.
    case QEvent::KeyPress:
    case QEvent::KeyRelease:
    case QEvent::ShortcutOverride: return QOpenGLWidget::event(e);
    default: return QVTKOpenGLNativeWidget::event(e);
  }
}

void SliceViewWidget::onPress(QMouseEvent* e) {
  setFocus(Qt::MouseFocusReason);
  const auto button = to_button(e->button());
  if (!button || active_ || !coord_->volume()) return;
  const Eigen::Vector2d s = toScreen(e->localPos());
  active_ = tool_for_button(coord_->tool(), *button);
  active_button_ = e->button();
  switch (*active_) {
    case StudioTool::Draw:
      drawing_.push(view_.screen_to_plane(s), view_.mm_per_px);
      emit strokeChanged();
      request(kOverlay);
      break;
    case StudioTool::WindowLevel:
      wl_tool_.push(s, coord_->windowLevel(), coord_->intensityRange());
      coord_->setInteracting(true);
      break;
    case StudioTool::Navigate:
      nav_.push(*button, to_mods(e->modifiers()), s);
      coord_->setInteracting(true);
      break;
  }
}

void SliceViewWidget::onMove(QMouseEvent* e) {
  const Eigen::Vector2d s = toScreen(e->localPos());
  if (active_) {
    switch (*active_) {
      case StudioTool::Draw:
        drawing_.drag(view_.screen_to_plane(s), view_.mm_per_px);
        request(kOverlay);
        break;
      case StudioTool::WindowLevel: coord_->setWindowLevel(wl_tool_.drag(s)); break;
      case StudioTool::Navigate: {
        SlicePlane plane = coord_->plane();
        const NavigationGesture g = nav_.drag(s, plane, view_);
        if (g == NavigationGesture::Zoom || g == NavigationGesture::Pan) {
          noteMotion();
          request(kReslice | kOverlay);
        } else if (g != NavigationGesture::None) {
          coord_->setPlane(plane);
        }
        break;
      }
    }
  } else if (coord_->tool() == StudioTool::Draw && drawing_.active()) {
    drawing_.hover(view_.screen_to_plane(s));
    request(kOverlay);
  }
  reportCursor(s);
}

void SliceViewWidget::onRelease(QMouseEvent* e) {
  if (!active_ || e->button() != active_button_) return;
  const Eigen::Vector2d s = toScreen(e->localPos());
  const StudioTool t = *active_;
  active_.reset();
  active_button_ = Qt::NoButton;
  switch (t) {
    case StudioTool::Draw:
      if (auto stroke = drawing_.release(view_.screen_to_plane(s), view_.mm_per_px)) commit(*stroke);
      emit strokeChanged();
      request(kOverlay);
      break;
    case StudioTool::WindowLevel: wl_tool_.release(); break;
    case StudioTool::Navigate: nav_.release(); break;
  }
  coord_->setInteracting(false);
}

void SliceViewWidget::onDoubleClick(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton || coord_->tool() != StudioTool::Draw) return;
  finishStroke(false);
}

void SliceViewWidget::onWheel(QWheelEvent* e) {
  const auto volume = coord_->volume();
  if (!volume) return;
  const QPoint d = e->angleDelta();
  const double notches = (d.y() != 0 ? d.y() : d.x()) / 120.0;  // Shift+wheel may arrive horizontal
  if (notches == 0) return;
  SlicePlane plane = coord_->plane();
  nav_.wheel(notches, to_mods(e->modifiers()), volume->grid, plane);
  coord_->setPlane(plane);
  reportCursor(toScreen(e->position()));
}

void SliceViewWidget::reportCursor(const Eigen::Vector2d& s) {
  last_cursor_ = s;
  const auto volume = coord_->volume();
  if (!volume) return;
  const Eigen::Vector3d w = coord_->plane().to_world(view_.screen_to_plane(s));
  emit cursorInfo(w.x(), w.y(), w.z(), volume->sample(w, std::numeric_limits<float>::quiet_NaN()));
}

// ---- drawing actions --------------------------------------------------------

void SliceViewWidget::commit(const Stroke& s) {
  Contour c = contour_maker_ ? contour_maker_(s, coord_->plane()) : stroke_to_contour(s, coord_->plane(), 0);
  c.id = 0;  // the model assigns the next free id
  const int id = model_->addContour(std::move(c));
  emit contourCommitted(id);
}

bool SliceViewWidget::finishStroke(bool close) {
  auto s = drawing_.finish(close, view_.mm_per_px);
  if (!s) return false;
  commit(*s);
  emit strokeChanged();
  request(kOverlay);
  return true;
}

bool SliceViewWidget::dropLastPoint() {
  if (!drawing_.can_drop_last()) return false;
  drawing_.drop_last();
  emit strokeChanged();
  request(kOverlay);
  return true;
}

bool SliceViewWidget::cancelStroke() {
  if (!drawing_.can_cancel()) return false;
  drawing_.cancel();
  if (active_ == StudioTool::Draw) active_.reset();
  emit strokeChanged();
  request(kOverlay);
  return true;
}

WindowLevel SliceViewWidget::autoWindowLevel() const {
  const float* v = shownValues();  // of the picture on screen, speckle reduction included
  if (!v) return coord_->windowLevel();
  const std::vector<float> samples(v, v + static_cast<std::size_t>(shown_grid_.width) * shown_grid_.height);
  return window_level_from_percentiles(samples, 0.01, 0.99, coord_->windowLevel());
}

// ---- rendering --------------------------------------------------------------

void SliceViewWidget::renderNow() {
  scheduled_ = false;
  hold_ms_ = 0;
  ++render_count_;
  const auto volume = coord_->volume();
  if (volume && fit_pending_ && view_.width > 1 && view_.height > 1) {
    view_.fit(plane_box_intersection(volume->grid, coord_->plane()));
    fit_pending_ = false;
    dirty_ |= kReslice | kOverlay;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const bool timed = dirty_ & (kReslice | kGrey | kFilter);
  if (dirty_ & kReslice) updateSlice();
  if (dirty_ & (kReslice | kFilter)) updateFilter();
  if (dirty_ & (kReslice | kGrey | kFilter)) updateGrey();
  if (timed) last_update_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  updateOverlays();
  updateCamera();
  updateLabels();
  dirty_ = 0;
  renderWindow()->Render();
}

void SliceViewWidget::updateSlice() {
  if (!coord_->volume()) return;
  shown_grid_ = view_.pixel_grid();
  reslicer_.reslice(coord_->plane(), shown_grid_);
}

void SliceViewWidget::noteMotion() {
  // A drag, or plane changes in quick succession (the wheel, key repeats):
  // the plane is moving, so filter cheaply until it rests for kSpeckleRefineMs.
  moving_ = coord_->interacting() || (last_motion_.isValid() && last_motion_.elapsed() < kSpeckleRefineMs);
  last_motion_.restart();
}

const float* SliceViewWidget::shownValues() const {
  if (shown_speckle_ == SpeckleFilter::off || filtered_.empty()) return reslicer_.values();
  return filtered_.data();
}

bool SliceViewWidget::speckleRefinePending() const {
  return (shown_quality_ == SpeckleQuality::cheap && shown_speckle_ != SpeckleFilter::off) ||
         (dirty_ & (kReslice | kFilter)) != 0;
}

void SliceViewWidget::updateFilter() {
  const float* raw = reslicer_.values();
  const SpeckleFilter f = coord_->speckle();
  shown_speckle_ = f;
  shown_quality_ = SpeckleQuality::full;
  last_speckle_ms_ = 0;
  if (!raw || f == SpeckleFilter::off) {
    filtered_.clear();
    return;
  }
  const SliceGrid& g = shown_grid_;
  const std::size_t n = static_cast<std::size_t>(g.width) * g.height;
  filtered_.resize(n);
  const SpeckleQuality q = moving_ ? SpeckleQuality::cheap : SpeckleQuality::full;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    reduce_speckle(f, raw, filtered_.data(), g.width, g.height, g.spacing, q);
  } catch (const std::exception& e) {  // a degenerate grid: show the samples as they are
    std::fprintf(stderr, "warning: speckle reduction: %s\n", e.what());
    std::copy(raw, raw + n, filtered_.begin());
  }
  last_speckle_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  shown_quality_ = q;
  if (q == SpeckleQuality::cheap) refine_timer_->start();  // restarts: refine once the motion stops
}

void SliceViewWidget::updateGrey() {
  const float* v = shownValues();
  if (!v) {
    image_actor_->SetVisibility(false);
    return;
  }
  image_actor_->SetVisibility(true);
  const SliceGrid& g = shown_grid_;
  int ext[6];
  grey_->GetExtent(ext);
  if (ext[1] != g.width - 1 || ext[3] != g.height - 1 || ext[4] != 0 || ext[5] != 0) {
    grey_->SetExtent(0, g.width - 1, 0, g.height - 1, 0, 0);
    grey_->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  }
  grey_->SetOrigin(g.origin.x(), g.origin.y(), 0);
  grey_->SetSpacing(g.spacing, g.spacing, 1);
  apply_window_level(coord_->windowLevel(), v, static_cast<std::size_t>(g.width) * g.height,
                     static_cast<std::uint8_t*>(grey_->GetScalarPointer()));
  grey_->Modified();
}

void SliceViewWidget::updateOverlays() {
  const SlicePlane& plane = coord_->plane();
  const auto volume = coord_->volume();
  const double tol = volume ? 0.5 * voxel_step(volume->grid, plane.normal()) : 0.25;
  std::vector<Polyline> on, selected;
  std::vector<Eigen::Vector3d> crossings;
  std::vector<Rgb> crossing_colors;
  for (const Contour& c : model_->session().contours) {
    if (!model_->isVisible(c.id)) continue;
    const Rgb color = contour_color(c.id);
    if (lies_on_plane(c, plane, tol)) {
      Polyline l;
      l.closed = c.closed;
      l.color = color;
      for (const auto& p : c.points) l.points.push_back(lift(plane.to_plane(p)));
      if (model_->isSelected(c.id)) selected.push_back(l);
      on.push_back(std::move(l));
    } else {
      for (const auto& x : plane_crossings(c, plane)) {
        crossings.push_back(lift(x));
        crossing_colors.push_back(color);
      }
    }
  }
  set_polylines(contours_pd_, on);
  set_polylines(selected_pd_, selected);
  set_points(crossings_pd_, crossings, crossing_colors);

  // The stroke in progress and the rubber band to the pointer.
  Polyline stroke;
  for (const auto& p : drawing_.points()) stroke.points.push_back(lift(p));
  std::vector<Eigen::Vector3d> pts = stroke.points;
  set_polylines(stroke_pd_, {stroke});
  set_points(stroke_pts_pd_, drawing_.points().size() < 200 ? pts : std::vector<Eigen::Vector3d>{}, {});
  Polyline rubber;
  if (!drawing_.points().empty() && drawing_.hover_point() && !drawing_.pressed())
    rubber.points = {lift(drawing_.points().back()), lift(*drawing_.hover_point())};
  set_polylines(rubber_pd_, {rubber});

  // Crosshair at the plane's origin (the pivot of tilts), 10 px each way.
  const double r = 10 * view_.mm_per_px, gap = 3 * view_.mm_per_px;
  Polyline h1, h2, v1, v2;
  h1.points = {lift({-r, 0}), lift({-gap, 0})};
  h2.points = {lift({gap, 0}), lift({r, 0})};
  v1.points = {lift({0, -r}), lift({0, -gap})};
  v2.points = {lift({0, gap}), lift({0, r})};
  set_polylines(cross_pd_, volume ? std::vector<Polyline>{h1, h2, v1, v2} : std::vector<Polyline>{});
}

void SliceViewWidget::updateCamera() {
  vtkCamera* cam = renderer_->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(view_.center.x(), view_.center.y(), 0);
  cam->SetPosition(view_.center.x(), view_.center.y(), 500);
  cam->SetViewUp(0, 1, 0);
  cam->SetParallelScale(0.5 * view_.height * view_.mm_per_px);
  cam->SetClippingRange(1, 1000);
}

void SliceViewWidget::updateLabels() {
  const SlicePlane& plane = coord_->plane();
  const bool have = coord_->volume() != nullptr;
  const Eigen::Vector3d dirs[4] = {plane.e1(), -plane.e1(), plane.e2(), -plane.e2()};
  const double w = view_.width, h = view_.height;
  const double pos[4][2] = {{w - 14, h / 2}, {14, h / 2}, {w / 2, h - 14}, {w / 2, 14}};
  for (int i = 0; i < 4; ++i) {
    edge_labels_[i]->SetInput(have ? orientation_label(dirs[i]).c_str() : "");
    edge_labels_[i]->SetDisplayPosition(static_cast<int>(pos[i][0]), static_cast<int>(pos[i][1]));
  }
  const WindowLevel& wl = coord_->windowLevel();
  char buf[128];
  if (shown_speckle_ == SpeckleFilter::off)
    std::snprintf(buf, sizeof buf, "W %.4g  L %.4g", wl.window, wl.level);
  else
    std::snprintf(buf, sizeof buf, "W %.4g  L %.4g\nspeckle: %s%s", wl.window, wl.level, speckle_filter_name(shown_speckle_),
                  shown_quality_ == SpeckleQuality::cheap ? " (moving: cheap)" : "");
  corner_->SetText(0, have ? buf : "");
  std::snprintf(buf, sizeof buf, "%.3g mm/px", view_.mm_per_px);
  corner_->SetText(1, have ? buf : "");
  const std::string desc = have ? describe_plane(&coord_->volume()->grid, plane.plane()) : std::string("no image");
  corner_->SetText(2, desc.c_str());
  corner_->SetText(3, tool_name(coord_->tool()));
}

}  // namespace trusmesh::studio
