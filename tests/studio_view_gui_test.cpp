// GUI tests of trusmesh-studio's window around the views (label `gui`, under
// xvfb-run): the 3D view's free rotation and orientation marker, the status
// bar (world mm and intensity under the cursor, the current plane), the File
// menu and its recent files, loading off the GUI thread with a progress bar,
// the faint marks of other contours where they cross the 2D plane, and the 3D
// view's highlight of the contours on the current plane.
// (studio_gui_test.cpp has drawing, reslicing exactness, window/level,
// navigation, sessions and screenshots.)
#include "app/studio/views/colors.h"
#include "app/studio/main_window.h"
#include "core/session/contour_list.h"
#include "io/image_io.h"
#include "io/session_json.h"
#include "support/studio_fixture.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QSettings>
#include <QSignalSpy>
#include <QStatusBar>
#include <QSurfaceFormat>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QThread>
#include <QVTKOpenGLNativeWidget.h>

#include <vtkCamera.h>
#include <vtkInteractorStyle.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <memory>
#include <regex>
#include <set>

using namespace trusmesh;
using namespace trusmesh::studio;
using Rgb = std::array<double, 3>;

namespace {

using namespace trusmesh::testing;  // tests/support

// A tilted, anisotropic volume with structure at every scale.
std::string volume_path(int n) {
  trusmesh::testing::TestVolumeSpec spec;
  spec.origin = Eigen::Vector3d(-18.0, 9.5, 31.0);
  spec.axis = Eigen::Vector3d(2, -1, 3);
  spec.angle = 0.3;
  spec.spacing = Eigen::Vector3d(0.5, 0.55, 0.6);
  spec.size = {n, n - 6, n - 12};
  spec.base = 100;
  spec.amplitude = 60;
  spec.fi = 0.21f;
  spec.fj = 0.17f;
  spec.slope_k = 2.0f;
  spec.noise = 0;
  return trusmesh::testing::test_volume_file(QString("view-test-%1.mha").arg(n), spec);
}

Eigen::Vector3d view_direction(vtkCamera* c) {
  double d[3];
  c->GetDirectionOfProjection(d);
  return {d[0], d[1], d[2]};
}

// A closed circle of radius r (mm) about plane point (cu, cv).
Contour circle_on(const SlicePlane& p, double cu, double cv, double r) {
  Contour c;
  for (int i = 0; i < 72; ++i) {
    const double t = 2 * M_PI * i / 72;
    c.points.push_back(p.to_world(Eigen::Vector2d(cu + r * std::cos(t), cv + r * std::sin(t))));
  }
  c.plane = p.plane();
  c.closed = true;
  return c;
}

// Pixels of `img` within `tol` (per channel) of colour `c`.
int count_colour(const QImage& img, const Rgb& c, int tol = 40) {
  const int r = static_cast<int>(255 * c[0] + 0.5), g = static_cast<int>(255 * c[1] + 0.5), b = static_cast<int>(255 * c[2] + 0.5);
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const QRgb p = img.pixel(x, y);
      if (std::abs(qRed(p) - r) <= tol && std::abs(qGreen(p) - g) <= tol && std::abs(qBlue(p) - b) <= tol) ++n;
    }
  return n;
}

class StudioView : public trusmesh::testing::StudioTest {
 protected:
  void open(int n = 64) { open_image(volume_path(n)); }
};

}  // namespace

TEST_F(StudioView, TheThreeDViewRotatesFreelyWithTheMouseAndLeavesThePlaneAlone) {
  open();
  VolumeViewWidget* v3 = w->volumeView();
  vtkInteractorStyle* style = vtkInteractorStyle::SafeDownCast(v3->renderWindow()->GetInteractor()->GetInteractorStyle());
  ASSERT_NE(style, nullptr);
  EXPECT_TRUE(style->IsA("vtkInteractorStyleTrackballCamera")) << style->GetClassName();
  v3->renderNow();
  vtkCamera* cam = v3->renderer()->GetActiveCamera();
  const Eigen::Vector3d d0 = view_direction(cam);
  const SlicePlane p0 = w->coordinator()->plane();
  const QPointF c(v3->width() * 0.5, v3->height() * 0.5);
  // Horizontal then vertical drags: the camera turns about two axes.
  drag(v3, c, c + QPointF(120, 0), Qt::LeftButton, Qt::NoModifier, 12);
  settle();
  const Eigen::Vector3d d1 = view_direction(cam);
  EXPECT_GT(std::acos(std::clamp(d0.dot(d1), -1.0, 1.0)) * 180 / M_PI, 10.0);
  drag(v3, c, c + QPointF(0, 100), Qt::LeftButton, Qt::NoModifier, 12);
  settle();
  const Eigen::Vector3d d2 = view_direction(cam);
  EXPECT_GT(std::acos(std::clamp(d1.dot(d2), -1.0, 1.0)) * 180 / M_PI, 10.0);
  // The 3D view's camera is its own: the slice plane did not move.
  EXPECT_LT((w->coordinator()->plane().origin() - p0.origin()).norm(), 1e-12);
  EXPECT_LT((w->coordinator()->plane().normal() - p0.normal()).norm(), 1e-12);
  // R looks from the front again.
  QTest::keyClick(w.get(), Qt::Key_R);
  settle();
  v3->renderNow();
  EXPECT_LT((view_direction(cam) - d0).norm(), 1e-6);
}

