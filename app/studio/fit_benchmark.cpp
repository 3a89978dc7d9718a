#include "app/studio/fit_benchmark.h"

#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"

#include <QApplication>
#include <QElapsedTimer>

#include <algorithm>
#include <sstream>

namespace trusmesh::studio {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double maximum(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

FitBenchmarkResult run_fit_benchmark(MainWindow& w, int trials) {
  FitBenchmarkResult r;
  r.trials = trials;
  LiveFit* live = w.liveFit();
  SessionModel* model = w.sessionModel();
  if (!live->waitForFit(120000)) {
    r.error = "the first fit did not finish";
    return r;
  }
  const Session& s = model->session();
  r.contours = static_cast<int>(s.contours.size());
  for (const Contour& c : s.contours) r.points += static_cast<long>(c.points.size());
  r.resolution = s.fit.resolution;
  r.levels = s.fit.levels;
  if (r.contours < 3) {
    r.error = "the session needs at least 3 contours";
    return r;
  }
  if (auto m = live->fittedMesh()) r.quads = m->F.rows();

  // What the fits shown during one trial were.
  bool counting = false;
  double warm_ms = -1, cold_ms = -1;
  auto conn = QObject::connect(live, &LiveFit::surfaceShown, live, [&](bool final) {
    if (!counting || !live->shown() || !live->shown()->ok()) return;
    (final ? cold_ms : warm_ms) = live->shown()->fit.report.fit_ms;
    (final ? r.cold_worker_ms : r.warm_worker_ms).push_back(live->shown()->worker_ms);
    r.apply_ms.push_back(live->lastApplyMs());
    (final ? r.final_delivered_ms : r.preview_delivered_ms).push_back(live->lastDeliveredMs());
  });
  for (int k = 0; k < trials; ++k) {
    const std::size_t i = static_cast<std::size_t>(k) % model->session().contours.size();
    const Contour c = model->session().contours[i];
    model->removeContour(c.id);
    if (!live->waitForFit(60000)) {
      r.error = "a fit did not finish";
      break;
    }
    for (int e = 0; e < 3; ++e) QApplication::processEvents();
    counting = true;
    warm_ms = cold_ms = -1;
    QElapsedTimer edit;
    edit.start();
    model->addContour(c);  // what the end of a stroke does (SliceViewWidget::commit)
    r.edit_ms.push_back(edit.nsecsElapsed() * 1e-6);
    const bool done = live->waitForFit(60000);
    counting = false;
    if (!done) {
      r.error = "a fit did not finish";
      break;
    }
    if (warm_ms >= 0) {
      r.preview_ms.push_back(live->lastPreviewMs());
      r.warm_fit_ms.push_back(warm_ms);
    }
    r.final_ms.push_back(live->lastFinalMs());
    if (cold_ms >= 0) r.cold_fit_ms.push_back(cold_ms);
  }
  QObject::disconnect(conn);
  return r;
}

std::string format_fit_benchmark(const FitBenchmarkResult& r) {
  std::ostringstream o;
  if (!r.error.empty()) {
    o << "error: " << r.error << "\n";
    return o.str();
  }
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "session: " << r.contours << " contours (" << r.points << " points), resolution " << r.resolution << ", levels "
    << r.levels << ", " << r.quads << " quads\n"
    << "trials: " << r.trials << " (delete a contour, wait, add it back as a stroke end does)\n"
    << "preview_ms: median " << median(r.preview_ms) << " max " << maximum(r.preview_ms) << " (n " << r.preview_ms.size()
    << ")  stroke end -> warm-start preview rendered\n"
    << "final_ms: median " << median(r.final_ms) << " max " << maximum(r.final_ms)
    << "  stroke end -> cold fit rendered (equals `trusmesh fit`)\n"
    << "warm_fit_ms: median " << median(r.warm_fit_ms) << "  the warm fit alone\n"
    << "cold_fit_ms: median " << median(r.cold_fit_ms) << "  the cold fit alone\n"
    << "worker_ms: warm median " << median(r.warm_worker_ms) << ", cold median " << median(r.cold_worker_ms)
    << "  fit + support map, statistics, slicer\n"
    << "delivered_ms: preview median " << median(r.preview_delivered_ms) << ", final median "
    << median(r.final_delivered_ms) << "  stroke end -> result on the GUI thread\n"
    << "edit_ms: median " << median(r.edit_ms) << "  the stroke's commit itself (GUI thread)\n"
    << "apply_ms: median " << median(r.apply_ms) << " max " << maximum(r.apply_ms)
    << "  GUI thread: overlays + rendering both views\n";
  return o.str();
}

}  // namespace trusmesh::studio
