// app/studio/views/volume_view_widget.cpp — the 3D view (see volume_view_widget.h):
// its actors, the throttled rendering and the camera's framing.
#include "app/studio/views/volume_view_widget.h"

#include "app/studio/views/colors.h"
#include "app/studio/views/vtk_helpers.h"
#include "core/session/contour_list.h"

#include <QEvent>
#include <QTimer>

#include <vtkActor.h>
#include <vtkAnnotatedCubeActor.h>
#include <vtkAxesActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkImageProperty.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkOrientationMarkerWidget.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace trusmesh::studio {

namespace {

void setup_lines(vtkActor* actor, vtkPolyData* pd, double width, bool scalars, const Rgb& color, double opacity = 1.0) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd);
  mapper->SetScalarVisibility(scalars);
  mapper->SetColorModeToDirectScalars();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->SetColor(color[0], color[1], color[2]);
  actor->GetProperty()->SetOpacity(opacity);
  actor->GetProperty()->SetLighting(false);
}

}  // namespace

VolumeViewWidget::VolumeViewWidget(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent)
    : QVTKOpenGLNativeWidget(parent), coord_(coordinator), model_(model), timer_(new QTimer(this)) {
  setMinimumSize(200, 200);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  setRenderWindow(window);
  renderWindow()->AddRenderer(renderer_);
  renderer_->SetBackground(0.09, 0.10, 0.13);
  renderer_->SetBackground2(0.22, 0.24, 0.30);
  renderer_->GradientBackgroundOn();

  setup_lines(outline_actor_, outline_pd_, 1.5, false, {0.75, 0.75, 0.8});
  setup_lines(slice_edge_actor_, slice_edge_pd_, 2, false, {0.3, 1.0, 0.3});
  setup_lines(contours_actor_, contours_pd_, 2, true, {1, 1, 1});  // opaque: full colour in front of the slice, hidden behind it
  setup_lines(current_actor_, current_pd_, 5, true, {1, 1, 1});
  for (vtkActor* a : {outline_actor_.Get(), slice_edge_actor_.Get(), contours_actor_.Get(), current_actor_.Get()})
    renderer_->AddActor(a);
  // The same contours faintly on a layer above the scene (no depth test
  // against it): the parts behind the slice or a surface still show, so the
  // user sees every contour from any side.
  {
    renderWindow()->SetNumberOfLayers(std::max(2, renderWindow()->GetNumberOfLayers()));
    ghosts_->SetLayer(1);
    ghosts_->SetActiveCamera(renderer_->GetActiveCamera());
    ghosts_->InteractiveOff();
    for (auto [pd, width] : {std::pair{contours_pd_.Get(), 2.0}, std::pair{current_pd_.Get(), 4.0}}) {
      vtkNew<vtkActor> ghost;
      setup_lines(ghost, pd, width, true, {1, 1, 1}, 0.3);
      ghost->PickableOff();
      ghosts_->AddActor(ghost);
    }
    renderWindow()->AddRenderer(ghosts_);
  }

  rgba_->SetExtent(0, 0, 0, 0, 0, 0);
  rgba_->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  slice_actor_->GetMapper()->SetInputData(rgba_);
  slice_actor_->SetUserMatrix(slice_matrix_);
  slice_actor_->InterpolateOn();
  slice_actor_->GetProperty()->SetColorWindow(255);
  slice_actor_->GetProperty()->SetColorLevel(127.5);
  renderer_->AddViewProp(slice_actor_);

  // Free rotation with the mouse (left: rotate, middle: pan, right / wheel:
  // zoom), whatever VTK's default interactor style is.
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  renderWindow()->GetInteractor()->SetInteractorStyle(style);

  // Orientation marker: a cube labelled with the patient directions (LPS:
  // +x left, +y posterior, +z superior), as in 3D Slicer.
  vtkNew<vtkAnnotatedCubeActor> cube;
  cube->SetXPlusFaceText("L");
  cube->SetXMinusFaceText("R");
  cube->SetYPlusFaceText("P");
  cube->SetYMinusFaceText("A");
  cube->SetZPlusFaceText("S");
  cube->SetZMinusFaceText("I");
  cube->SetFaceTextScale(0.55);
  cube->GetCubeProperty()->SetColor(0.55, 0.58, 0.66);
  cube->GetTextEdgesProperty()->SetColor(0.2, 0.2, 0.2);
  cube->GetXPlusFaceProperty()->SetColor(1.0, 0.45, 0.45);
  cube->GetXMinusFaceProperty()->SetColor(1.0, 0.45, 0.45);
  cube->GetYPlusFaceProperty()->SetColor(0.45, 1.0, 0.45);
  cube->GetYMinusFaceProperty()->SetColor(0.45, 1.0, 0.45);
  cube->GetZPlusFaceProperty()->SetColor(0.5, 0.65, 1.0);
  cube->GetZMinusFaceProperty()->SetColor(0.5, 0.65, 1.0);
  marker_->SetOrientationMarker(cube);
  marker_->SetInteractor(renderWindow()->GetInteractor());
  marker_->SetEnabled(1);
  marker_->InteractiveOff();
  // Keep the marker a square of 130 px (at most a third of the view) at the
  // bottom left, whatever the view's size: adjusted before every render.
  vtkNew<vtkCallbackCommand> square;
  square->SetClientData(this);
  square->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
    auto* view = static_cast<VolumeViewWidget*>(self);
    const int* size = static_cast<vtkRenderWindow*>(caller)->GetSize();
    if (size[0] <= 0 || size[1] <= 0) return;
    const double side = std::min({130.0, size[0] / 3.0, size[1] / 3.0});
    view->marker_->SetViewport(0.0, 0.0, side / size[0], side / size[1]);
  });
  renderWindow()->AddObserver(vtkCommand::StartEvent, square);

  timer_->setSingleShot(true);
  connect(timer_, &QTimer::timeout, this, [this] { renderNow(); });
  connect(coord_, &SliceCoordinator::volumeChanged, this, [this] {
    reslicer_.set_volume(coord_->volume());
    camera_pending_ = true;
    auto_frame_ = AutoFrame::Contours;  // frame the content once it is there
    request(kVolume | kSlice | kColor | kContours);
  });
  connect(model_, &SessionModel::sessionReplaced, this, [this] {
    // A new session: its content is framed when it appears, whatever the
    // user did to the camera before.
    auto_frame_ = AutoFrame::Contours;
    surface_box_.reset();
    surface_final_ = false;
    placed_ = pose();
    request(kContours);
  });
  connect(coord_, &SliceCoordinator::planeChanged, this, [this] { request(kSlice | kColor | kContours); });
  connect(coord_, &SliceCoordinator::windowLevelChanged, this, [this] { request(kColor); });
  connect(coord_, &SliceCoordinator::interactionChanged, this, [this](bool on) {
    if (!on && dirty_) {  // the drag ended: show its final state now
      timer_->stop();
      scheduled_ = false;
      request(0);
    }
  });
  connect(model_, &SessionModel::contoursChanged, this, [this] { request(kContours); });
  connect(model_, &SessionModel::selectionChanged, this, [this] { request(kContours); });
}

