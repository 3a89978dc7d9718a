// tests/support/studio_fixture.h — what the studio GUI tests share (label
// `gui`, run under xvfb-run with Mesa's llvmpipe): this run's temporary
// folder (made by gui_test_main.cpp), test volumes written once per run (and
// the default one's path), a phantom written as image + session, waiting for
// a load, letting events settle, sub-pixel mouse events, drags, wheel and key
// presses, and a fixture that shows a MainWindow and closes its message boxes
// afterwards. Every tests/studio_*_gui_test.cpp uses it (most with
// `using namespace trusmesh::testing;`).
#pragma once

#include "app/studio/main_window.h"
#include "core/session/session.h"
#include "core/geometry/volume.h"

#include <gtest/gtest.h>

#include <QEvent>
#include <QPointF>
#include <QSize>
#include <QString>
#include <QWidget>

#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <string>

namespace trusmesh {
struct Phantom;  // core/synthetic/phantom.h
}

namespace trusmesh::testing {

/// A file name inside this run's temporary folder (settings, volumes,
/// exports; removed when the test program ends).
QString run_path(const QString& name);

/// A synthetic volume with structure at every scale:
/// value(i, j, k) = base + amplitude sin(fi i) cos(fj j) + slope_k k + noise,
/// the noise uniform in [-noise, noise] from std::mt19937(seed) (none if 0).
/// The defaults: a tilted direction matrix, anisotropic spacing and a
/// non-zero origin (what reslicing, drawing and exports must all respect).
struct TestVolumeSpec {
  Eigen::Vector3d origin{-21.0, 12.5, 40.0};  ///< world LPS mm of voxel (0, 0, 0)
  Eigen::Vector3d axis{1, 2, 3};              ///< direction = rotation by `angle` about this axis
  double angle = 0.35;                        ///< radians
  Eigen::Vector3d spacing{0.5, 0.6, 0.7};     ///< mm
  std::array<int, 3> size{72, 64, 56};        ///< voxels
  float base = 120, amplitude = 70, fi = 0.25f, fj = 0.18f, slope_k = 1.5f;
  float noise = 25;                           ///< half-width of the uniform noise (0: none)
  unsigned seed = 11;                         ///< of the noise
};

Volume make_test_volume(const TestVolumeSpec& spec = {});

/// make_test_volume(spec) written once per run as run_path(name) (Float32
/// MetaImage); returns its path.
std::string test_volume_file(const QString& name, const TestVolumeSpec& spec = {});

/// The default test volume (make_test_volume()): structure at every scale,
/// a tilted direction matrix, anisotropic spacing and a non-zero origin;
/// written once per run as run_path("test-volume.mha"). Its path.
const std::string& test_volume_path();

/// A phantom as `trusmesh phantom` writes it: its volume as run_path(stem +
/// ".mha") and its demo session, with the phantom metadata (hence the
/// probe's beam) and naming that image, as run_path(stem + "-session.json").
struct PhantomSessionFiles {
  std::string image, session;  ///< the paths
  Session written;             ///< the session as written
};
PhantomSessionFiles write_phantom_session(const Phantom& phantom, const QString& stem);

/// Waits for MainWindow::loaded; its ok flag (false on a timeout).
bool wait_loaded(studio::MainWindow& w, int ms = 120000);

/// Processes events, waits `ms`, processes events again.
void settle(int ms = 30);

/// Sends a mouse event at a sub-pixel widget position (what a tablet or a
/// high-resolution mouse delivers; QTest only takes integer points).
void mouse(QWidget* w, QEvent::Type type, const QPointF& at, Qt::MouseButton button, Qt::MouseButtons buttons,
           Qt::KeyboardModifiers mods = Qt::NoModifier);

/// Press at `from`, `steps` moves to `to`, release there.
void drag(QWidget* w, QPointF from, QPointF to, Qt::MouseButton button, Qt::KeyboardModifiers mods = Qt::NoModifier,
          int steps = 10);

/// A vertical wheel turn of `angle` eighths of a degree at `at`.
void wheel(QWidget* w, QPointF at, int angle, Qt::KeyboardModifiers mods = Qt::NoModifier);

/// A key press through the window's shortcuts, then settle(5).
void key(studio::MainWindow& w, Qt::Key k, Qt::KeyboardModifiers mods = Qt::NoModifier);

/// A MainWindow shown and active (no unsaved-changes question); TearDown
/// closes every message box and the window.
class StudioTest : public ::testing::Test {
 protected:
  void SetUp() override { show_window(QSize(1400, 900)); }
  void TearDown() override;

  /// Makes and shows the window at `size`; `before_show` runs on it first.
  /// Call it (with ASSERT_NO_FATAL_FAILURE) from a SetUp override.
  void show_window(const QSize& size, const std::function<void(studio::MainWindow&)>& before_show = {});
  /// Opens an image and waits for it (fails the test if it does not load).
  void open_image(const std::string& path, int settle_ms = 100);

  const Volume& volume() { return *w->coordinator()->volume(); }
  studio::SliceViewWidget* view() { return w->sliceView(); }
  /// The default plane through the volume's centre, tilted by (a, b).
  SlicePlane oblique(double a, double b);
  /// The view-local position of plane point `uv` (mm) and back to world mm.
  QPointF local_of_plane(const Eigen::Vector2d& uv);
  Eigen::Vector3d world_at(const QPointF& local);

  std::unique_ptr<studio::MainWindow> w;
};

}  // namespace trusmesh::testing
