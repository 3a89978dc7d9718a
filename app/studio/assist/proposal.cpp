// app/studio/assist/proposal.cpp — "Propose contours" (P): the worker job, the
// pending runs and their overlay in the 2D view (see proposal.h).
#include "app/studio/assist/proposal.h"

#include "app/studio/fit/live_fit.h"
#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/assist/detector_slice.h"
#include "core/assist/assist.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QStringList>
#include <QThread>
#include <QTimer>
#include <QtConcurrent/QtConcurrent>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace trusmesh::studio {

namespace {

constexpr double kProposalZ = 0.6;   // in front of the contours (0.5) and a conflict mark (0.55)
constexpr double kDashMm = 2.5;      // dashes and gaps along a run, plane mm
constexpr double kGapMm = 1.5;
constexpr double kPixelMm = 0.3;     // the detector's slice sampling (docs/assist.md)
constexpr double kClickPx = 8.0;      // a click this close to a run accepts it (device px)
constexpr double kLabelOffsetMm = 1.5;  // a run's length label, outside it

struct DashPoint {
  Eigen::Vector2d p;
  double c;  // confidence
};

/// The run cut into dashes by arc length (kDashMm on, kGapMm off, from its
/// first point), each dash point carrying the confidence interpolated there.
std::vector<std::vector<DashPoint>> dashes_of(const ProposedRun& run) {
  std::vector<std::vector<DashPoint>> out;
  const auto& P = run.plane;
  if (P.size() < 2) return out;
  auto conf = [&](std::size_t i) { return i < run.confidence.size() ? run.confidence[i] : 1.0; };
  double s = 0, next = kDashMm;
  bool on = true;
  std::vector<DashPoint> dash{{P[0], conf(0)}};
  for (std::size_t i = 1; i < P.size(); ++i) {
    const double len = (P[i] - P[i - 1]).norm();
    if (len <= 0) continue;
    const double end = s + len;
    while (next <= end) {
      const double t = (next - s) / len;
      const DashPoint q{P[i - 1] + t * (P[i] - P[i - 1]), (1 - t) * conf(i - 1) + t * conf(i)};
      if (on) {
        dash.push_back(q);
        out.push_back(std::move(dash));
        dash.clear();
        next += kGapMm;
      } else {
        dash = {q};
        next += kDashMm;
      }
      on = !on;
    }
    if (on) dash.push_back({P[i], conf(i)});
    s = end;
  }
  if (on && dash.size() >= 2) out.push_back(std::move(dash));
  return out;
}

/// The point half way along the run and the run's outward normal there
/// (runs go counter-clockwise: outward is to the right of travel), plane mm.
std::pair<Eigen::Vector2d, Eigen::Vector2d> midpoint(const std::vector<Eigen::Vector2d>& P) {
  double total = 0;
  for (std::size_t i = 1; i < P.size(); ++i) total += (P[i] - P[i - 1]).norm();
  double s = 0;
  for (std::size_t i = 1; i < P.size(); ++i) {
    const Eigen::Vector2d d = P[i] - P[i - 1];
    const double len = d.norm();
    if (s + len >= 0.5 * total && len > 0)
      return {P[i - 1] + (0.5 * total - s) / len * d, Eigen::Vector2d(d.y(), -d.x()) / len};
    s += len;
  }
  return {P.empty() ? Eigen::Vector2d::Zero() : P.front(), Eigen::Vector2d::UnitY()};
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

bool same_plane(const SlicePlane& a, const SlicePlane& b) {
  return (a.origin() - b.origin()).norm() < 1e-9 && (a.e1() - b.e1()).norm() < 1e-12 &&
         (a.e2() - b.e2()).norm() < 1e-12;
}

QString lengths_text(const std::vector<ProposedRun>& runs) {
  QStringList parts;
  for (const ProposedRun& r : runs) parts << QString::asprintf("%.1f", r.length_mm);
  return parts.join(", ") + " mm";
}

}  // namespace

std::array<double, 3> confidence_color(double confidence, double min_confidence) {
  const double span = 1.0 - min_confidence;
  const double t = span > 0 ? std::clamp((confidence - min_confidence) / span, 0.0, 1.0) : 1.0;
  // red (1, 0.1, 0.1) -> yellow (1, 0.9, 0.1) -> green (0.1, 0.9, 0.2)
  if (t < 0.5) return {1.0, 0.1 + 1.6 * t, 0.1};
  const double u = 2 * t - 1;
  return {1.0 - 0.9 * u, 0.9, 0.1 + 0.1 * u};
}

// ---- the overlay --------------------------------------------------------------

/// The pending runs in the 2D view: dashes coloured per point by confidence,
/// a dark outline under them (visible on bright tissue), and each run's
/// length in mm next to its middle.
class ProposalOverlay {
 public:
  explicit ProposalOverlay(vtkRenderer* renderer) : renderer_(renderer) {
    for (auto* actor : {under_.Get(), actor_.Get()}) {
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputData(pd_);
      mapper->SetScalarModeToUsePointData();
      mapper->SetColorModeToDirectScalars();
      mapper->SetScalarVisibility(actor == actor_.Get());
      actor->SetMapper(mapper);
      actor->GetProperty()->SetLighting(false);
      actor->PickableOff();
      actor->SetVisibility(false);
    }
    actor_->GetProperty()->SetLineWidth(3.0f);
    under_->GetProperty()->SetLineWidth(5.0f);
    under_->GetProperty()->SetColor(0, 0, 0);
    under_->GetProperty()->SetOpacity(0.6);
    under_->SetPosition(0, 0, -0.02);  // just behind the dashes
    renderer_->AddActor(under_);
    renderer_->AddActor(actor_);
  }
  ~ProposalOverlay() {
    setRuns({}, 0.5);
    renderer_->RemoveActor(actor_);
    renderer_->RemoveActor(under_);
  }

