#include "app/studio/benchmark.h"

#include "app/studio/main_window.h"

#include <QApplication>
#include <QElapsedTimer>
#include <vtkRenderWindow.h>

#include <cmath>
#include <sstream>

namespace trusmesh::studio {

namespace {

// Put what was rendered on screen: deliver the widgets' update requests
// (paint = blit + compose + swap).
void flush() { QApplication::processEvents(QEventLoop::ExcludeUserInputEvents); }

// The k-th oblique position: a smooth wobble of up to ~25 degrees about the start.
SlicePlane oblique(const SlicePlane& start, int k) {
  SlicePlane p = start;
  const double t = 0.37 * k;
  p.tilt(0.45 * std::sin(t), 0.35 * std::sin(1.7 * t + 0.4));
  return p;
}

double run_frames(MainWindow& w, const SlicePlane& start, int frames, bool throttled, double* reslice_ms,
                  double* reslice_2d_ms) {
  SliceCoordinator* c = w.coordinator();
  SliceViewWidget* s = w.sliceView();
  VolumeViewWidget* v = w.volumeView();
  const int saved_throttle = v->throttle_ms;
  if (!throttled) v->throttle_ms = 0;
  c->setInteracting(true);
  double sum = 0, sum2d = 0;
  QElapsedTimer timer;
  timer.start();
  for (int k = 0; k < frames; ++k) {
    c->setPlane(oblique(start, k + 1));
    s->renderNow();  // reslice + render the 2D view now (what its queued update does)
    sum2d += s->lastUpdateMs();
    sum += s->lastUpdateMs();
    const double before = v->lastUpdateMs();
    flush();  // the 3D view renders here when its throttle lets it
    if (v->lastUpdateMs() != before) sum += v->lastUpdateMs();
  }
  const double seconds = timer.nsecsElapsed() * 1e-9;
  c->setInteracting(false);
  v->throttle_ms = saved_throttle;
  flush();
  if (reslice_ms) *reslice_ms = sum / frames;
  if (reslice_2d_ms) *reslice_2d_ms = sum2d / frames;
  return frames / seconds;
}

}  // namespace

BenchmarkResult run_reslice_benchmark(MainWindow& w, int frames) {
  BenchmarkResult r;
  r.frames = frames;
  if (frames <= 0 || !w.coordinator()->volume()) return r;
  w.resize(1600, 1000);
  for (int i = 0; i < 20; ++i) flush();
  w.sliceView()->renderNow();
  w.volumeView()->renderNow();
  flush();
  r.width = w.width();
  r.height = w.height();
  r.slice_width = w.sliceView()->view().width;
  r.slice_height = w.sliceView()->view().height;
  const auto& g = w.coordinator()->volume()->grid;
  r.volume = std::to_string(g.size[0]) + " x " + std::to_string(g.size[1]) + " x " + std::to_string(g.size[2]);
  const SlicePlane start = w.coordinator()->plane();

  // Floor: re-render the unchanged window (both views) N times.
  QElapsedTimer timer;
  timer.start();
  for (int k = 0; k < frames; ++k) {
    w.sliceView()->renderWindow()->Render();
    w.volumeView()->renderWindow()->Render();
    flush();
  }
  r.floor_fps = frames / (timer.nsecsElapsed() * 1e-9);

  r.frame_fps = run_frames(w, start, frames, true, &r.reslice_ms, &r.reslice_2d_ms);
  r.frame_fps_unthrottled = run_frames(w, start, frames, false, nullptr, nullptr);
  w.coordinator()->setPlane(start);
  return r;
}

std::string format_benchmark(const BenchmarkResult& r) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << "volume: " << r.volume << "\n"
    << "window: " << r.width << " x " << r.height << "  slice view: " << r.slice_width << " x " << r.slice_height
    << " px  frames: " << r.frames << "\n"
    << "reslice_ms: " << r.reslice_ms << "\n"
    << "reslice_2d_ms: " << r.reslice_2d_ms << "\n"
    << "frame_fps: " << r.frame_fps << "\n"
    << "frame_fps_unthrottled: " << r.frame_fps_unthrottled << "\n"
    << "floor_fps: " << r.floor_fps << "\n";
  return o.str();
}

}  // namespace trusmesh::studio
