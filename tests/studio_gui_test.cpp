// GUI tests of trusmesh-studio (label `gui`: run under xvfb-run with Mesa's
// llvmpipe, see scripts/test.sh). They drive the window as a user would —
// mouse events on the 2D view (sub-pixel QMouseEvents where exactness
// matters, QTest clicks elsewhere) and key presses through the window's
// shortcuts — then check the model (contours in world mm) and the rendered
// pixels (the views' framebuffers).
#include "app/studio/main_window.h"
#include "core/session/contour_list.h"
#include "io/image_io.h"
#include "io/session_json.h"
#include "support/studio_fixture.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QDir>
#include <QMessageBox>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QSurfaceFormat>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QVTKOpenGLNativeWidget.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using namespace trusmesh::testing;  // tests/support

class Studio : public trusmesh::testing::StudioTest {
 protected:
  void open_test_volume() { open_image(test_volume_path()); }
  // An oblique plane through the volume's centre.
  SlicePlane oblique(double a = 0.4, double b = -0.3) { return StudioTest::oblique(a, b); }
};

}  // namespace

TEST_F(Studio, OpensTheImageAndShowsItsAxialPlane) {
  open_test_volume();
  EXPECT_EQ(w->coordinator()->volume()->grid.size[0], 72);
  EXPECT_LT((w->coordinator()->plane().normal() - image_plane(volume().grid, Orientation::Axial, {0, 0, 0}).normal()).norm(), 1e-12);
  EXPECT_TRUE(w->sessionModel()->session().contours.empty());
  EXPECT_EQ(w->imageSha256().toStdString(), io::sha256_file(test_volume_path()));
  EXPECT_FALSE(w->statusPlane().isEmpty());
}

TEST_F(Studio, DragAlongACircleOnAnObliquePlaneMakesOneContourOnItWithinHalfAPixel) {
  open_test_volume();
  w->coordinator()->setPlane(oblique());
  settle();
  key(*w, Qt::Key_D);
  ASSERT_EQ(w->coordinator()->tool(), StudioTool::Draw);

  const QPointF c(view()->width() * 0.5 + 23.25, view()->height() * 0.5 - 17.5);
  const double r = 90.0;  // logical px
  const int n = 240;
  auto at = [&](int i) { const double t = 2 * M_PI * 0.985 * i / n; return c + QPointF(r * std::cos(t), r * std::sin(t)); };
  mouse(view(), QEvent::MouseButtonPress, at(0), Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= n; ++i) mouse(view(), QEvent::MouseMove, at(i), Qt::NoButton, Qt::LeftButton);
  mouse(view(), QEvent::MouseButtonRelease, at(n), Qt::LeftButton, Qt::NoButton);
  settle();

  const Session& s = w->sessionModel()->session();
  ASSERT_EQ(s.contours.size(), 1u);
  const Contour& contour = s.contours.front();
  EXPECT_TRUE(contour.closed);  // released 1.5 % of the circumference short of the start
  ASSERT_GE(contour.points.size(), 50u);
  const SlicePlane& plane = w->coordinator()->plane();
  ASSERT_TRUE(contour.plane.has_value());
  EXPECT_LT((contour.plane->normal - plane.normal()).norm(), 1e-12);
  const double mm_per_px = view()->view().mm_per_px;  // device px; 1 logical = dpr device px
  const double r_mm = r * view()->devicePixelRatioF() * mm_per_px;
  const Eigen::Vector3d centre = world_at(c);
  double worst = 0;
  for (const auto& p : contour.points) {
    EXPECT_LT(std::abs(plane.distance(p)), 1e-9);
    worst = std::max(worst, std::abs((p - centre).norm() - r_mm));
  }
  EXPECT_LT(worst, 0.5 * mm_per_px) << "worst radial error " << worst << " mm, pixel " << mm_per_px << " mm";
  EXPECT_NEAR(polyline_length(contour.points, true), 2 * M_PI * r_mm, 0.01 * 2 * M_PI * r_mm);
}