  void setRuns(const std::vector<ProposedRun>& runs, double min_confidence) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetNumberOfComponents(3);
    colors->SetName("confidence_rgb");
    for (const ProposedRun& run : runs)
      for (const auto& dash : dashes_of(run)) {
        lines->InsertNextCell(static_cast<vtkIdType>(dash.size()));
        for (const DashPoint& q : dash) {
          lines->InsertCellPoint(points->InsertNextPoint(q.p.x(), q.p.y(), kProposalZ));
          const auto c = confidence_color(q.c, min_confidence);
          colors->InsertNextTuple3(std::lround(255 * c[0]), std::lround(255 * c[1]), std::lround(255 * c[2]));
        }
      }
    pd_->Initialize();
    pd_->SetPoints(points);
    pd_->SetLines(lines);
    pd_->GetPointData()->SetScalars(colors);
    pd_->Modified();
    actor_->SetVisibility(!runs.empty());
    under_->SetVisibility(!runs.empty());

    for (auto& l : labels_) renderer_->RemoveActor2D(l);
    labels_.clear();
    for (const ProposedRun& run : runs) {
      auto label = vtkSmartPointer<vtkTextActor>::New();
      label->SetInput(QString::asprintf("%.1f mm", run.length_mm).toUtf8().constData());
      const auto c = confidence_color(run.mean_confidence, min_confidence);
      vtkTextProperty* tp = label->GetTextProperty();
      tp->SetFontSize(14);
      tp->BoldOn();
      tp->ShadowOn();
      tp->SetColor(c[0], c[1], c[2]);
      // Beside the run's middle, on the outside of the gland.
      const auto [mid, out] = midpoint(run.plane);
      const Eigen::Vector2d m = mid + kLabelOffsetMm * out;
      if (out.x() >= 0)
        tp->SetJustificationToLeft();
      else
        tp->SetJustificationToRight();
      if (out.y() >= 0)
        tp->SetVerticalJustificationToBottom();
      else
        tp->SetVerticalJustificationToTop();
      label->GetPositionCoordinate()->SetCoordinateSystemToWorld();  // the 2D renderer's world = plane mm
      label->GetPositionCoordinate()->SetValue(m.x(), m.y(), kProposalZ);
      label->PickableOff();
      renderer_->AddActor2D(label);
      labels_.push_back(label);
    }
  }

  vtkPolyData* polyData() const { return pd_; }