TEST_F(StudioView, TheOrientationMarkerIsASquareInTheCorner) {
  open();
  VolumeViewWidget* v3 = w->volumeView();
  v3->renderNow();
  // The marker's renderer: the one on the same window that does not fill it.
  vtkRenderer* marker = nullptr;
  double vp[4];
  vtkRendererCollection* rs = v3->renderWindow()->GetRenderers();
  rs->InitTraversal();
  while (vtkRenderer* r = rs->GetNextItem()) {
    r->GetViewport(vp);
    if (vp[2] - vp[0] < 0.99) marker = r;
  }
  ASSERT_NE(marker, nullptr);
  marker->GetViewport(vp);
  const int* size = v3->renderWindow()->GetSize();
  const double wpx = (vp[2] - vp[0]) * size[0], hpx = (vp[3] - vp[1]) * size[1];
  EXPECT_NEAR(wpx, hpx, 1.0);
  EXPECT_GE(wpx, 60.0);
  EXPECT_NEAR(vp[0], 0.0, 1e-12);
  EXPECT_NEAR(vp[1], 0.0, 1e-12);
  // It has content: the cube is drawn in that corner.
  const QImage fb = v3->grabFramebuffer();
  const QRgb bg = fb.pixel(static_cast<int>(wpx) + 5, fb.height() - 5);
  int differ = 0;
  for (int y = fb.height() - static_cast<int>(hpx); y < fb.height(); ++y)
    for (int x = 0; x < static_cast<int>(wpx); ++x)
      if (std::abs(qRed(fb.pixel(x, y)) - qRed(bg)) + std::abs(qGreen(fb.pixel(x, y)) - qGreen(bg)) > 60) ++differ;
  EXPECT_GT(differ, 0.1 * wpx * hpx);
}

TEST_F(StudioView, TheStatusBarShowsWorldMmIntensityAndThePlane) {
  open();
  w->coordinator()->setPlane(oblique(0.3, -0.2));
  settle();
  const QPointF at(view()->width() * 0.5 + 31.5, view()->height() * 0.5 - 22.25);
  mouse(view(), QEvent::MouseMove, at, Qt::NoButton, Qt::NoButton);
  const Eigen::Vector3d world = w->coordinator()->plane().to_world(view()->view().screen_to_plane(view()->toScreen(at)));
  const float value = volume().sample(world, std::numeric_limits<float>::quiet_NaN());
  ASSERT_FALSE(std::isnan(value));
  const std::string text = w->statusPosition().toStdString();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(\(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\) mm\s+value ([-0-9.e+]+))"))) << text;
  EXPECT_NEAR(std::stod(m[1]), world.x(), 0.006);
  EXPECT_NEAR(std::stod(m[2]), world.y(), 0.006);
  EXPECT_NEAR(std::stod(m[3]), world.z(), 0.006);
  EXPECT_NEAR(std::stod(m[4]), value, 1e-3 * std::abs(value) + 1e-6);
  EXPECT_TRUE(w->statusPlane().contains("oblique")) << w->statusPlane().toStdString();
  QTest::keyClick(w.get(), Qt::Key_A);
  settle();
  EXPECT_TRUE(w->statusPlane().startsWith("axial")) << w->statusPlane().toStdString();
  QTest::keyClick(w.get(), Qt::Key_S);
  settle();
  EXPECT_TRUE(w->statusPlane().startsWith("sagittal")) << w->statusPlane().toStdString();
  // Outside the volume the intensity says so.
  view()->renderNow();
  mouse(view(), QEvent::MouseMove, QPointF(2, 2), Qt::NoButton, Qt::NoButton);
  const Eigen::Vector3d corner = w->coordinator()->plane().to_world(view()->view().screen_to_plane(view()->toScreen(QPointF(2, 2))));
  if (std::isnan(volume().sample(corner, std::numeric_limits<float>::quiet_NaN()))) {
    EXPECT_TRUE(w->statusPosition().contains("outside")) << w->statusPosition().toStdString();
  }
}

