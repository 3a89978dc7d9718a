#include "studio_fixture.h"

#include "core/synthetic/phantom.h"
#include "io/image_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"

#include <QApplication>
#include <QFileInfo>
#include <QMessageBox>
#include <QSignalSpy>
#include <QTest>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>

namespace trusmesh::testing {

QString gui_run_folder();  // tests/support/gui_test_main.cpp

QString run_path(const QString& name) { return gui_run_folder() + "/" + name; }

Volume make_test_volume(const TestVolumeSpec& s) {
  Volume v;
  v.grid.origin = s.origin;
  v.grid.direction = Eigen::AngleAxisd(s.angle, s.axis.normalized()).toRotationMatrix();
  v.grid.spacing = s.spacing;
  v.grid.size = s.size;
  v.data.resize(static_cast<size_t>(v.grid.count()));
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<float> noise(-s.noise, s.noise);
  for (int k = 0; k < v.grid.size[2]; ++k)
    for (int j = 0; j < v.grid.size[1]; ++j)
      for (int i = 0; i < v.grid.size[0]; ++i)
        v.data[static_cast<size_t>(v.grid.index(i, j, k))] = s.base + s.amplitude * std::sin(s.fi * i) * std::cos(s.fj * j) +
                                                             s.slope_k * k + (s.noise > 0 ? noise(rng) : 0.0f);
  return v;
}

std::string test_volume_file(const QString& name, const TestVolumeSpec& spec) {
  const std::string p = run_path(name).toStdString();
  if (!QFileInfo::exists(QString::fromStdString(p))) io::write_image(p, make_test_volume(spec), PixelType::Float32);
  return p;
}

const std::string& test_volume_path() {
  static const std::string path = test_volume_file("test-volume.mha");
  return path;
}

PhantomSessionFiles write_phantom_session(const Phantom& phantom, const QString& stem) {
  PhantomSessionFiles f;
  f.image = run_path(stem + ".mha").toStdString();
  f.session = run_path(stem + "-session.json").toStdString();
  io::write_image(f.image, phantom.volume);
  f.written = phantom.session;
  io::set_phantom_metadata(f.written, phantom.metadata);
  f.written.image = ImageRef{(stem + ".mha").toStdString(), io::sha256_file(f.image), {}};
  io::write_session(f.session, f.written);
  return f;
}

bool wait_loaded(studio::MainWindow& w, int ms) {
  QSignalSpy spy(&w, &studio::MainWindow::loaded);
  if (!spy.wait(ms)) return false;
  return spy.takeFirst().at(0).toBool();
}

void settle(int ms) {
  QApplication::processEvents();
  QTest::qWait(ms);
  QApplication::processEvents();
}

void mouse(QWidget* w, QEvent::Type type, const QPointF& at, Qt::MouseButton button, Qt::MouseButtons buttons,
           Qt::KeyboardModifiers mods) {
  QMouseEvent e(type, at, w->mapToGlobal(QPoint(0, 0)) + at, button, buttons, mods);
  QApplication::sendEvent(w, &e);
}

void drag(QWidget* w, QPointF from, QPointF to, Qt::MouseButton button, Qt::KeyboardModifiers mods, int steps) {
  mouse(w, QEvent::MouseButtonPress, from, button, button, mods);
  for (int i = 1; i <= steps; ++i) mouse(w, QEvent::MouseMove, from + (to - from) * (double(i) / steps), Qt::NoButton, button, mods);
  mouse(w, QEvent::MouseButtonRelease, to, button, Qt::NoButton, mods);
}

void wheel(QWidget* w, QPointF at, int angle, Qt::KeyboardModifiers mods) {
  QWheelEvent e(at, w->mapToGlobal(QPoint(0, 0)) + at, QPoint(), QPoint(0, angle), Qt::NoButton, mods, Qt::NoScrollPhase, false);
  QApplication::sendEvent(w, &e);
}

void key(studio::MainWindow& w, Qt::Key k, Qt::KeyboardModifiers mods) {
  QTest::keyClick(&w, k, mods);
  settle(5);
}

void StudioTest::show_window(const QSize& size, const std::function<void(studio::MainWindow&)>& before_show) {
  w = std::make_unique<studio::MainWindow>();
  w->setConfirmDiscard(false);
  if (before_show) before_show(*w);
  w->resize(size);
  w->show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(w.get()));
  QApplication::setActiveWindow(w.get());
  settle();
}

void StudioTest::TearDown() {
  for (QWidget* top : QApplication::topLevelWidgets())
    if (auto* box = qobject_cast<QMessageBox*>(top)) box->done(0);
  w.reset();
  settle();
}

void StudioTest::open_image(const std::string& path, int settle_ms) {
  w->openImage(QString::fromStdString(path));
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  settle(settle_ms);
}

SlicePlane StudioTest::oblique(double a, double b) {
  SlicePlane p = default_plane(volume().grid);
  p.tilt(a, b);
  return p;
}

QPointF StudioTest::local_of_plane(const Eigen::Vector2d& uv) { return view()->toLocal(view()->view().plane_to_screen(uv)); }

Eigen::Vector3d StudioTest::world_at(const QPointF& local) {
  return w->coordinator()->plane().to_world(view()->view().screen_to_plane(view()->toScreen(local)));
}

}  // namespace trusmesh::testing
