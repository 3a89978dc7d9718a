#include "app/studio/fit/live_fit.h"

#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/views/volume_view_widget.h"
#include "core/session/contour_list.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSlider>
#include <QThread>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace trusmesh::studio {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool same_pair(const vspring::Conflict& a, const vspring::Conflict& b) {
  return a.contour_a == b.contour_a && a.contour_b == b.contour_b && a.downweighted == b.downweighted;
}

/// The fitted contour a conflict down-weights (by position, checked by id), or null.
const Contour* downweighted_contour(const FitOutcome& o, const vspring::Conflict& c) {
  const auto i = static_cast<size_t>(c.downweighted_index);
  if (c.downweighted_index >= 0 && i < o.contours.size() && o.contours[i].id == c.downweighted) return &o.contours[i];
  for (const Contour& k : o.contours)
    if (k.id == c.downweighted) return &k;
  return nullptr;
}

/// Points first_point..last_point of `c` (a closed contour's may wrap past
/// its end), at least two.
std::vector<Eigen::Vector3d> stretch_of(const Contour& c, int first, int last) {
  const int n = static_cast<int>(c.points.size());
  std::vector<Eigen::Vector3d> out;
  if (n < 2) return out;
  first = std::clamp(first, 0, n - 1);
  last = std::clamp(last, 0, n - 1);
  if (first > last && !c.closed) std::swap(first, last);
  if (first == last) {  // one point: it and its neighbours
    first = std::max(first - 1, 0);
    last = std::min(last + 1, n - 1);
  }
  for (int i = first;; i = (i + 1) % n) {
    out.push_back(c.points[static_cast<size_t>(i)]);
    if (i == last || static_cast<int>(out.size()) > n) break;
  }
  return out;
}
}  // namespace

LiveFit::LiveFit(SliceCoordinator* coordinator, SessionModel* model, SliceViewWidget* slice, VolumeViewWidget* volume,
                 QWidget* window)
    : QObject(window),
      coord_(coordinator),
      model_(model),
      slice_(slice),
      volume_(volume),
      worker_(new FitWorker(this)),
      panel_(new FitPanel(window)),
      surface_(std::make_unique<SurfaceView3D>(volume->renderer())),
      cut_(std::make_unique<SurfaceCut2D>(slice->renderer())),
      mark_(std::make_unique<ConflictMark>(slice->renderer(), volume->renderer(), volume->overlayRenderer())),
      unsupported_change_(std::numeric_limits<double>::quiet_NaN()),
      play_timer_(new QTimer(this)) {
  surface_->setOpacity(panel_->opacitySlider()->value() / 100.0);

  connect(model_, &SessionModel::sessionReplaced, this, [this] {
    worker_->reset();
    previous_final_.reset();
    next_.reset();
    unsupported_change_ = std::numeric_limits<double>::quiet_NaN();
    clearConflict();
  });
  connect(model_, &SessionModel::contoursChanged, this, &LiveFit::sessionChanged);
  connect(model_, &SessionModel::contoursChanged, this, &LiveFit::syncUncertainty);  // contours with their own sigma
  connect(model_, &SessionModel::fitSettingsChanged, this, [this] {
    panel_->setSettings(model_->session().fit);
    syncUncertainty();
  });
  connect(model_, &SessionModel::selectionChanged, this, [this] {
    // Selecting anything but the conflict's two contours ends its mark.
    if (conflict_ && model_->selection() != std::set<int>{conflict_->contour_a, conflict_->contour_b}) clearConflict();
  });
  connect(panel_, &FitPanel::settingsEdited, this, [this](const vspring::FitOptions& o) { model_->setFitOptions(o); });
  connect(panel_, &FitPanel::uncertaintyEdited, this, [this](std::optional<double> mm) { model_->setUncertainty(mm); });
  connect(panel_, &FitPanel::defaultsRequested, this,
          [this](const vspring::FitOptions& o) { model_->setFitSettings(o, std::nullopt); });
  connect(panel_, &FitPanel::conflictActivated, this, [this](int index) { showConflict(index); });
  connect(panel_, &FitPanel::stretchActivated, this,
          [this](int contour, int first, int last) { showStretch(contour, first, last); });
  connect(panel_, &FitPanel::nextPlaneRequested, this, [this] { goToNextPlane(); });
  connect(panel_, &FitPanel::convergenceRequested, this, [this] {
    if (playingConvergence())
      stopConvergence();
    else
      playConvergence();
  });
  connect(play_timer_, &QTimer::timeout, this, [this] {
    if (!playing_ || play_frame_ < 0) return;
    const auto& frames = playing_->convergence;
    if (++play_frame_ >= static_cast<int>(frames.size())) {
      stopConvergence();
      return;
    }
    surface_->setMesh(&frames[static_cast<size_t>(play_frame_)], {});
    volume_->renderNow();
    emit convergenceFrameShown(play_frame_, static_cast<int>(frames.size()));
  });
  connect(panel_, &FitPanel::surfaceVisibilityChanged, this, [this](bool on) {
    surface_->setVisible(on);
    volume_->scheduleRender();
  });
  connect(panel_, &FitPanel::opacityChanged, this, [this](double o) {
    surface_->setOpacity(o);
    volume_->scheduleRender();
  });
  connect(panel_, &FitPanel::supportColoringChanged, this, [this](bool on) {
    surface_->setSupportColoring(on);
    volume_->scheduleRender();
  });
  connect(panel_, &FitPanel::outlineVisibilityChanged, this, [this](bool on) {
    cut_->setVisible(on);
    slice_->scheduleRender();
  });
  connect(coord_, &SliceCoordinator::planeChanged, this, &LiveFit::updateCut);
  connect(worker_, &FitWorker::updated, this, &LiveFit::apply);
  panel_->setSettings(model_->session().fit);
  syncUncertainty();
}

