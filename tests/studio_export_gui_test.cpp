// GUI tests (label `gui`, under xvfb-run) of the studio's exports, imports
// and crash recovery: File > Export Mesh / Label Map / Screenshot, Import /
// Export 3D Slicer markups, the recovery copy, the restore offer after a
// SIGKILL, the unsaved-changes title and question, and a failed save. They
// call what the menu actions call once their dialogs are answered
// (ExportActions), check files with the project's readers and the
// `trusmesh` command line, and run trusmesh-studio as a process where a
// real kill is needed.
#include "app/studio/export_actions.h"
#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"
#include "app/studio/recovery.h"
#include "core/geometry/mesh_check.h"
#include "core/geometry/voxelize.h"
#include "io/image_io.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_json.h"
#include "support/cli_run.h"
#include "support/studio_fixture.h"
#include "vspring/deform.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <QAbstractButton>
#include <QApplication>
#include <QSpinBox>
#include <QMenu>
#include <QLineEdit>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <QWindow>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using trusmesh::testing::run_path;
using trusmesh::testing::settle;
using trusmesh::testing::wait_loaded;

QString tmp_path(const QString& name) { return run_path(name); }

// A volume with a tilted direction matrix, anisotropic spacing and a
// non-zero origin (a label map must keep all three).
trusmesh::testing::TestVolumeSpec export_volume_spec() {
  trusmesh::testing::TestVolumeSpec spec;  // the default geometry
  spec.base = 110;
  spec.amplitude = 60;
  spec.fi = 0.2f;
  spec.fj = 0.15f;
  spec.slope_k = 1.0f;
  spec.noise = 20;
  spec.seed = 5;
  return spec;
}
Volume test_volume() { return trusmesh::testing::make_test_volume(export_volume_spec()); }

const std::string& test_volume_path() {
  static const std::string path = trusmesh::testing::test_volume_file("export-volume.mha", export_volume_spec());
  return path;
}

Eigen::Vector3d volume_centre(const VoxelGrid& g) {
  return g.world((g.size[0] - 1) / 2.0, (g.size[1] - 1) / 2.0, (g.size[2] - 1) / 2.0);
}

// Cuts of an ellipsoid (semi-axes `axes` mm along world x, y, z, centred at
// `c`) by planes through its centre: exact points of the boundary, as a
// careful user would draw them. `fraction` < 1 gives a partial (open) stroke.
Contour ellipsoid_cut(const Eigen::Vector3d& c, const Eigen::Vector3d& axes, Eigen::Vector3d normal, double fraction = 1.0,
                      double phase = 0.0) {
  normal.normalize();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  Contour out;
  out.closed = fraction >= 1.0;
  const int n = 72;
  const int m = out.closed ? n : static_cast<int>(n * fraction) + 1;
  for (int i = 0; i < m; ++i) {
    const double t = phase + 2 * M_PI * i / n;
    const Eigen::Vector3d d = std::cos(t) * u + std::sin(t) * v;
    const double r = 1.0 / d.cwiseQuotient(axes).norm();
    out.points.push_back(c + r * d);
  }
  out.plane = Plane{c, normal};
  return out;
}

// Five strokes on five differently oriented planes around the volume's centre.
std::vector<Contour> ellipsoid_contours(const VoxelGrid& g) {
  const Eigen::Vector3d c = volume_centre(g), axes(9, 7, 6);
  return {ellipsoid_cut(c, axes, {0, 0, 1}), ellipsoid_cut(c, axes, {1, 0, 0}), ellipsoid_cut(c, axes, {0, 1, 0}),
          ellipsoid_cut(c, axes, {1, 1, 0.3}, 0.7, 0.4), ellipsoid_cut(c, axes, {-0.4, 1, 1}, 1.0, 1.0)};
}

/// Waits for an export started on `w` and returns (ok, message).
std::pair<bool, QString> wait_export(MainWindow& w, QSignalSpy& spy, int ms = 180000) {
  if (spy.isEmpty() && !spy.wait(ms)) return {false, "timed out"};
  const QList<QVariant> args = spy.takeFirst();
  return {args.at(0).toBool(), args.at(1).toString()};
}

QMessageBox* visible_box(const QString& object_name) {
  for (QWidget* top : QApplication::topLevelWidgets())
    if (auto* box = qobject_cast<QMessageBox*>(top); box && box->isVisible() && box->objectName() == object_name) return box;
  return nullptr;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

using CliRun = trusmesh::testing::CliResult;
/// `trusmesh ARGS...` (tests/support/cli_run.h).
CliRun run_cli(const QStringList& args) {
  std::vector<std::string> a;
  for (const QString& s : args) a.push_back(s.toStdString());
  return trusmesh::testing::run_trusmesh(a, run_path(QString()).toStdString());
}

std::string phantom_session() { return std::string(TRUSMESH_SOURCE_DIR) + "/data/synthetic/phantom/session.json"; }

class StudioExport : public trusmesh::testing::StudioTest {
 protected:
  void SetUp() override { show_window(QSize(1300, 850)); }
  void open_test_volume() { open_image(test_volume_path(), 50); }
  ExportActions* ex() { return w->exportActions(); }
};

}  // namespace