TEST_F(Studio, ClicksEnterBackspaceEscDoubleClickAndShiftEnter) {
  open_test_volume();
  key(*w, Qt::Key_D);
  const QPoint c(view()->width() / 2, view()->height() / 2);
  // Three clicks and Enter: an open polyline of three points.
  for (QPoint d : {QPoint(-60, 0), QPoint(0, -50), QPoint(60, 10)}) QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + d);
  EXPECT_EQ(view()->drawingTool().points().size(), 3u);
  key(*w, Qt::Key_Return);
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 1u);
  EXPECT_FALSE(w->sessionModel()->session().contours[0].closed);
  EXPECT_EQ(w->sessionModel()->session().contours[0].points.size(), 3u);
  EXPECT_NEAR((w->sessionModel()->session().contours[0].points[0] - world_at(c + QPoint(-60, 0))).norm(), 0, 1e-9);

  // Backspace drops the last point; Esc drops the stroke.
  for (QPoint d : {QPoint(-40, 40), QPoint(40, 40)}) QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + d);
  key(*w, Qt::Key_Backspace);
  EXPECT_EQ(view()->drawingTool().points().size(), 1u);
  key(*w, Qt::Key_Escape);
  EXPECT_FALSE(view()->drawingTool().active());
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 1u);

  // Clicks then a double-click finish; Shift+Enter closes.
  QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + QPoint(-30, -30));
  QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + QPoint(30, -30));
  // A double-click as Qt delivers it: press, release, then a DblClick event
  // for the second press (its first click adds the point).
  QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + QPoint(30, 30));
  QTest::mouseDClick(view(), Qt::LeftButton, Qt::NoModifier, c + QPoint(30, 30));
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 2u);
  EXPECT_EQ(w->sessionModel()->session().contours[1].points.size(), 3u);
  for (QPoint d : {QPoint(-20, 70), QPoint(20, 70), QPoint(0, 100)}) QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, c + d);
  key(*w, Qt::Key_Return, Qt::ShiftModifier);
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 3u);
  EXPECT_TRUE(w->sessionModel()->session().contours[2].closed);

  // Undo and redo (Ctrl+Z, Ctrl+Shift+Z).
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 2u);
  key(*w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 3u);
}

TEST_F(Studio, PixelUnderAScreenPointIsTheVolumeAtItsWorldPoint) {
  open_test_volume();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-0.6, 0.6);
  for (int trial = 0; trial < 3; ++trial) {
    w->coordinator()->setPlane(oblique(ang(rng), ang(rng)));
    view()->renderNow();
    const QImage img = view()->grabFramebuffer();
    const SliceView& sv = view()->view();
    ASSERT_EQ(img.width(), sv.width);
    ASSERT_EQ(img.height(), sv.height);
    const WindowLevel& wl = w->coordinator()->windowLevel();
    // The float samples behind the picture match Volume::sample exactly.
    const SliceGrid g = view()->sliceGrid();
    const float* values = view()->sliceValues();
    std::uniform_int_distribution<int> px(60, sv.width - 61), py(60, sv.height - 61);
    const Eigen::Vector2d origin_px = sv.plane_to_screen(Eigen::Vector2d::Zero());
    int checked = 0, inside = 0;
    for (int t = 0; t < 4000 && checked < 400; ++t) {
      const int x = px(rng), y = py(rng);
      if (std::abs(x - origin_px.x()) < 16 && std::abs(y - origin_px.y()) < 16) continue;  // the crosshair
      const Eigen::Vector3d world = w->coordinator()->plane().to_world(sv.screen_to_plane(Eigen::Vector2d(x + 0.5, y + 0.5)));
      const float expected = volume().sample(world, std::numeric_limits<float>::quiet_NaN());
      const float sample = values[static_cast<size_t>(g.height - 1 - y) * g.width + x];
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(sample));
      } else {
        ++inside;
        EXPECT_NEAR(sample, expected, 1e-3);
      }
      const int grey = qRed(img.pixel(x, y));
      EXPECT_NEAR(grey, wl.grey(expected), 1) << "screen (" << x << ", " << y << ")";
      EXPECT_EQ(qRed(img.pixel(x, y)), qGreen(img.pixel(x, y)));
      ++checked;
    }
    EXPECT_EQ(checked, 400);
    EXPECT_GT(inside, 100);
  }
}