VolumeViewWidget::~VolumeViewWidget() {
  renderWindow()->RemoveObservers(vtkCommand::StartEvent);  // the marker's resize callback points at this
  marker_->SetEnabled(0);
}

bool VolumeViewWidget::event(QEvent* e) {
  switch (e->type()) {
    // Keys belong to the studio's actions, not to VTK's interactor style.
    case QEvent::KeyPress:
    case QEvent::KeyRelease:
    case QEvent::ShortcutOverride: return QOpenGLWidget::event(e);
    default: return QVTKOpenGLNativeWidget::event(e);
  }
}

void VolumeViewWidget::request(unsigned what) {
  dirty_ |= what;
  if (scheduled_) return;
  scheduled_ = true;
  int delay = 0;
  if (coord_->interacting() && since_render_.isValid()) {
    const qint64 elapsed = since_render_.elapsed();
    if (elapsed < throttle_ms) {
      delay = static_cast<int>(throttle_ms - elapsed);
      ++throttled_;
    }
  }
  timer_->start(std::max(delay, holdLeft()));
}

void VolumeViewWidget::holdRendering(int ms) {
  hold_.start();
  hold_ms_ = ms;
  if (timer_->isActive()) timer_->start(std::max(timer_->remainingTime(), ms));
}

int VolumeViewWidget::holdLeft() const {
  return hold_ms_ > 0 && hold_.isValid() ? std::max(0, static_cast<int>(hold_ms_ - hold_.elapsed())) : 0;
}