void LiveFit::syncUncertainty() {
  const Session& s = model_->session();
  const int own = static_cast<int>(
      std::count_if(s.contours.begin(), s.contours.end(), [](const Contour& c) { return c.uncertainty_mm.has_value(); }));
  panel_->setUncertainty(s.uncertainty_mm, s.fit.uncertainty_mm, own);
}

LiveFit::~LiveFit() = default;

void LiveFit::sessionChanged() {
  const Session& s = model_->session();
  if (worker_->isLatestInput(s)) return;  // e.g. a contour shown or hidden: nothing to re-fit
  worker_->request(s);
  panel_->showFitting();
  // Both views would render the edit now and again with the preview a fit
  // later (each render of both ~40 ms in software GL, and a result arriving
  // during a render waits for it): hold them until the first result renders
  // both (apply() -> renderNow() ends the hold), at most kEditHoldMs, so that
  // one frame shows the new contour with its surface. A fit slower than that
  // lets the edit show first.
  hold_ms_ = kEditHoldMs;
  slice_->holdRendering(hold_ms_);
  volume_->holdRendering(hold_ms_);
}

std::shared_ptr<const FitOutcome> LiveFit::fittedOutcome() const {
  if (!worker_->isLatestInput(model_->session())) return nullptr;
  return worker_->finalResult();
}

std::optional<vspring::QuadMesh> LiveFit::fittedMesh() const {
  const auto o = fittedOutcome();
  if (!o) return std::nullopt;
  return o->fit.mesh;
}

bool LiveFit::upToDate() const {
  return worker_->isLatestInput(model_->session()) && !worker_->busy() && shown_ &&
         shown_->generation == worker_->generation() && shown_->kind != FitOutcome::Kind::Preview;
}

bool LiveFit::waitForFit(int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (!upToDate() && t.elapsed() < timeout_ms) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    if (!upToDate()) QThread::msleep(1);
  }
  return upToDate();
}