TEST_F(Studio, WindowLevelDragChangesTheGreyValuesAsExpected) {
  open_test_volume();
  w->coordinator()->setPlane(oblique(0.1, 0.2));
  view()->renderNow();
  const SliceView& sv = view()->view();
  const Eigen::Vector2d probe_px(sv.width * 0.5 + 37, sv.height * 0.5 + 41);
  const float value = volume().sample(
      w->coordinator()->plane().to_world(sv.screen_to_plane(probe_px + Eigen::Vector2d(0.5, 0.5))), std::numeric_limits<float>::quiet_NaN());
  ASSERT_FALSE(std::isnan(value));
  auto grey_at_probe = [&] {
    view()->renderNow();
    return qRed(view()->grabFramebuffer().pixel(static_cast<int>(probe_px.x()), static_cast<int>(probe_px.y())));
  };
  WindowLevel wl0{60, value - 10.0};  // the probe sits just above the centre: grey ~ 170
  w->coordinator()->setWindowLevel(wl0);
  EXPECT_NEAR(grey_at_probe(), wl0.grey(value), 1);

  // Navigate mode: a left-drag does not touch the contrast.
  const QPointF a(200, 200);
  const SlicePlane before = w->coordinator()->plane();
  drag(view(), a, a + QPointF(40, 0), Qt::LeftButton);
  EXPECT_EQ(w->coordinator()->windowLevel().window, wl0.window);
  EXPECT_GT((w->coordinator()->plane().normal() - before.normal()).norm(), 1e-3);  // it tilted the plane instead
  w->coordinator()->setPlane(before);  // back to the probe's plane

  key(*w, Qt::Key_W);
  ASSERT_EQ(w->coordinator()->tool(), StudioTool::WindowLevel);
  const double range = w->coordinator()->intensityRange();
  drag(view(), a, a + QPointF(50, 0), Qt::LeftButton);  // wider window: less contrast
  const WindowLevel wl1 = w->coordinator()->windowLevel();
  EXPECT_NEAR(wl1.window, wl0.window + 50 * view()->devicePixelRatioF() * range / 500, 1e-9);
  EXPECT_NEAR(wl1.level, wl0.level, 1e-9);
  const int g1 = grey_at_probe();
  EXPECT_NEAR(g1, wl1.grey(value), 1);
  EXPECT_LT(g1, wl0.grey(value));  // above the level: darker with a wider window

  drag(view(), a, a + QPointF(0, 30), Qt::LeftButton);  // down: level up, darker
  const WindowLevel wl2 = w->coordinator()->windowLevel();
  EXPECT_GT(wl2.level, wl1.level);
  const int g2 = grey_at_probe();
  EXPECT_NEAR(g2, wl2.grey(value), 1);
  EXPECT_LT(g2, g1);

  // Ctrl+J: percentiles of the visible slice.
  key(*w, Qt::Key_J, Qt::ControlModifier);
  const WindowLevel wl3 = w->coordinator()->windowLevel();
  const SliceGrid g = view()->sliceGrid();
  std::vector<float> s(view()->sliceValues(), view()->sliceValues() + static_cast<size_t>(g.width) * g.height);
  const WindowLevel expected = window_level_from_percentiles(s, 0.01, 0.99, wl2);
  EXPECT_NEAR(wl3.window, expected.window, 1e-6);
  EXPECT_NEAR(wl3.level, expected.level, 1e-6);
  // The panel's sliders follow, and moving one changes the setting.
  QSlider* ws = w->panel()->windowSlider();
  ws->setValue(ws->value() / 2);
  EXPECT_LT(w->coordinator()->windowLevel().window, wl3.window);
}

TEST_F(Studio, WheelMovesThePlaneByTheVoxelStepShiftByFive) {
  open_test_volume();
  w->coordinator()->setPlane(oblique());
  settle();
  const SlicePlane p0 = w->coordinator()->plane();
  const double step = voxel_step(volume().grid, p0.normal());
  const QPointF at(300, 300);
  wheel(view(), at, 120);
  EXPECT_LT((w->coordinator()->plane().origin() - (p0.origin() + step * p0.normal())).norm(), 1e-12);
  wheel(view(), at, -120, Qt::ShiftModifier);
  EXPECT_LT((w->coordinator()->plane().origin() - (p0.origin() - 4 * step * p0.normal())).norm(), 1e-12);
  EXPECT_LT((w->coordinator()->plane().normal() - p0.normal()).norm(), 1e-15);
}

