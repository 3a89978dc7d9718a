// app/studio/assist/snapping.cpp — snapping a finished stroke in Draw mode (see snapping.h).
#include "app/studio/assist/snapping.h"

#include "app/studio/assist/detector_slice.h"
#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"

#include <QSettings>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace trusmesh::studio {

namespace {
const char* kSettingsKey = "draw/snapping";
}  // namespace

SnapController::SnapController(SliceCoordinator* coordinator, SessionModel* model, SliceViewWidget* slice, QObject* parent)
    : QObject(parent), coord_(coordinator), model_(model) {
  enabled_ = QSettings().value(kSettingsKey, false).toBool();
  slice->setContourMaker([this](const Stroke& s, const SlicePlane& p) { return contourFor(s, p); });
}

void SnapController::setEnabled(bool on) {
  if (on == enabled_) return;
  enabled_ = on;
  QSettings().setValue(kSettingsKey, on);
  emit enabledChanged(on);
  emit message(on ? tr("Snapping on (G): strokes move onto the boundary within ±%1 mm where it is clear")
                        .arg(options_.band_mm)
                  : tr("Snapping off (G): strokes stay as drawn"));
}

Contour SnapController::contourFor(const Stroke& stroke, const SlicePlane& plane) {
  Contour drawn = stroke_to_contour(stroke, plane, 0);
  last_ = SnapReport{};
  last_.points = static_cast<int>(drawn.points.size());
  summary_.clear();
  const std::shared_ptr<const Volume> volume = coord_->volume();
  if (!enabled_ || !volume || stroke.points.size() < (stroke.closed ? 3u : 2u)) return drawn;
  const auto t0 = std::chrono::steady_clock::now();
  SnapResult r;
  try {
    const std::optional<BeamModel> beam = session_beam(model_->session());
    last_.used_beam = beam.has_value();
    const SliceImage image = detector_slice(*volume, plane, snap_grid(stroke.points, options_));
    r = snap_stroke(image, stroke.points, stroke.closed, options_, beam ? &*beam : nullptr);
  } catch (const std::exception& e) {
    last_.error = e.what();
  }
  last_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!last_.error.empty()) {
    summary_ = (tr("Snapping failed (%1); the stroke is kept as drawn").arg(QString::fromStdString(last_.error)));
    return drawn;
  }
  last_.detected = r.detected;
  last_.moved_fraction = r.moved_fraction;
  if (!r.detected || r.moved_fraction <= 0 || r.world.size() < 2) {
    summary_ = (r.detected ? tr("Snapping: no clear boundary within ±%1 mm of the stroke; kept as drawn").arg(options_.band_mm)
                            : tr("Snapping: the stroke is too short to snap; kept as drawn"));
    return drawn;
  }
  Contour c = drawn;
  c.points = r.world;
  c.source = ContourSource::Snapped;
  c.confidence.clear();
  c.confidence.reserve(r.confidence.size());
  for (double x : r.confidence) c.confidence.push_back(std::clamp(std::isfinite(x) ? x : 0.0, 0.0, 1.0));
  if (c.confidence.size() != c.points.size()) c.confidence.clear();
  double shift = 0;
  int moved = 0;
  for (std::size_t i = 0; i < r.plane.size() && i < r.drawn.size(); ++i)
    if (i < r.moved.size() && r.moved[i]) {
      shift += (r.plane[i] - r.drawn[i]).norm();
      ++moved;
    }
  last_.snapped = true;
  last_.points = static_cast<int>(c.points.size());
  last_.mean_shift_mm = moved > 0 ? shift / moved : 0;
  summary_ = (tr("Snapped: %1 % of the stroke moved onto the boundary (by %2 mm on average), the rest kept as drawn; "
                  "Ctrl+Z undoes")
                   .arg(100.0 * r.moved_fraction, 0, 'f', 0)
                   .arg(last_.mean_shift_mm, 0, 'f', 2));
  return c;
}

}  // namespace trusmesh::studio