void LiveFit::apply(const std::shared_ptr<const FitOutcome>& o) {
  const auto t_apply = std::chrono::steady_clock::now();
  endReplay();  // a new result replaces a replay in progress
  delivered_ms_ = ms_since(o->requested);
  shown_ = o;
  const bool final = o->kind != FitOutcome::Kind::Preview;
  if (o->ok()) {
    surface_->setMesh(&o->fit.mesh, o->support);
    cut_->setSlicer(o->slicer);
  } else {
    surface_->setMesh(nullptr, {});
    cut_->setSlicer(nullptr);
  }
  // The 3D view frames the first final surface with the contours (once).
  std::optional<Eigen::AlignedBox3d> box;
  if (o->ok() && o->fit.mesh.V.rows() > 0) {
    const vspring::Points& V = o->fit.mesh.V;
    box = Eigen::AlignedBox3d(V.colwise().minCoeff().transpose(), V.colwise().maxCoeff().transpose());
  }
  volume_->setSurfaceBounds(box, final);
  updateCut();
  volume_->renderNow();
  slice_->renderNow();
  const double ms = ms_since(o->requested);
  apply_ms_ = ms_since(t_apply);
  (final ? final_ms_ : preview_ms_) = ms;

  if (!o->ok()) {
    clearConflict();
    panel_->setConvergence(false, false);
    if (o->contours.size() < 2)
      panel_->showNothing(tr("Draw at least 2 contours (on different planes) to fit a surface (%1 so far).").arg(o->contours.size()));
    else
      panel_->showOutcome(*o, ms);
    previous_final_.reset();
    unsupported_change_ = std::numeric_limits<double>::quiet_NaN();
    emit surfaceShown(true);
    return;
  }
  panel_->showOutcome(*o, ms);
  panel_->setConvergence(!o->convergence.empty(), false);
  if (conflict_) {  // still there (maybe with another stretch or gap)? Then it stays marked.
    const auto& cs = o->fit.report.conflicts;
    const auto it = std::find_if(cs.begin(), cs.end(), [this](const vspring::Conflict& c) { return same_pair(c, *conflict_); });
    if (it == cs.end()) {
      clearConflict();
    } else {
      markConflict(*o, *it);
      panel_->setCurrentConflict(static_cast<int>(it - cs.begin()));
    }
  }
  QString change;
  if (final) {
    unsupported_change_ = std::numeric_limits<double>::quiet_NaN();
    if (previous_final_ && previous_final_->ok()) {
      const double d = o->unsupported_mm2 - previous_final_->unsupported_mm2;
      unsupported_change_ = d;
      const long dc = static_cast<long>(o->contours.size()) - static_cast<long>(previous_final_->contours.size());
      const double before = previous_final_->unsupported_mm2;
      const QString pct = before > 0 ? QString::asprintf(" (%.0f %%)", 100.0 * std::abs(d) / before) : QString();
      const QString what = dc == 1 ? tr("The last contour") : dc == -1 ? tr("Removing a contour") : tr("The last change");
      if (d <= 0)
        change = tr("%1 reduced it by %2 mm²%3.").arg(what).arg(-d, 0, 'f', 0).arg(pct);
      else
        change = tr("%1 raised it by %2 mm²%3.").arg(what).arg(d, 0, 'f', 0).arg(pct);
    }
    previous_final_ = o;
  } else if (previous_final_ && previous_final_->ok()) {
    change = tr("(preview; the final fit follows)");
  }
  panel_->showGuidance(o->unsupported_mm2, o->stats.area_mm2, change);
  emit surfaceShown(final);
}

bool LiveFit::playConvergence(int frame_ms) {
  stopConvergence();
  if (!shown_ || !shown_->ok() || shown_->convergence.empty()) {
    emit message(tr("Convergence: no cold fit with recorded frames is shown"));
    return false;
  }
  playing_ = shown_;
  play_frame_ = 0;
  surface_->setMesh(&playing_->convergence.front(), {});  // M0: the placed template
  volume_->renderNow();
  panel_->setConvergence(true, true);
  emit convergenceFrameShown(0, static_cast<int>(playing_->convergence.size()));
  play_timer_->start(std::max(frame_ms, 1));
  emit message(tr("Convergence M0 -> Mf: %1 frames of %2 iterations")
                   .arg(playing_->convergence.size())
                   .arg(playing_->fit.report.iterations));
  return true;
}

bool LiveFit::endReplay() {
  if (!playingConvergence()) return false;
  play_timer_->stop();
  play_frame_ = -1;
  playing_.reset();
  emit convergenceFrameShown(-1, 0);
  return true;
}

void LiveFit::stopConvergence() {
  if (!endReplay()) return;
  // Back to the surface on show, with its support colours.
  if (shown_ && shown_->ok()) surface_->setMesh(&shown_->fit.mesh, shown_->support);
  volume_->renderNow();
  panel_->setConvergence(shown_ && !shown_->convergence.empty(), false);
}

void LiveFit::updateCut() {
  const SlicePlane& plane = coord_->plane();
  cut_->update(plane);
  // The mark shows on the slice where its contour does (the 2D view's tolerance).
  const auto& v = coord_->volume();
  mark_->update(plane, v ? 0.5 * voxel_step(v->grid, plane.normal()) : 0.25);
  slice_->scheduleRender();
}

void LiveFit::markConflict(const FitOutcome& o, const vspring::Conflict& c) {
  conflict_ = c;
  const Contour* k = downweighted_contour(o, c);
  mark_->setStretch(k ? stretch_of(*k, c.first_point, c.last_point) : std::vector<Eigen::Vector3d>{});
  updateCut();
  volume_->scheduleRender();
}

void LiveFit::clearConflict() {
  if (!conflict_ && mark_->empty()) return;
  conflict_.reset();
  mark_->clear();
  panel_->setCurrentConflict(-1);
  slice_->scheduleRender();
  volume_->scheduleRender();
}