TEST_F(Studio, NavigationDragsAndKeys) {
  open_test_volume();
  const SlicePlane p0 = w->coordinator()->plane();
  const QPointF a(300, 300);
  const double dpr = view()->devicePixelRatioF();
  // Left-drag right tilts about the view's vertical axis.
  drag(view(), a, a + QPointF(40, 0), Qt::LeftButton);
  const SlicePlane p1 = w->coordinator()->plane();
  EXPECT_NEAR(std::acos(std::clamp(p1.normal().dot(p0.normal()), -1.0, 1.0)), 40 * dpr * 0.25 * M_PI / 180, 1e-9);
  EXPECT_NEAR(p1.e2().dot(p0.e2()), 1, 1e-12);
  EXPECT_LT((p1.origin() - p0.origin()).norm(), 1e-12);
  // Shift+left-drag slides within the plane.
  drag(view(), a, a + QPointF(20, 10), Qt::LeftButton, Qt::ShiftModifier);
  const SlicePlane p2 = w->coordinator()->plane();
  EXPECT_NEAR(std::abs(p2.distance(p1.origin())), 0, 1e-9);
  EXPECT_GT((p2.origin() - p1.origin()).norm(), 1e-3);
  // Right-drag up zooms in; middle-drag pans.
  const double z0 = view()->view().mm_per_px;
  drag(view(), a, a + QPointF(0, -40), Qt::RightButton);
  EXPECT_LT(view()->view().mm_per_px, z0);
  const Eigen::Vector2d c0 = view()->view().center;
  drag(view(), a, a + QPointF(30, 0), Qt::MiddleButton);
  EXPECT_NEAR(view()->view().center.x(), c0.x() - 30 * dpr * view()->view().mm_per_px, 1e-9);
  EXPECT_LT((w->coordinator()->plane().origin() - p2.origin()).norm(), 1e-12);  // the camera moved, not the plane
  // A / S / C snap through the current point; R resets.
  const Eigen::Vector3d here = w->coordinator()->plane().origin();
  for (auto [k, o] : {std::pair{Qt::Key_S, Orientation::Sagittal}, std::pair{Qt::Key_C, Orientation::Coronal}, std::pair{Qt::Key_A, Orientation::Axial}}) {
    key(*w, k);
    const SlicePlane& p = w->coordinator()->plane();
    EXPECT_LT((p.normal() - image_plane(volume().grid, o, here).normal()).norm(), 1e-12) << orientation_name(o);
    EXPECT_LT((p.origin() - here).norm(), 1e-12);
  }
  key(*w, Qt::Key_R);
  EXPECT_LT((w->coordinator()->plane().origin() - default_plane(volume().grid).origin()).norm(), 1e-12);
  // The status bar names the world position and intensity under the cursor.
  mouse(view(), QEvent::MouseMove, a, Qt::NoButton, Qt::NoButton);
  EXPECT_TRUE(w->statusPosition().contains("mm"));
}

TEST_F(Studio, SessionSavedAndReopenedGivesTheSameContours) {
  open_test_volume();
  // Draw two contours on two oblique planes with the mouse, one partial.
  key(*w, Qt::Key_D);
  for (int c = 0; c < 2; ++c) {
    w->coordinator()->setPlane(oblique(0.3 * c - 0.2, 0.25 - 0.4 * c));
    settle();
    const QPointF o(view()->width() * 0.5, view()->height() * 0.5);
    mouse(view(), QEvent::MouseButtonPress, o + QPointF(70, 0), Qt::LeftButton, Qt::LeftButton);
    for (int i = 1; i <= 60; ++i) {
      const double t = (c ? 1.2 : 2.0) * M_PI * i / 60.0;
      mouse(view(), QEvent::MouseMove, o + QPointF(70.3 * std::cos(t), 55.7 * std::sin(t)), Qt::NoButton, Qt::LeftButton);
    }
    mouse(view(), QEvent::MouseButtonRelease, o + QPointF(70.3 * std::cos(c ? 1.2 * M_PI : 2 * M_PI), 0), Qt::LeftButton, Qt::NoButton);
  }
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 2u);
  w->coordinator()->setWindowLevel(WindowLevel{77.25, 101.5});

  // Save next to a copy of the image: the session stores a relative path.
  QTemporaryDir dir;
  const QString image = dir.filePath("images/vol.mha");
  QDir().mkpath(dir.filePath("images"));
  ASSERT_TRUE(QFile::copy(QString::fromStdString(test_volume_path()), image));
  w->openSession(QString::fromStdString(test_volume_path() + ".none.json"));  // missing: an error, nothing changes
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 2u);
  const Session drawn = w->sessionModel()->session();
  // Re-point the window at the copy, then save (Ctrl+S would ask for a name first).
  const QString session_path = dir.filePath("sessions/case.json");
  QDir().mkpath(dir.filePath("sessions"));
  {
    MainWindow tmp;
    tmp.openImage(image);
    ASSERT_TRUE(wait_loaded(tmp));
    for (const Contour& c : drawn.contours) tmp.sessionModel()->addContour(c);
    tmp.coordinator()->setWindowLevel(WindowLevel{77.25, 101.5});
    ASSERT_TRUE(tmp.saveSession(session_path));
    EXPECT_FALSE(tmp.sessionModel()->dirty());
  }
  const Session on_disk = io::read_session(session_path.toStdString());
  ASSERT_TRUE(on_disk.image.has_value());
  EXPECT_EQ(on_disk.image->path, "../images/vol.mha");
  EXPECT_EQ(on_disk.image->sha256, io::sha256_file(image.toStdString()));
  ASSERT_TRUE(on_disk.display.has_value());
  EXPECT_EQ(on_disk.display->window, 77.25);

  // Reopen in a fresh window: the image it names loads, the contours are identical.
  MainWindow again;
  again.setConfirmDiscard(false);
  again.show();
  again.openSession(session_path);
  ASSERT_TRUE(wait_loaded(again)) << again.lastError().toStdString();
  const Session& back = again.sessionModel()->session();
  ASSERT_EQ(back.contours.size(), drawn.contours.size());
  for (size_t i = 0; i < back.contours.size(); ++i) {
    EXPECT_EQ(back.contours[i].id, drawn.contours[i].id);
    EXPECT_EQ(back.contours[i].closed, drawn.contours[i].closed);
    ASSERT_EQ(back.contours[i].points.size(), drawn.contours[i].points.size());
    for (size_t k = 0; k < back.contours[i].points.size(); ++k)
      EXPECT_LT((back.contours[i].points[k] - drawn.contours[i].points[k]).norm(), 1e-9);
    ASSERT_TRUE(back.contours[i].plane.has_value());
    EXPECT_LT((back.contours[i].plane->normal - drawn.contours[i].plane->normal).norm(), 1e-9);
  }
  EXPECT_EQ(again.imagePath().toStdString(), std::filesystem::path(image.toStdString()).lexically_normal().string());
  EXPECT_EQ(again.coordinator()->windowLevel().window, 77.25);
  EXPECT_EQ(again.coordinator()->windowLevel().level, 101.5);
}