 private:
  vtkSmartPointer<vtkRenderer> renderer_;  // kept alive: the 2D view may go first when the window closes
  vtkNew<vtkPolyData> pd_;
  vtkNew<vtkActor> actor_, under_;
  std::vector<vtkSmartPointer<vtkTextActor>> labels_;
};

// ---- the controller -----------------------------------------------------------

ProposalController::ProposalController(SliceCoordinator* coordinator, SessionModel* model, LiveFit* live_fit,
                                       SliceViewWidget* slice, QObject* parent)
    : QObject(parent), coord_(coordinator), model_(model), live_fit_(live_fit), slice_(slice),
      options_(assist_detector_options()) {  // as `trusmesh assist`: no inward bias (docs/assist.md)
  overlay_ = new ProposalOverlay(slice_->renderer());
  watcher_ = new QFutureWatcher<ProposalResult>(this);
  connect(watcher_, &QFutureWatcher<ProposalResult>::finished, this, &ProposalController::finished);
  connect(coord_, &SliceCoordinator::planeChanged, this, [this] {
    const bool moved_pending = pending() && !same_plane(plane_, coord_->plane());
    const bool moved_flight = busy_ && !same_plane(in_flight_plane_, coord_->plane());
    if (!moved_pending && !moved_flight) return;
    clear(false);
    emit message(tr("Proposed contours discarded: the slice moved"));
  });
  connect(coord_, &SliceCoordinator::volumeChanged, this, [this] { clear(false); });
  connect(model_, &SessionModel::sessionReplaced, this, [this] { clear(false); });
  slice_->installEventFilter(this);
}

QString ProposalController::actionToolTip() {
  return tr("Propose contours (P): find the boundary on this slice near the ellipse through 2–3 points you clicked on "
            "it (Draw mode, D; no surface needed), or else near the fitted surface's cut; Enter accepts all, a click "
            "accepts one (Navigate mode), Esc discards");
}

ProposalController::~ProposalController() {
  watcher_->waitForFinished();
  delete overlay_;
}