void VolumeViewWidget::resetCamera() {
  // R with content on show: the user wants the whole volume, from now on.
  // While a new volume waits for its first framing (camera_pending_ from
  // volumeChanged: a load calls this too) the content is still framed.
  if (!camera_pending_ && !contentBounds().isEmpty()) auto_frame_ = AutoFrame::Off;
  camera_pending_ = true;
  request(0);
}

void VolumeViewWidget::setSurfaceBounds(const std::optional<Eigen::AlignedBox3d>& bounds, bool final) {
  surface_box_ = bounds && !bounds->isEmpty() ? bounds : std::nullopt;
  surface_final_ = surface_box_ && final;
  request(0);
}

Eigen::AlignedBox3d VolumeViewWidget::contentBounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const Contour& c : model_->session().contours)
    if (model_->isVisible(c.id))
      for (const Eigen::Vector3d& p : c.points)
        if (p.allFinite()) box.extend(p);
  if (surface_box_) box.extend(*surface_box_);
  return box;
}

VolumeViewWidget::Pose VolumeViewWidget::pose() const {
  vtkCamera* cam = renderer_->GetActiveCamera();
  Pose p{};
  cam->GetPosition(&p[0]);
  cam->GetFocalPoint(&p[3]);
  cam->GetViewUp(&p[6]);
  p[9] = cam->GetViewAngle();
  p[10] = cam->GetParallelScale();
  return p;
}

void VolumeViewWidget::frameBox(const Eigen::AlignedBox3d& box) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  Eigen::Vector3d pos, focal, up;
  cam->GetPosition(pos.data());
  cam->GetFocalPoint(focal.data());
  cam->GetViewUp(up.data());
  Eigen::Vector3d dir = focal - pos;  // the direction of view, kept
  if (!(dir.norm() > 1e-9)) return;
  dir.normalize();
  up -= up.dot(dir) * dir;
  if (!(up.norm() > 1e-9)) return;
  up.normalize();
  const Eigen::Vector3d right = dir.cross(up);
  // The viewport's aspect (width / height) in device pixels.
  const int* size = renderWindow()->GetSize();
  double vp[4];
  renderer_->GetViewport(vp);
  const double w = size[0] * (vp[2] - vp[0]), h = size[1] * (vp[3] - vp[1]);
  const double aspect = w > 0 && h > 0 ? w / h : 1.0;
  const double tan_v = std::tan(0.5 * cam->GetViewAngle() * 3.14159265358979323846 / 180.0), tan_h = tan_v * aspect;
  // The nearest camera distance along the view at which every corner of the
  // box lies within the frustum, shrunk by the margin.
  const Eigen::Vector3d c = box.center();
  double d = 0, scale = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d q = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - c;
    const double x = std::abs(q.dot(right)), y = std::abs(q.dot(up)), towards = -q.dot(dir);
    d = std::max({d, towards + kFrameMargin * y / tan_v, towards + kFrameMargin * x / tan_h});
    scale = std::max({scale, kFrameMargin * y, kFrameMargin * x / aspect});
  }
  d = std::max(d, 1.0);
  cam->SetFocalPoint(c.x(), c.y(), c.z());
  const Eigen::Vector3d p = c - d * dir;
  cam->SetPosition(p.x(), p.y(), p.z());
  cam->SetViewUp(up.x(), up.y(), up.z());
  if (cam->GetParallelProjection()) cam->SetParallelScale(std::max(scale, 1.0));
  ++content_framings_;
}

void VolumeViewWidget::renderNow() {
  timer_->stop();
  scheduled_ = false;
  hold_ms_ = 0;
  ++render_count_;
  const auto t0 = std::chrono::steady_clock::now();
  const bool timed = dirty_ & (kSlice | kColor);
  if (dirty_ & kVolume) updateVolume();
  if (dirty_ & kSlice) updateSlice();
  if (dirty_ & (kSlice | kColor)) updateColor();
  if (timed) last_update_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (dirty_ & kContours) updateContours();
  dirty_ = 0;
  if (camera_pending_ && coord_->volume()) {
    camera_pending_ = false;
    const auto& grid = coord_->volume()->grid;
    const Eigen::Vector3d c = grid_center(grid);
    double radius = 0;
    for (const auto& p : grid_corners(grid)) radius = std::max(radius, (p - c).norm());
    vtkCamera* cam = renderer_->GetActiveCamera();
    cam->SetFocalPoint(c.x(), c.y(), c.z());
    cam->SetPosition(c.x() + 0.35 * radius * 3.2, c.y() - radius * 3.2, c.z() + 0.3 * radius * 3.2);  // anterior, a little left and above
    cam->SetViewUp(0, 0, 1);
    renderer_->ResetCamera();
    placed_ = pose();
  } else if (auto_frame_ != AutoFrame::Off && placed_ && pose() != *placed_) {
    auto_frame_ = AutoFrame::Off;  // the user moved the camera: leave it
  }
  // Once: the content when it first appears, then with the first final surface.
  if (auto_frame_ != AutoFrame::Off && coord_->volume()) {
    const bool surface = surface_box_ && surface_final_;
    if (auto_frame_ == AutoFrame::Contours || surface) {
      const Eigen::AlignedBox3d box = contentBounds();
      if (!box.isEmpty()) {
        frameBox(box);
        placed_ = pose();
        auto_frame_ = surface ? AutoFrame::Off : AutoFrame::Surface;
      }
    }
  }
  renderer_->ResetCameraClippingRange();
  renderWindow()->Render();
  since_render_.start();
}