TEST_F(Studio, ContourListSelectsDeletesAndHides) {
  open_test_volume();
  Contour a, b;
  const SlicePlane pa = oblique(0.3, 0.1), pb = oblique(-0.5, 0.2);
  for (int i = 0; i < 40; ++i) {
    const double t = 2 * M_PI * i / 40;
    a.points.push_back(pa.to_world(Eigen::Vector2d(5 + 8 * std::cos(t), 8 * std::sin(t))));
    b.points.push_back(pb.to_world(Eigen::Vector2d(6 * std::cos(t), -3 + 6 * std::sin(t))));
  }
  a.plane = pa.plane();
  b.plane = pb.plane();
  a.closed = true;
  const int ida = w->sessionModel()->addContour(a);
  const int idb = w->sessionModel()->addContour(b);
  settle();
  QTableWidget* table = w->panel()->table();
  ASSERT_EQ(table->rowCount(), 2);
  EXPECT_EQ(table->item(0, 2)->text(), "closed");
  EXPECT_EQ(table->item(1, 2)->text(), "open");
  // Selecting a row moves the plane to that contour.
  table->selectRow(1);
  settle();
  EXPECT_EQ(w->sessionModel()->selected(), idb);
  EXPECT_NEAR(std::abs(w->coordinator()->plane().normal().dot(pb.normal())), 1, 1e-12);
  for (const auto& p : b.points) EXPECT_LT(std::abs(w->coordinator()->plane().distance(p)), 1e-9);
  // The other contour crosses this plane: it is drawn faintly there (its
  // crossings exist), and the selected one is on it.
  EXPECT_TRUE(lies_on_plane(w->sessionModel()->session().contours[1], w->coordinator()->plane(), 1e-6));
  // Hide, show, delete.
  table->item(0, 0)->setCheckState(Qt::Unchecked);
  EXPECT_FALSE(w->sessionModel()->isVisible(ida));
  table->item(0, 0)->setCheckState(Qt::Checked);
  EXPECT_TRUE(w->sessionModel()->isVisible(ida));
  key(*w, Qt::Key_Delete);
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 1u);
  EXPECT_EQ(w->sessionModel()->session().contours[0].id, ida);
  EXPECT_EQ(table->rowCount(), 1);
}