// (The parts without Qt — refusal rules, RAS, the jobs — are tested headless in export_jobs_test.)

// ---- mesh export ---------------------------------------------------------------------------

TEST_F(StudioExport, StlFromTheStudioPassesTrusmeshCheckAndIsTheFitOfTheCommandLine) {
  if (!std::filesystem::exists(phantom_session())) GTEST_SKIP() << phantom_session() << " is absent";
  w->openSession(QString::fromStdString(phantom_session()));
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  ASSERT_GE(w->sessionModel()->session().contours.size(), 10u);
  ASSERT_NE(w->action("exportMesh"), nullptr);  // in the File menu

  QSignalSpy spy(ex(), &ExportActions::finished);
  const QString stl = tmp_path("studio-prostate.stl");
  MeshExportOptions lps;
  lps.levels = 1;
  ASSERT_TRUE(ex()->exportMesh(stl, lps)) << ex()->lastMessage().toStdString();
  EXPECT_TRUE(ex()->isBusy());  // the fit runs in a worker; the window is live meanwhile
  auto [ok, message] = wait_export(*w, spy);
  ASSERT_TRUE(ok) << message.toStdString();
  EXPECT_TRUE(message.contains("watertight"));

  const CliRun check = run_cli({"check", stl});
  EXPECT_EQ(check.code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("valid: yes"), std::string::npos) << check.out;
  EXPECT_EQ(io::read_mesh_space(stl.toStdString()), io::Space::LPS);

  // The same surface as `trusmesh fit --levels 1` on the session (OBJ: doubles, exact).
  const QString obj = tmp_path("studio-prostate.obj"), cli_obj = tmp_path("cli-prostate.obj");
  ASSERT_TRUE(ex()->exportMesh(obj, lps));
  ASSERT_TRUE(wait_export(*w, spy).first) << ex()->lastMessage().toStdString();
  const CliRun fit = run_cli({"fit", QString::fromStdString(phantom_session()), "-o", cli_obj, "--levels", "1"});
  ASSERT_EQ(fit.code, 0) << fit.err;
  const vspring::TriMesh mine = io::read_mesh(obj.toStdString()), theirs = io::read_mesh(cli_obj.toStdString());
  ASSERT_EQ(mine.V.rows(), theirs.V.rows());
  ASSERT_EQ(mine.F.rows(), theirs.F.rows());
  EXPECT_LT((mine.V - theirs.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(mine.F, theirs.F);
  EXPECT_EQ(mine.F.rows(), 2 * 6 * 8 * 8 * 4);  // resolution 8, one level, quads as two triangles each

  // Once the live fit is done, an export at its level writes its surface: the same one.
  ASSERT_EQ(w->sessionModel()->session().fit.levels, 1);
  ASSERT_TRUE(w->liveFit()->waitForFit(180000));
  const QString live_obj = tmp_path("studio-live.obj");
  ASSERT_TRUE(ex()->exportMesh(live_obj, lps));
  auto [live_ok, live_message] = wait_export(*w, spy);
  ASSERT_TRUE(live_ok) << live_message.toStdString();
  EXPECT_TRUE(live_message.contains("live fit")) << live_message.toStdString();
  const vspring::TriMesh live = io::read_mesh(live_obj.toStdString());
  ASSERT_EQ(live.V.rows(), theirs.V.rows());
  EXPECT_LT((live.V - theirs.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(live.F, theirs.F);

  // RAS for 3D Slicer: stated in the file, x and y negated, still valid.
  MeshExportOptions ras = lps;
  ras.space = io::Space::RAS;
  const QString obj_ras = tmp_path("studio-prostate-ras.obj"), stl_ras = tmp_path("studio-prostate-ras.stl");
  ASSERT_TRUE(ex()->exportMesh(obj_ras, ras));
  ASSERT_TRUE(wait_export(*w, spy).first);
  ASSERT_TRUE(ex()->exportMesh(stl_ras, ras));
  ASSERT_TRUE(wait_export(*w, spy).first);
  EXPECT_EQ(io::read_mesh_space(obj_ras.toStdString()), io::Space::RAS);
  EXPECT_EQ(io::read_mesh_space(stl_ras.toStdString()), io::Space::RAS);
  const vspring::TriMesh r = io::read_mesh(obj_ras.toStdString());
  ASSERT_EQ(r.V.rows(), mine.V.rows());
  EXPECT_EQ(r.V.col(0), -mine.V.col(0));
  EXPECT_EQ(r.V.col(1), -mine.V.col(1));
  EXPECT_EQ(r.V.col(2), mine.V.col(2));
  EXPECT_EQ(run_cli({"check", stl_ras}).code, 0);

  // Another level, other formats.
  MeshExportOptions coarse;
  coarse.levels = 0;
  for (const char* name : {"l0.ply", "l0.vtp"}) {
    const QString p = tmp_path(name);
    ASSERT_TRUE(ex()->exportMesh(p, coarse));
    ASSERT_TRUE(wait_export(*w, spy).first) << ex()->lastMessage().toStdString();
    const vspring::TriMesh m = io::read_mesh(p.toStdString());
    EXPECT_EQ(m.F.rows(), 2 * 6 * 8 * 8) << name;
    EXPECT_TRUE(check_mesh(m).ok()) << name;
  }
}

TEST_F(StudioExport, ARefusedExportShowsWhyAndWritesNothing) {
  open_test_volume();
  ASSERT_TRUE(w->sessionModel()->session().contours.empty());
  QSignalSpy spy(ex(), &ExportActions::finished);

  // No contours: refused with the reason, in a dialog; no file appears.
  const QString fresh = tmp_path("refused.stl");
  ASSERT_TRUE(ex()->exportMesh(fresh, MeshExportOptions{}));
  auto [ok, message] = wait_export(*w, spy);
  settle();
  EXPECT_FALSE(ok);
  EXPECT_TRUE(message.contains("at least 2 contours")) << message.toStdString();
  EXPECT_TRUE(message.contains(fresh)) << message.toStdString();
  QMessageBox* box = visible_box("exportError");
  ASSERT_NE(box, nullptr);
  EXPECT_TRUE(box->text().contains("at least 2 contours"));
  box->done(0);
  EXPECT_FALSE(QFileInfo::exists(fresh));

  // An existing file is left byte for byte; so for all contours on one plane.
  const QString existing = tmp_path("existing.obj");
  {
    QFile f(existing);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("# a previous export\n");
  }
  const std::string before = file_bytes(existing.toStdString());
  const Eigen::Vector3d c = volume_centre(w->coordinator()->volume()->grid);
  w->sessionModel()->addContour(ellipsoid_cut(c, {9, 7, 6}, {0, 0, 1}));
  Contour smaller = ellipsoid_cut(c, {5, 4, 6}, {0, 0, 1});
  w->sessionModel()->addContour(smaller);
  ASSERT_TRUE(ex()->exportMesh(existing, MeshExportOptions{}));
  auto [ok2, message2] = wait_export(*w, spy);
  EXPECT_FALSE(ok2);
  EXPECT_TRUE(message2.contains("one plane")) << message2.toStdString();
  EXPECT_EQ(file_bytes(existing.toStdString()), before);

  // Refused at once: an unknown format, a missing folder (nothing starts).
  EXPECT_FALSE(ex()->exportMesh(tmp_path("surface.xyz"), MeshExportOptions{}));
  EXPECT_TRUE(ex()->lastMessage().contains("unsupported mesh format")) << ex()->lastMessage().toStdString();
  EXPECT_FALSE(ex()->exportMesh(tmp_path("no/such/folder/surface.stl"), MeshExportOptions{}));
  EXPECT_FALSE(ex()->isBusy());
  EXPECT_FALSE(QFileInfo::exists(tmp_path("surface.xyz")));
  EXPECT_EQ(spy.count(), 0);
}

TEST_F(StudioExport, FileMenuExportMeshDialogWritesTheChosenFileLevelAndSpace) {
  open_test_volume();
  for (Contour& c : ellipsoid_contours(w->coordinator()->volume()->grid)) w->sessionModel()->addContour(c);
  // The actions are in the File menu, with Quit.
  for (const char* name : {"exportMesh", "exportLabelMap", "screenshot2D", "screenshot3D", "importMarkups", "exportMarkups"}) {
    QAction* a = w->action(name);
    ASSERT_NE(a, nullptr) << name;
    QMenu* menu = nullptr;
    for (QWidget* wid : a->associatedWidgets())
      if (auto* m = qobject_cast<QMenu*>(wid)) menu = m;
    ASSERT_NE(menu, nullptr) << name;
    EXPECT_TRUE(menu->actions().contains(w->action("quit"))) << name;
  }
  // Answer the dialog as a user would: a file name, level 0, RAS.
  const QString path = tmp_path("from-dialog.ply");
  bool answered = false;
  QTimer::singleShot(300, [&] {
    auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget());
    if (!dialog || dialog->objectName() != "meshExportDialog") return;
    dialog->findChild<QLineEdit*>("path")->setText(path);
    dialog->findChild<QSpinBox*>("levels")->setValue(0);
    dialog->findChild<QComboBox*>("space")->setCurrentIndex(1);
    answered = true;
    dialog->accept();
  });
  QSignalSpy spy(ex(), &ExportActions::finished);
  w->action("exportMesh")->trigger();
  ASSERT_TRUE(answered) << "no export dialog";
  auto [ok, message] = wait_export(*w, spy);
  ASSERT_TRUE(ok) << message.toStdString();
  EXPECT_EQ(io::read_mesh_space(path.toStdString()), io::Space::RAS);
  const vspring::TriMesh m = io::read_mesh(path.toStdString());
  EXPECT_EQ(m.F.rows(), 2 * 6 * 8 * 8);  // level 0
  EXPECT_TRUE(check_mesh(m).ok());
  // RAS: the surface sits around the contours with x and y negated.
  const Eigen::Vector3d c = volume_centre(w->coordinator()->volume()->grid);
  const Eigen::Vector3d mean = m.V.colwise().mean().transpose();
  EXPECT_LT((mean - Eigen::Vector3d(-c.x(), -c.y(), c.z())).norm(), 1.0) << mean.transpose();
}

// ---- label map --------------------------------------------------------------------------

TEST_F(StudioExport, LabelMapHasTheImageGeometryAndTheVoxelsOfTheSurface) {
  open_test_volume();
  const Volume& image = *w->coordinator()->volume();
  for (Contour& c : ellipsoid_contours(image.grid)) w->sessionModel()->addContour(c);
  const Session session = w->sessionModel()->session();

  // What the label map must hold: the session's fit voxelised on the image's grid.
  const vspring::FitResult fit = vspring::fit_contours(to_fit_input(session), session.fit);
  ASSERT_TRUE(check_mesh(fit.mesh).ok());
  const std::vector<std::uint8_t> expected = voxelize(vspring::triangulate(fit.mesh), image.grid);
  const long inside = static_cast<long>(std::count(expected.begin(), expected.end(), std::uint8_t(1)));
  ASSERT_GT(inside, 1000);

  QSignalSpy spy(ex(), &ExportActions::finished);
  for (const auto& [name, tol] : {std::pair{"label.nrrd", 1e-9}, std::pair{"label.nii.gz", 2e-5}, std::pair{"label.nii", 2e-5}}) {
    SCOPED_TRACE(name);
    const QString path = tmp_path(name);
    ASSERT_TRUE(ex()->exportLabelMap(path)) << ex()->lastMessage().toStdString();
    auto [ok, message] = wait_export(*w, spy);
    ASSERT_TRUE(ok) << message.toStdString();
    const Volume back = io::read_image(path.toStdString());
    EXPECT_EQ(back.grid.size, image.grid.size);
    EXPECT_LT((back.grid.origin - image.grid.origin).cwiseAbs().maxCoeff(), tol * 100);  // mm (~40 mm from 0)
    EXPECT_LT((back.grid.spacing - image.grid.spacing).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((back.grid.direction - image.grid.direction).cwiseAbs().maxCoeff(), tol);
    EXPECT_EQ(back.file_type, PixelType::UInt8);
    ASSERT_EQ(back.data.size(), expected.size());
    long differ = 0, ones = 0;
    for (size_t i = 0; i < expected.size(); ++i) {
      differ += back.data[i] != static_cast<float>(expected[i]);
      ones += back.data[i] == 1.0f;
    }
    EXPECT_EQ(differ, 0);
    EXPECT_EQ(ones, inside);
    // And the voxels are the volume the surface encloses, to the voxels' resolution.
    const double voxel_ml = image.grid.spacing.prod() / 1000.0;
    EXPECT_NEAR(ones * voxel_ml, check_mesh(fit.mesh).stats.volume_ml(), 0.03 * check_mesh(fit.mesh).stats.volume_ml());
  }
  // Not a label map format: refused before anything runs.
  EXPECT_FALSE(ex()->exportLabelMap(tmp_path("label.stl")));
  EXPECT_FALSE(QFileInfo::exists(tmp_path("label.stl")));
}

// ---- screenshots -----------------------------------------------------------------------

TEST_F(StudioExport, ScreenshotOfEitherViewIsAPngOfWhatItShows) {
  open_test_volume();
  for (Contour& c : ellipsoid_contours(w->coordinator()->volume()->grid)) w->sessionModel()->addContour(c);
  settle();
  for (auto [view, widget] : {std::pair{ExportActions::View::Slice2D, static_cast<QOpenGLWidget*>(w->sliceView())},
                              std::pair{ExportActions::View::Volume3D, static_cast<QOpenGLWidget*>(w->volumeView())}}) {
    const QString path = tmp_path(view == ExportActions::View::Slice2D ? "shot2d.png" : "shot3d.png");
    ASSERT_TRUE(ex()->saveScreenshot(view, path)) << ex()->lastMessage().toStdString();
    QImage img(path, "PNG");
    ASSERT_FALSE(img.isNull());
    const QImage fb = widget->grabFramebuffer();
    EXPECT_EQ(img.size(), fb.size());
    std::set<QRgb> colours;
    for (int y = 0; y < img.height(); y += 3)
      for (int x = 0; x < img.width(); x += 3) colours.insert(img.pixel(x, y));
    EXPECT_GT(colours.size(), 100u);
  }
  EXPECT_FALSE(ex()->saveScreenshot(ExportActions::View::Slice2D, tmp_path("missing/shot.png")));
  EXPECT_NE(visible_box("exportError"), nullptr);
}

// ---- 3D Slicer markups ---------------------------------------------------------------------

namespace {
// A file as 3D Slicer 5 writes it: RAS, one closed and one open curve, the
// control-point fields Slicer writes.
std::string slicer_markups(const std::vector<std::vector<Eigen::Vector3d>>& curves_ras, const std::vector<bool>& closed) {
  std::string s = "{\n\"@schema\": \"https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/"
                  "Resources/Schema/markups-schema-v1.0.3.json#\",\n\"markups\": [";
  char buf[256];
  for (size_t c = 0; c < curves_ras.size(); ++c) {
    s += c ? ",\n" : "\n";
    s += std::string("{\"type\": \"") + (closed[c] ? "ClosedCurve" : "Curve") +
         "\", \"coordinateSystem\": \"RAS\", \"coordinateUnits\": \"mm\", \"locked\": false, "
         "\"fixedNumberOfControlPoints\": false, \"labelFormat\": \"%N-%d\", \"lastUsedControlPointNumber\": " +
         std::to_string(curves_ras[c].size()) + ", \"controlPoints\": [";
    for (size_t k = 0; k < curves_ras[c].size(); ++k) {
      const Eigen::Vector3d& p = curves_ras[c][k];
      std::snprintf(buf, sizeof buf,
                    "%s\n {\"id\": \"%zu\", \"label\": \"CC-%zu\", \"description\": \"\", \"associatedNodeID\": \"\", "
                    "\"position\": [%.17g, %.17g, %.17g], ",
                    k ? "," : "", k + 1, k + 1, p.x(), p.y(), p.z());
      s += buf;
      s += "\"orientation\": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0], \"selected\": true, \"locked\": false, "
           "\"visibility\": true, \"positionStatus\": \"defined\"}";
    }
    s += "], \"measurements\": [], \"display\": {\"visibility\": true, \"opacity\": 1.0, \"color\": [0.4, 1.0, 1.0]}}";
  }
  return s + "\n]\n}\n";
}
}  // namespace

TEST_F(StudioExport, SlicerMarkupsInSessionOutMarkupsBackWithEqualCoordinates) {
  open_test_volume();
  const auto contours = ellipsoid_contours(w->coordinator()->volume()->grid);
  std::vector<std::vector<Eigen::Vector3d>> ras;
  std::vector<bool> closed;
  for (int i : {0, 3}) {  // a full loop and a partial stroke
    std::vector<Eigen::Vector3d> pts;
    for (const auto& p : contours[static_cast<size_t>(i)].points) pts.emplace_back(-p.x(), -p.y(), p.z());
    ras.push_back(pts);
    closed.push_back(contours[static_cast<size_t>(i)].closed);
  }
  const QString in = tmp_path("from-slicer.mrk.json");
  {
    std::ofstream f(in.toStdString());
    f << slicer_markups(ras, closed);
  }

  // File > Import Markups: two contours, world LPS = RAS with x, y negated; one undo step.
  ASSERT_TRUE(ex()->importMarkups(in)) << ex()->lastMessage().toStdString();
  const Session& s = w->sessionModel()->session();
  ASSERT_EQ(s.contours.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(s.contours[c].closed, closed[c]);
    ASSERT_EQ(s.contours[c].points.size(), ras[c].size());
    for (size_t k = 0; k < ras[c].size(); ++k)
      EXPECT_EQ(s.contours[c].points[k], Eigen::Vector3d(-ras[c][k].x(), -ras[c][k].y(), ras[c][k].z()));
  }
  EXPECT_TRUE(w->sessionModel()->dirty());
  w->sessionModel()->undo();
  EXPECT_TRUE(w->sessionModel()->session().contours.empty());
  w->sessionModel()->redo();
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 2u);

  // Session out, reopened in a fresh window, markups back out in RAS: the same numbers.
  const QString session_path = tmp_path("from-slicer-session.json");
  ASSERT_TRUE(w->saveSession(session_path));
  MainWindow again;
  again.setConfirmDiscard(false);
  again.show();
  again.openSession(session_path);
  ASSERT_TRUE(wait_loaded(again)) << again.lastError().toStdString();
  ASSERT_EQ(again.sessionModel()->session().contours.size(), 2u);
  const QString out = tmp_path("back-to-slicer.mrk.json");
  ASSERT_TRUE(again.exportActions()->exportMarkups(out, io::Space::RAS)) << again.exportActions()->lastMessage().toStdString();
  const nlohmann::json j = nlohmann::json::parse(file_bytes(out.toStdString()));
  ASSERT_EQ(j.at("markups").size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const nlohmann::json& m = j.at("markups")[c];
    EXPECT_EQ(m.at("coordinateSystem"), "RAS");
    EXPECT_EQ(m.at("type"), closed[c] ? "ClosedCurve" : "Curve");
    const nlohmann::json& cps = m.at("controlPoints");
    ASSERT_EQ(cps.size(), ras[c].size());
    for (size_t k = 0; k < ras[c].size(); ++k)
      for (int a = 0; a < 3; ++a) EXPECT_EQ(cps[k].at("position")[a].get<double>(), ras[c][k][a]) << c << " " << k;
  }
  // LPS too, read back with the markups reader: bit-identical to the session.
  const QString out_lps = tmp_path("back-lps.mrk.json");
  ASSERT_TRUE(again.exportActions()->exportMarkups(out_lps, io::Space::LPS));
  const Session lps = io::read_markups(out_lps.toStdString());
  ASSERT_EQ(lps.contours.size(), 2u);
  for (size_t c = 0; c < 2; ++c) EXPECT_EQ(lps.contours[c].points, again.sessionModel()->session().contours[c].points);

  // A bad file: the message names it, the session stays as it was.
  const QString bad = tmp_path("bad.mrk.json");
  {
    std::ofstream f(bad.toStdString());
    f << "{\"markups\": [{\"type\": \"Curve\", \"coordinateSystem\": \"XYZ\", \"controlPoints\": []}]}";
  }
  EXPECT_FALSE(ex()->importMarkups(bad));
  EXPECT_TRUE(ex()->lastMessage().contains(bad)) << ex()->lastMessage().toStdString();
  EXPECT_NE(visible_box("exportError"), nullptr);
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 2u);
}

// ---- recovery, title, quit, failed save ------------------------------------------------------

namespace {
Session read_recovery(const QString& path, qint64* pid = nullptr) {
  Session s = io::read_session(path.toStdString());
  if (pid) {
    *pid = -1;
    const auto it = s.extra.find("recovery");
    if (it != s.extra.end()) *pid = nlohmann::json::parse(it->second).at("pid").get<qint64>();
  }
  return s;
}
}  // namespace

TEST_F(StudioExport, EachChangeWritesARecoveryCopyTheTitleShowsItAndASaveRemovesIt) {
  open_test_volume();
  const QString file = w->recovery()->currentFile();
  EXPECT_TRUE(file.startsWith(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/recovery/"))
      << file.toStdString();
  EXPECT_FALSE(QFileInfo::exists(file));
  EXPECT_FALSE(w->windowHandle()->title().contains('*')) << w->windowHandle()->title().toStdString();

  const auto contours = ellipsoid_contours(w->coordinator()->volume()->grid);
  w->sessionModel()->addContour(contours[0]);
  settle();
  ASSERT_TRUE(QFileInfo::exists(file));
  qint64 pid = 0;
  EXPECT_EQ(read_recovery(file, &pid).contours.size(), 1u);
  EXPECT_EQ(pid, QCoreApplication::applicationPid());
  EXPECT_TRUE(w->windowHandle()->title().contains('*')) << w->windowHandle()->title().toStdString();
  // The copy names the image: opened as a session it would find it.
  const Session copy = read_recovery(file);
  ASSERT_TRUE(copy.image.has_value());
  EXPECT_EQ(copy.image->sha256, w->imageSha256().toStdString());

  w->sessionModel()->addContour(contours[1]);
  settle();
  EXPECT_EQ(read_recovery(file).contours.size(), 2u);
  w->sessionModel()->undo();
  settle();
  EXPECT_EQ(read_recovery(file).contours.size(), 1u);
  // No temporary files are left beside it.
  for (const QString& name : QDir(QFileInfo(file).absolutePath()).entryList(QDir::Files | QDir::Hidden))
    EXPECT_FALSE(name.contains(".tmp")) << name.toStdString();

  // Save: the copy goes, the title loses its mark; Save As keys it to the session.
  const QString saved = tmp_path("recovery-saved.json");
  ASSERT_TRUE(w->saveSession(saved));
  settle();
  EXPECT_FALSE(QFileInfo::exists(file));
  EXPECT_FALSE(w->windowHandle()->title().contains('*'));
  w->sessionModel()->addContour(contours[2]);
  settle();
  const QString keyed = w->recovery()->currentFile();
  EXPECT_NE(keyed, file);
  EXPECT_TRUE(QFileInfo::exists(keyed));
  EXPECT_TRUE(QFileInfo(keyed).fileName().startsWith("recovery-saved-")) << keyed.toStdString();
  // A normal end (the window closed and destroyed) removes it.
  w.reset();
  EXPECT_FALSE(QFileInfo::exists(keyed));
}

TEST_F(StudioExport, QuittingWithUnsavedChangesAsks) {
  open_test_volume();
  w->setConfirmDiscard(true);
  w->sessionModel()->addContour(ellipsoid_contours(w->coordinator()->volume()->grid)[0]);
  QString asked;
  auto answer = [&](QMessageBox::StandardButton b) {
    QTimer::singleShot(200, [&asked, b] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (!box) return;
      asked = box->text();
      box->button(b)->click();
    });
  };
  answer(QMessageBox::Cancel);
  EXPECT_FALSE(w->close());
  EXPECT_TRUE(asked.contains("unsaved")) << asked.toStdString();
  EXPECT_TRUE(w->isVisible());
  EXPECT_EQ(w->sessionModel()->session().contours.size(), 1u);
  asked.clear();
  answer(QMessageBox::Discard);
  EXPECT_TRUE(w->close());
  EXPECT_FALSE(asked.isEmpty());
  // Without changes it closes without asking.
  MainWindow clean;
  clean.setConfirmDiscard(true);
  clean.show();
  EXPECT_TRUE(clean.close());
}

TEST_F(StudioExport, AFailedSaveLeavesTheExistingFileAsItWas) {
  open_test_volume();
  w->sessionModel()->addContour(ellipsoid_contours(w->coordinator()->volume()->grid)[0]);
  const QString path = tmp_path("kept-session.json");
  ASSERT_TRUE(w->saveSession(path));
  const std::string before = file_bytes(path.toStdString());
  Contour broken;  // a coordinate that cannot be written
  broken.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(std::nan(""), 1, 2)};
  w->sessionModel()->addContour(broken);
  EXPECT_FALSE(w->saveSession(path));
  settle();
  EXPECT_EQ(file_bytes(path.toStdString()), before);
  EXPECT_TRUE(w->sessionModel()->dirty());
  EXPECT_TRUE(w->lastError().contains("finite")) << w->lastError().toStdString();
  EXPECT_TRUE(w->lastError().contains(path)) << w->lastError().toStdString();
}

TEST_F(StudioExport, ACopyLeftByADeadStudioIsOfferedAndCanBeDiscardedOneOfALiveOneIsNot) {
  const QString image = QString::fromStdString(test_volume_path());
  const QString file = recovery_file(w->recovery()->folder(), recovery_key({}, image));
  QDir().mkpath(w->recovery()->folder());
  // A process that has ended (and been reaped): its PID is free.
  QProcess gone;
  gone.start("sleep", {"30"});
  ASSERT_TRUE(gone.waitForStarted(10000));
  const qint64 dead = gone.processId();
  ASSERT_GT(dead, 0);
  gone.kill();
  ASSERT_TRUE(gone.waitForFinished(10000));
  auto write_copy = [&](qint64 pid, bool with_display = false) {
    Session s;
    s.contours.push_back(ellipsoid_contours(test_volume().grid)[1]);
    s.contours.back().id = 7;
    if (with_display) {  // window/level and the speckle filter come back with the copy
      s.display = Display{};
      s.display->window = 100;
      s.display->level = 40;
      s.display->speckle = "median";
    }
    s.extra["recovery"] = "{\"pid\":" + std::to_string(pid) + "}";
    io::write_session(file.toStdString(), s);
  };

  // A live writer (this process): not offered, left alone.
  write_copy(QCoreApplication::applicationPid());
  QSignalSpy offered(w->recovery(), &Recovery::offered);
  open_test_volume();
  EXPECT_EQ(offered.count(), 0);
  EXPECT_TRUE(QFileInfo::exists(file));
  EXPECT_TRUE(w->sessionModel()->session().contours.empty());

  // A dead writer, answered "discard": kept aside, the session untouched.
  write_copy(dead);
  w->recovery()->setAnswer(Recovery::Answer::Discard);
  open_test_volume();
  EXPECT_EQ(offered.count(), 1);
  EXPECT_FALSE(QFileInfo::exists(file));
  QString aside = file;
  aside.replace(".recovery.json", ".discarded.json");
  EXPECT_TRUE(QFileInfo::exists(aside));
  EXPECT_TRUE(w->sessionModel()->session().contours.empty());

  // A dead writer, answered "restore": the contour is back, unsaved, with
  // the copy's window/level and speckle filter.
  write_copy(dead, true);
  w->recovery()->setAnswer(Recovery::Answer::Restore);
  open_test_volume();
  ASSERT_EQ(w->sessionModel()->session().contours.size(), 1u);
  EXPECT_EQ(w->sessionModel()->session().contours[0].id, 7);
  EXPECT_TRUE(w->sessionModel()->dirty());
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::median);
  EXPECT_DOUBLE_EQ(w->coordinator()->windowLevel().window, 100);
  EXPECT_DOUBLE_EQ(w->coordinator()->windowLevel().level, 40);
  qint64 pid = 0;
  read_recovery(file, &pid);
  EXPECT_EQ(pid, QCoreApplication::applicationPid());  // the copy is this window's now
  // ... and the copy it writes at the next change keeps the filter.
  w->sessionModel()->addContour(ellipsoid_contours(test_volume().grid)[0]);
  settle();
  const Session written = io::read_session(file.toStdString());
  ASSERT_TRUE(written.display && written.display->speckle);
  EXPECT_EQ(*written.display->speckle, "median");

}

TEST(StudioRecovery, AStudioKilledAfterTwoContoursIsRestoredWithBothOnTheNextStart) {
  // Its own data and settings folders, so that the recovery copy is found where the studio puts it.
  QTemporaryDir home;
  ASSERT_TRUE(home.isValid());
  const QString folder = home.filePath("data/trusmesh/trusmesh-studio/recovery");  // AppDataLocation/recovery
  const QString image = QString::fromStdString(test_volume_path());

  // Two contours as a markups file (RAS, as from Slicer), imported at start
  // through the same code path as File > Import Markups.
  Session two;
  const auto contours = ellipsoid_contours(test_volume().grid);
  two.contours = {contours[0], contours[3]};
  two.contours[0].id = 1;
  two.contours[1].id = 2;
  const QString markups = home.filePath("two.mrk.json");
  io::write_markups(markups.toStdString(), two, io::Space::RAS);
  const Session expected = io::read_markups(markups.toStdString());

  QProcess studio;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_DATA_HOME", home.filePath("data"));
  env.insert("XDG_CONFIG_HOME", home.filePath("config"));
  studio.setProcessEnvironment(env);
  studio.setProcessChannelMode(QProcess::ForwardedChannels);
  studio.start(TRUSMESH_STUDIO, {image, "--import-markups", markups, "--size", "1000x700"});
  ASSERT_TRUE(studio.waitForStarted(30000));

  // Wait for the recovery copy with both contours (atomic writes: never a partial file).
  QString copy;
  for (int t = 0; t < 1200 && copy.isEmpty(); ++t) {
    QTest::qWait(100);
    ASSERT_EQ(studio.state(), QProcess::Running) << "the studio ended early";
    for (const QString& name : QDir(folder).entryList({"*.recovery.json"}, QDir::Files)) {
      try {
        if (read_recovery(QDir(folder).filePath(name)).contours.size() == 2) copy = QDir(folder).filePath(name);
      } catch (const std::exception&) {
      }
    }
  }
  ASSERT_FALSE(copy.isEmpty()) << "no recovery copy with 2 contours in " << folder.toStdString();
  studio.kill();  // SIGKILL: no cleanup runs
  ASSERT_TRUE(studio.waitForFinished(30000));
  EXPECT_EQ(studio.exitStatus(), QProcess::CrashExit);
  ASSERT_TRUE(QFileInfo::exists(copy));

  // The next start (here: a window of the studio in this process, looking in
  // that folder) opens the same image and asks; the user restores.
  MainWindow next;
  next.setConfirmDiscard(false);
  next.recovery()->setFolder(folder);
  EXPECT_EQ(next.recovery()->answer(), Recovery::Answer::Ask);
  next.resize(1000, 700);
  next.show();
  QSignalSpy restored(next.recovery(), &Recovery::restored);
  next.openImage(image);
  ASSERT_TRUE(wait_loaded(next)) << next.lastError().toStdString();
  settle();
  EXPECT_EQ(next.recovery()->currentFile(), copy);
  QMessageBox* box = visible_box("recoveryDialog");
  ASSERT_NE(box, nullptr) << "no restore offer";
  EXPECT_TRUE(box->text().contains("2 contour(s)")) << box->text().toStdString();
  EXPECT_TRUE(next.recovery()->offerPending());
  box->findChild<QPushButton*>("restore")->click();
  settle();
  ASSERT_EQ(restored.count(), 1);

  const Session& back = next.sessionModel()->session();
  ASSERT_EQ(back.contours.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(back.contours[c].closed, expected.contours[c].closed);
    EXPECT_EQ(back.contours[c].points, expected.contours[c].points);  // bit for bit
  }
  EXPECT_TRUE(next.sessionModel()->dirty());
  EXPECT_TRUE(next.windowHandle()->title().contains('*'));
  EXPECT_TRUE(QFileInfo::exists(copy));  // kept (now this window's) until saved
}