void VolumeViewWidget::updateVolume() {
  std::vector<Polyline> edges;
  if (const auto& v = coord_->volume()) {
    const auto c = grid_corners(v->grid);
    for (int a = 0; a < 8; ++a)
      for (int bit = 1; bit < 8; bit <<= 1)
        if (!(a & bit)) edges.push_back(Polyline{{c[a], c[a | bit]}, false, {0.75, 0.75, 0.8}});
  }
  set_polylines(outline_pd_, edges);
}

void VolumeViewWidget::updateSlice() {
  const auto& v = coord_->volume();
  const SlicePlane& plane = coord_->plane();
  const auto poly = v ? plane_box_intersection(v->grid, plane) : std::vector<Eigen::Vector2d>{};
  if (poly.empty()) {
    slice_actor_->SetVisibility(false);
    set_polylines(slice_edge_pd_, {});
    return;
  }
  Eigen::Vector2d lo = poly.front(), hi = poly.front();
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = (hi - lo).maxCoeff();
  grid_.spacing = std::max(size / 256.0, 1e-6);
  grid_.origin = lo;
  grid_.width = static_cast<int>(std::ceil((hi.x() - lo.x()) / grid_.spacing)) + 1;
  grid_.height = static_cast<int>(std::ceil((hi.y() - lo.y()) / grid_.spacing)) + 1;
  reslicer_.reslice(plane, grid_);
  set_matrix(slice_matrix_, plane.plane_to_world());
  slice_actor_->SetVisibility(true);
  Polyline edge;
  edge.closed = true;
  for (const auto& p : poly) edge.points.push_back(plane.to_world(p));
  set_polylines(slice_edge_pd_, {edge});
}

void VolumeViewWidget::updateColor() {
  const float* v = reslicer_.values();
  if (!v || !slice_actor_->GetVisibility()) return;
  int ext[6];
  rgba_->GetExtent(ext);
  if (ext[1] != grid_.width - 1 || ext[3] != grid_.height - 1) {
    rgba_->SetExtent(0, grid_.width - 1, 0, grid_.height - 1, 0, 0);
    rgba_->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  }
  rgba_->SetOrigin(grid_.origin.x(), grid_.origin.y(), 0);
  rgba_->SetSpacing(grid_.spacing, grid_.spacing, 1);
  auto* out = static_cast<unsigned char*>(rgba_->GetScalarPointer());
  const WindowLevel& wl = coord_->windowLevel();
  const std::size_t n = static_cast<std::size_t>(grid_.width) * grid_.height;
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside = v[i] == v[i];
    const unsigned char g = wl.grey(v[i]);
    out[4 * i] = out[4 * i + 1] = out[4 * i + 2] = g;
    out[4 * i + 3] = inside ? 255 : 0;
  }
  rgba_->Modified();
}

void VolumeViewWidget::updateContours() {
  const SlicePlane& plane = coord_->plane();
  const auto& v = coord_->volume();
  const double tol = v ? 0.5 * voxel_step(v->grid, plane.normal()) : 0.25;
  std::vector<Polyline> others, current;
  for (const Contour& c : model_->session().contours) {
    if (!model_->isVisible(c.id)) continue;
    Polyline l{c.points, c.closed, contour_color(c.id)};
    if (model_->isSelected(c.id) || lies_on_plane(c, plane, tol))
      current.push_back(std::move(l));
    else
      others.push_back(std::move(l));
  }
  set_polylines(contours_pd_, others);
  set_polylines(current_pd_, current);
}

}  // namespace trusmesh::studio