TEST_F(Studio, ABadFileShowsAnErrorNamingItAndKeepsWhatTheUserHad) {
  open_test_volume();
  Contour c;
  c.points = {Eigen::Vector3d(0, 0, 50), Eigen::Vector3d(1, 0, 50)};
  w->sessionModel()->addContour(c);
  const auto before = w->coordinator()->volume();
  const QString bad = run_path("not-an-image.mha");
  QFile f(bad);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("ObjectType = Image\nNDims = 3\nDimSize = 10 10 10\nElementType = MET_FLOAT\nElementDataFile = LOCAL\nabc");
  f.close();
  w->openImage(bad);
  EXPECT_FALSE(wait_loaded(*w));
  settle();
  EXPECT_TRUE(w->lastError().contains(bad)) << w->lastError().toStdString();
  bool dialog = false;
  for (QWidget* top : QApplication::topLevelWidgets())
    if (auto* box = qobject_cast<QMessageBox*>(top); box && box->isVisible() && box->text().contains(bad)) dialog = true;
  EXPECT_TRUE(dialog);
  EXPECT_EQ(w->coordinator()->volume(), before);
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 1u);
}

TEST_F(Studio, ScreenshotHasContentInBothViews) {
  open_test_volume();
  w->coordinator()->setPlane(oblique());
  Contour c;
  const SlicePlane& p = w->coordinator()->plane();
  for (int i = 0; i < 30; ++i) c.points.push_back(p.to_world(Eigen::Vector2d(6 * std::cos(i * 0.2), 6 * std::sin(i * 0.2))));
  c.plane = p.plane();
  w->sessionModel()->addContour(c);
  const QImage img = w->grabWindow();
  ASSERT_FALSE(img.isNull());
  auto distinct = [&](QWidget* part) {
    const QRect r(part->mapTo(w.get(), QPoint(0, 0)) * img.devicePixelRatio(), part->size() * img.devicePixelRatio());
    std::set<QRgb> colours;
    for (int y = r.top(); y < r.bottom(); y += 3)
      for (int x = r.left(); x < r.right(); x += 3) colours.insert(img.pixel(x, y));
    return colours.size();
  };
  EXPECT_GT(distinct(view()), 100u);
  EXPECT_GT(distinct(w->volumeView()), 100u);
}

TEST(StudioCommandLine, ScreenshotOptionWritesAPngAndExits0) {
  const QString out = run_path("shot.png");
  QProcess p;
  p.start(TRUSMESH_STUDIO, {QString::fromStdString(test_volume_path()), "--screenshot", out, "--size", "1200x800"});
  ASSERT_TRUE(p.waitForFinished(120000));
  EXPECT_EQ(p.exitCode(), 0) << p.readAllStandardError().toStdString();
  QImage img(out);
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.width(), 1200);
  // Bad input: exit 2 with the file named.
  QProcess q;
  q.start(TRUSMESH_STUDIO, {"/nonexistent/volume.mha", "--screenshot", out});
  ASSERT_TRUE(q.waitForFinished(60000));
  EXPECT_EQ(q.exitCode(), 2);
  EXPECT_TRUE(QString(q.readAllStandardError()).contains("/nonexistent/volume.mha"));
}

TEST_F(Studio, RealUltrasoundVolume) {
  const std::string path = std::string(TRUSMESH_SHARED_DATA_DIR) + "/ultrasound/SpinePhantomFreehandReconstructed.mha";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  w->openImage(QString::fromStdString(path));
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  settle(100);
  const auto& g = volume().grid;
  EXPECT_EQ(g.size[0], 147);
  EXPECT_EQ(g.size[1], 106);
  EXPECT_EQ(g.size[2], 104);
  w->coordinator()->setPlane(oblique(0.2, 0.3));
  view()->renderNow();
  const QImage img = view()->grabFramebuffer();
  const SliceView& sv = view()->view();
  const WindowLevel& wl = w->coordinator()->windowLevel();
  int nonzero = 0;
  for (int y = 80; y < sv.height - 80; y += 23)
    for (int x = 80; x < sv.width - 80; x += 29) {
      const Eigen::Vector3d world = w->coordinator()->plane().to_world(sv.screen_to_plane(Eigen::Vector2d(x + 0.5, y + 0.5)));
      const float v = volume().sample(world, std::numeric_limits<float>::quiet_NaN());
      if (std::abs(x - sv.width / 2) < 16 && std::abs(y - sv.height / 2) < 16) continue;
      EXPECT_NEAR(qRed(img.pixel(x, y)), wl.grey(v), 1);
      if (qRed(img.pixel(x, y)) > 0) ++nonzero;
    }
  EXPECT_GT(nonzero, 20);
}