TEST_F(StudioView, TheFileMenuOpensSavesListsRecentFilesAndQuits) {
  QMenu* file = nullptr;
  for (QAction* a : w->menuBar()->actions())
    if (a->menu() && a->text().remove('&') == "File") file = a->menu();
  ASSERT_NE(file, nullptr);
  std::set<QString> names;
  QMenu* recent = nullptr;
  for (QAction* a : file->actions()) {
    names.insert(a->objectName());
    if (a->menu() && a->text().contains("Recent")) recent = a->menu();
  }
  for (const char* n : {"openImage", "openSession", "save", "saveAs", "quit"}) EXPECT_TRUE(names.count(n)) << n;
  ASSERT_NE(recent, nullptr);
  EXPECT_EQ(w->action("openImage")->shortcut(), QKeySequence(QKeySequence::Open));
  EXPECT_EQ(w->action("save")->shortcut(), QKeySequence(QKeySequence::Save));

  // Opening a file puts it first in Open Recent; choosing it there opens it again.
  open(48);
  ASSERT_FALSE(recent->actions().isEmpty());
  QAction* first = recent->actions().front();
  EXPECT_TRUE(first->text().contains(QFileInfo(QString::fromStdString(volume_path(48))).fileName())) << first->text().toStdString();
  open(64);
  EXPECT_TRUE(recent->actions().front()->text().contains("view-test-64")) << recent->actions().front()->text().toStdString();
  QAction* back = nullptr;
  for (QAction* a : recent->actions())
    if (a->text().contains("view-test-48")) back = a;
  ASSERT_NE(back, nullptr);
  back->trigger();
  ASSERT_TRUE(wait_loaded(*w));
  EXPECT_EQ(volume().grid.size[0], 48);

  // Save puts the image's relative path and checksum in the session.
  const QString session = run_path("menu-session.json");
  ASSERT_TRUE(w->saveSession(session));
  QFile f(session);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QString json = f.readAll();
  EXPECT_TRUE(json.contains("\"view-test-48.mha\"")) << json.toStdString();
  EXPECT_TRUE(json.contains(QString::fromStdString(io::sha256_file(volume_path(48)))));

  // Quit closes the window.
  w->action("quit")->trigger();
  settle();
  EXPECT_FALSE(w->isVisible());
}

TEST_F(StudioView, ImagesLoadOffTheGuiThreadWithAProgressBar) {
  open(48);
  const auto before = w->coordinator()->volume();
  const std::string big = volume_path(160);  // 160 x 154 x 148 floats, 14 MB
  QProgressBar* bar = w->statusBar()->findChild<QProgressBar*>();
  ASSERT_NE(bar, nullptr);
  int most = 0;
  QObject::connect(bar, &QProgressBar::valueChanged, bar, [&](int v) { most = std::max(most, v); });
  w->openImage(QString::fromStdString(big));
  // openImage() returned at once: the image is still loading, the old one is
  // still shown, and the progress bar is up.
  EXPECT_TRUE(w->isLoading());
  EXPECT_EQ(w->coordinator()->volume(), before);
  EXPECT_TRUE(bar->isVisible());
  EXPECT_FALSE(w->action("openImage")->isEnabled());  // one load at a time
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  EXPECT_FALSE(w->isLoading());
  EXPECT_FALSE(bar->isVisible());
  EXPECT_GT(most, 0);  // the reader reported progress along the way
  EXPECT_EQ(volume().grid.size[0], 160);
  EXPECT_TRUE(w->action("openImage")->isEnabled());
}