bool ProposalController::propose() {
  const std::shared_ptr<const Volume> volume = coord_->volume();
  if (!volume) {
    emit message(tr("Propose contours: no image is open"));
    return false;
  }
  if (busy_) {
    emit message(tr("Propose contours: already searching this slice"));
    return false;
  }
  const QString click_hint = tr("click 2–3 points on the boundary (Draw mode, D), then P");
  const SlicePlane plane = coord_->plane();
  // The prior. Points clicked on the boundary (the stroke in progress, plane
  // mm of this plane) win over a surface: the user is pointing.
  const DrawingTool& stroke = slice_->drawingTool();
  std::vector<Eigen::Vector2d> prior;
  Prior from = Prior::Surface;
  // The surface on screen (the final fit, or its preview while the final is
  // on its way): the prior without clicks, and with a beam how the boundary
  // leans out of the plane (the grazing-beam refusal, core/assist/assist.h).
  std::shared_ptr<const FitOutcome> surface = live_fit_->fittedOutcome();
  if (!surface || !surface->slicer) surface = live_fit_->shown();
  if (surface && !surface->ok()) surface.reset();
  if (stroke.pressed() && stroke.active()) {
    emit message(tr("Propose contours: release the mouse button first, then P"));
    return false;
  }
  if (stroke.points().size() == 1) {
    emit message(tr("Propose contours: 1 point clicked — click 1–2 more on the boundary, then P"));
    return false;
  }
  if (stroke.points().size() >= 2) {
    try {
      prior = clicks_prior(stroke.points());
    } catch (const std::exception& e) {
      emit message(tr("Propose contours: no ellipse through the clicked points (%1) — %2")
                       .arg(QString::fromStdString(e.what()).remove(QStringLiteral("ellipse prior: ")))
                       .arg(click_hint));
      return false;
    }
    from = Prior::Clicks;
  } else {
    if (!surface || !surface->slicer) {
      emit message(model_->session().contours.size() < 2
                       ? tr("Propose contours: there is no fitted surface yet to search along — %1 (or draw partial "
                            "contours on at least 2 planes for a surface)")
                             .arg(click_hint)
                       : tr("Propose contours: there is no fitted surface yet to search along (the fit is running or "
                            "failed: see the Fit panel) — or %1")
                             .arg(click_hint));
      return false;
    }
    try {
      prior = surface_prior(*surface->slicer, plane);
    } catch (const std::exception&) {
      prior.clear();
    }
    if (prior.size() < 3) {
      emit message(tr("Propose contours: this slice does not cut the fitted surface — move it across the gland, or %1")
                       .arg(click_hint));
      return false;
    }
  }
  const int clicks = static_cast<int>(stroke.points().size());
  if (from == Prior::Clicks) slice_->cancelStroke();  // consumed: the clicks made the prior, they are no contour
  const std::optional<BeamModel> beam = session_beam(model_->session());  // none: propose without the beam
  clear(false);  // what was pending on this plane is replaced
  last_prior_ = from;
  last_prior_curve_ = prior;
  used_beam_ = beam.has_value();
  in_flight_plane_ = plane;
  busy_ = true;
  const quint64 gen = ++generation_;
  const BoundaryDetectorOptions options = options_;
  watcher_->setFuture(QtConcurrent::run([volume, plane, prior, beam, options, gen, surface] {
    ProposalResult r;
    r.generation = gen;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const SliceGrid grid = grid_around(prior, options.band_mm + options.window_mm + 1.0, kPixelMm);
      const SliceImage image = detector_slice(*volume, plane, grid);
      r.runs = detect_boundary(image, prior, options, beam ? &*beam : nullptr).runs;
      if (beam) {  // as the assist loop: no points where the beam grazes the boundary
        const AssistOptions loop;
        const vspring::QuadMesh* mesh = surface ? &surface->fit.mesh : nullptr;
        const vspring::Points normals = mesh ? vspring::vertex_normals(*mesh) : vspring::Points();
        std::vector<ProposedRun> kept;
        for (const ProposedRun& run : r.runs)
          for (ProposedRun& piece : accepted_pieces(run, plane, &*beam, loop.min_beam_cos, loop.trim_mm, options.min_run_mm,
                                                    mesh, mesh ? &normals : nullptr))
            kept.push_back(std::move(piece));
        std::stable_sort(kept.begin(), kept.end(),
                         [](const ProposedRun& a, const ProposedRun& b) { return a.length_mm > b.length_mm; });
        r.runs = std::move(kept);
      }
    } catch (const std::exception& e) {
      r.error = e.what();
      r.runs.clear();
    }
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }));
  emit message(from == Prior::Clicks
                   ? tr("Proposing contours about the ellipse through the %n clicked point(s) ...", "", clicks)
                   : tr("Proposing contours about the fitted surface's cut on this slice ..."));
  return true;
}

void ProposalController::finished() {
  const ProposalResult r = watcher_->result();
  if (r.generation != generation_ || !busy_) return;  // discarded meanwhile
  busy_ = false;
  last_ms_ = r.ms;
  if (!r.error.empty()) {
    emit message(tr("Propose contours failed: %1").arg(QString::fromStdString(r.error)));
    emit proposalsChanged();
    return;
  }
  plane_ = in_flight_plane_;
  runs_ = r.runs;
  if (runs_.empty()) {
    emit message(last_prior_ == Prior::Clicks
                     ? tr("No confident boundary within %1 mm of the ellipse through the clicks (runs of >= %2 mm at "
                          "confidence >= %3): click 2–3 points on a clearly visible stretch of the boundary, then P")
                           .arg(options_.band_mm)
                           .arg(options_.min_run_mm)
                           .arg(options_.min_confidence)
                     : tr("No confident boundary on this slice (runs of >= %1 mm at confidence >= %2)")
                           .arg(options_.min_run_mm)
                           .arg(options_.min_confidence));
    emit proposalsChanged();
    return;
  }
  showPending();
  emit proposalsChanged();
}

void ProposalController::showPending() {
  overlay_->setRuns(runs_, options_.min_confidence);
  slice_->scheduleRender();
  if (runs_.empty()) return;
  double total = 0;
  for (const ProposedRun& r : runs_) total += r.length_mm;
  emit message(tr("%n run(s) proposed (%1; %2 mm in all): Enter accepts all, a click accepts one, Esc discards", "",
                  static_cast<int>(runs_.size()))
                   .arg(lengths_text(runs_))
                   .arg(total, 0, 'f', 1));
}