bool LiveFit::showStretch(int contour, int first_point, int last_point) {
  if (!shown_ || !shown_->ok()) return false;
  // A stretch with no pair behind it (a not-reached one): shown as a
  // "conflict" of the contour with itself, so that marking and clearing
  // work the same way.
  vspring::Conflict c;
  c.contour_a = c.contour_b = c.downweighted = contour;
  c.downweighted_index = -1;
  for (size_t i = 0; i < shown_->contours.size(); ++i)
    if (shown_->contours[i].id == contour) c.downweighted_index = static_cast<int>(i);
  c.first_point = first_point;
  c.last_point = last_point;
  return showConflictValue(c, -1);
}

bool LiveFit::showConflict(int index) {
  if (!shown_ || !shown_->ok() || index < 0 || index >= static_cast<int>(shown_->fit.report.conflicts.size()))
    return false;
  return showConflictValue(shown_->fit.report.conflicts[static_cast<size_t>(index)], index);
}

bool LiveFit::showConflictValue(const vspring::Conflict& c, int index) {
  const auto o = shown_;  // kept alive through the signals below
  const Contour* k = downweighted_contour(*o, c);
  if (!k) return false;
  conflict_ = c;  // first: the selection below keeps it
  panel_->setCurrentConflict(index);
  model_->selectContours({c.contour_a, c.contour_b}, c.downweighted);
  // Selecting moves the plane to the contour's (MainWindow); when the
  // selection was already this pair, move it here.
  const int i = find_contour(model_->session(), c.downweighted);
  const Contour& on = i >= 0 ? model_->session().contours[static_cast<size_t>(i)] : *k;
  try {
    const SlicePlane target = plane_for_contour(on, coord_->plane());
    const SlicePlane& now = coord_->plane();
    if ((target.origin() - now.origin()).norm() > 1e-9 || (target.e1() - now.e1()).norm() > 1e-12 ||
        (target.e2() - now.e2()).norm() > 1e-12)
      coord_->setPlane(target);
  } catch (const std::exception& e) {
    emit message(tr("Conflict: %1").arg(QString::fromUtf8(e.what())));
  }
  markConflict(*o, c);
  // Centre the view on the stretch (the plane stays the contour's).
  const auto& st = mark_->stretch();
  if (!st.empty()) slice_->centerOn(coord_->plane().to_plane(st[st.size() / 2]));
  if (c.contour_a == c.contour_b)
    emit message(tr("Contour %1, points %2-%3 (dashed red): the surface did not reach them")
                     .arg(c.contour_a)
                     .arg(c.first_point + 1)
                     .arg(c.last_point + 1));
  else
    emit message(tr("Conflict: contours %1 and %2 pass %3 mm apart; the dashed red stretch of contour %4 counts less")
                     .arg(c.contour_a)
                     .arg(c.contour_b)
                     .arg(c.gap_mm, 0, 'f', 1)
                     .arg(c.downweighted));
  return true;
}

bool LiveFit::goToNextPlane() {
  NextPlane np;
  bool across = false;  // no surface yet: a plane across the contours drawn so far
  if (!shown_ || !shown_->ok()) {
    const std::vector<Contour>& cs = model_->session().contours;
    const std::optional<NextPlane> a = plane_across_contours(cs);
    if (!a) {
      emit message(tr("Next plane: draw a contour first; N then offers a plane across it"));
      return false;
    }
    np = *a;
    across = true;
  } else {
    try {
      np = next_plane(shown_->fit.mesh, model_->session().contours);
    } catch (const std::exception& e) {
      emit message(tr("Next plane: %1").arg(QString::fromUtf8(e.what())));
      return false;
    }
  }
  const Eigen::Vector3d n = np.plane.normal.normalized();
  Eigen::Vector3d up = np.in_plane_up - np.in_plane_up.dot(n) * n;  // in the plane (it is, up to rounding)
  if (up.norm() < 1e-9) up = n.unitOrthogonal();
  up.normalize();
  const Eigen::Vector3d e1 = up.cross(n);  // e1 x e2 = n with e2 = up
  try {
    coord_->setPlane(SlicePlane(np.plane.origin, e1, up));
  } catch (const std::exception& e) {
    emit message(tr("Next plane: %1").arg(QString::fromUtf8(e.what())));
    return false;
  }
  slice_->centerOn(Eigen::Vector2d::Zero());
  next_ = np;
  if (across) {
    emit message(tr("Next plane: no surface yet — the contours lie on one plane, and a surface needs a second, "
                    "differently placed or oriented one. This plane crosses them: draw the boundary on it"));
    return true;
  }
  emit message(tr("Next plane: through the least-supported region (%1 mm from the nearest contour)")
                   .arg(np.target_support_mm, 0, 'f', 1));
  return true;
}

}  // namespace trusmesh::studio