TEST_F(StudioView, OtherContoursAreMarkedFaintlyWhereTheyCrossThePlane) {
  open();
  const SlicePlane current = oblique(0.15, 0.1);
  const SlicePlane other = oblique(-0.6, 0.9);  // steep: the circle on it crosses `current`
  Contour c = circle_on(other, 0, 0, 9);
  w->sessionModel()->addContour(c);
  w->coordinator()->setPlane(current);
  view()->renderNow();
  const Contour& stored = w->sessionModel()->session().contours.front();
  ASSERT_FALSE(lies_on_plane(stored, current, 0.5));
  const auto xs = plane_crossings(stored, current);
  ASSERT_EQ(xs.size(), 2u);
  const Rgb colour = contour_color(stored.id);
  const QImage img = view()->grabFramebuffer();
  for (const auto& x : xs) {
    const Eigen::Vector2d s = view()->view().plane_to_screen(x);
    const QRgb p = img.pixel(static_cast<int>(s.x()), static_cast<int>(s.y()));
    // Tinted with the contour's colour over the grey image, not the full colour.
    const double r = qRed(p) / 255.0, g = qGreen(p) / 255.0, b = qBlue(p) / 255.0;
    EXPECT_GT(std::abs(r - g) + std::abs(g - b) + std::abs(r - b), 0.15) << "at (" << s.x() << ", " << s.y() << ")";
    const double dist_full = std::abs(r - colour[0]) + std::abs(g - colour[1]) + std::abs(b - colour[2]);
    EXPECT_GT(dist_full, 0.02) << "drawn at full strength";
  }
  // Hidden contours leave no marks.
  w->sessionModel()->setVisible(stored.id, false);
  view()->renderNow();
  const QImage hidden = view()->grabFramebuffer();
  for (const auto& x : xs) {
    const Eigen::Vector2d s = view()->view().plane_to_screen(x);
    const QRgb p = hidden.pixel(static_cast<int>(s.x()), static_cast<int>(s.y()));
    EXPECT_EQ(qRed(p), qGreen(p));
    EXPECT_EQ(qGreen(p), qBlue(p));
  }
}

TEST_F(StudioView, TheThreeDViewDrawsContoursAndHighlightsThoseOnTheCurrentPlane) {
  // One contour (no fitted surface in front of it: the live fit needs two).
  open();
  const SlicePlane pa = oblique(0.2, 0.1);
  const int id = w->sessionModel()->addContour(circle_on(pa, 2, -1, 10));
  VolumeViewWidget* v3 = w->volumeView();
  auto pixels = [&] {
    v3->renderNow();
    return count_colour(v3->grabFramebuffer(), contour_color(id));
  };
  w->coordinator()->setPlane(oblique(0.9, -0.9));  // not on it
  const int off = pixels();
  EXPECT_GT(off, 30);  // drawn as a coloured polyline
  w->coordinator()->setPlane(pa);
  const int on = pixels();
  EXPECT_GT(on, 1.5 * off) << "the contour on the current plane is drawn thicker";
  w->coordinator()->setPlane(oblique(0.9, -0.9));
  w->sessionModel()->select(id);  // selecting it moves the plane to it: highlighted again
  settle();
  EXPECT_TRUE(lies_on_plane(w->sessionModel()->session().contours[0], w->coordinator()->plane(), 1e-6));
  EXPECT_GT(pixels(), 1.5 * off);
  w->sessionModel()->setVisible(id, false);  // hidden: gone from the 3D view too
  EXPECT_LT(pixels(), 0.2 * off);
}

TEST_F(StudioView, TheContourListShowsEachContoursPlaneWhereTheNarrowPanelShowsIt) {
  open();
  const SlicePlane pa = oblique(0.3, 0.2);
  w->sessionModel()->addContour(circle_on(pa, 0, 0, 6));
  w->sessionModel()->addContour(circle_on(image_plane(volume().grid, Orientation::Axial, grid_center(volume().grid)), 0, 0, 5));
  settle();
  QTableWidget* t = w->panel()->table();
  ASSERT_EQ(t->rowCount(), 2);
  int plane_col = -1, points_col = -1;
  for (int c = 0; c < t->columnCount(); ++c) {
    if (t->horizontalHeaderItem(c)->text() == "Plane") plane_col = c;
    if (t->horizontalHeaderItem(c)->text() == "Points") points_col = c;
  }
  ASSERT_GE(plane_col, 0);
  EXPECT_LT(plane_col, points_col);  // before the less useful point count
  EXPECT_EQ(t->item(0, plane_col)->text(), "oblique");
  EXPECT_EQ(t->item(1, plane_col)->text(), "axial");
  // The full description (origin, normal) is the cell's tooltip, as describe_plane() gives it.
  const Session& s = w->sessionModel()->session();
  EXPECT_EQ(t->item(0, plane_col)->toolTip().toStdString(), describe_plane(&volume().grid, *s.contours[0].plane));
  // In the default 1400-px window the Plane column starts inside the visible part of the table.
  EXPECT_LT(t->columnViewportPosition(plane_col), t->viewport()->width());
}