void ProposalController::clear(bool keep_in_flight) {
  const bool had = !runs_.empty() || (!keep_in_flight && busy_);
  runs_.clear();
  if (!keep_in_flight) {
    ++generation_;  // a result in flight is dropped when it arrives
    busy_ = false;
  }
  overlay_->setRuns({}, options_.min_confidence);
  if (had) {
    slice_->scheduleRender();
    emit proposalsChanged();
  }
}

Contour ProposalController::toContour(const ProposedRun& run) const {
  Contour c;
  c.id = 0;  // the model assigns the next free id
  c.closed = false;
  c.plane = plane_.plane();
  c.points = run.world;
  c.confidence.reserve(run.confidence.size());
  for (double x : run.confidence) c.confidence.push_back(std::clamp(x, 0.0, 1.0));
  c.source = ContourSource::Proposed;
  c.uncertainty_mm = kProposedUncertaintyMm;
  return c;
}

std::vector<int> ProposalController::acceptAll() {
  if (runs_.empty()) return {};
  std::vector<Contour> contours;
  double total = 0;
  for (const ProposedRun& r : runs_)
    if (r.world.size() >= 2) {
      contours.push_back(toContour(r));
      total += r.length_mm;
    }
  clear(true);
  const std::vector<int> ids = model_->addContours(std::move(contours));
  emit message(tr("Accepted %n proposed contour(s), %1 mm (Ctrl+Z undoes)", "", static_cast<int>(ids.size()))
                   .arg(total, 0, 'f', 1));
  return ids;
}

int ProposalController::acceptRun(int index) {
  if (index < 0 || index >= static_cast<int>(runs_.size())) return 0;
  const ProposedRun run = runs_[static_cast<std::size_t>(index)];
  runs_.erase(runs_.begin() + index);
  if (run.world.size() < 2) return 0;
  const std::vector<int> ids = model_->addContours({toContour(run)});
  if (runs_.empty()) {
    clear(true);
  } else {
    overlay_->setRuns(runs_, options_.min_confidence);
    slice_->scheduleRender();
    emit proposalsChanged();
  }
  emit message(tr("Accepted the proposed run of %1 mm as contour %2 (%n still proposed)", "",
                  static_cast<int>(runs_.size()))
                   .arg(run.length_mm, 0, 'f', 1)
                   .arg(ids.empty() ? 0 : ids.front()));
  return ids.empty() ? 0 : ids.front();
}

bool ProposalController::discard() {
  if (runs_.empty() && !busy_) return false;
  clear(false);
  emit message(tr("Proposed contours discarded"));
  return true;
}

int ProposalController::runAt(const Eigen::Vector2d& uv, double tol_mm) const {
  int best = -1;
  double best_d = tol_mm;
  for (std::size_t k = 0; k < runs_.size(); ++k) {
    const auto& P = runs_[k].plane;
    for (std::size_t i = 1; i < P.size(); ++i) {
      const double d = segment_distance(uv, P[i - 1], P[i]);
      if (d <= best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
  }
  return best;
}

bool ProposalController::waitForProposal(int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (busy_ && t.elapsed() < timeout_ms) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    if (busy_) QThread::msleep(1);
  }
  return !busy_;
}

bool ProposalController::eventFilter(QObject* watched, QEvent* event) {
  // In Navigate mode a left click on a pending run accepts that run (and
  // the press does not start a tilt); everything else goes to the view.
  if (watched == slice_ && event->type() == QEvent::MouseButtonPress && pending() &&
      coord_->tool() == StudioTool::Navigate) {
    auto* e = static_cast<QMouseEvent*>(event);
    if (e->button() == Qt::LeftButton && e->modifiers() == Qt::NoModifier) {
      const SliceView& v = slice_->view();
      const Eigen::Vector2d uv = v.screen_to_plane(slice_->toScreen(e->localPos()));
      const int k = runAt(uv, kClickPx * v.mm_per_px);
      if (k >= 0) {
        acceptRun(k);
        return true;
      }
    }
  }
  return QObject::eventFilter(watched, event);
}

}  // namespace trusmesh::studio
