// GUI tests of the studio's live fit (label `gui`: under xvfb-run with Mesa's
// llvmpipe, see scripts/test.sh): contours drawn by mouse drags on three
// planes give a watertight surface whose volume in the Fit panel equals
// `trusmesh fit` on the saved session; undo/redo of contours and of fit
// settings re-fit; "next plane" (N) crosses the least-supported region; the
// surface's outline in the 2D view lies where the mesh cuts the plane; the
// contour uncertainty is edited (and undone) in the Fit panel; a displaced
// contour's conflict is listed, and clicking it selects both contours, goes
// to the down-weighted one's plane and marks the stretch in dashed red.
#include "app/studio/panels/contour_panel.h"
#include "app/studio/panels/fit_panel.h"
#include "app/studio/fit/fit_worker.h"
#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"
#include "app/studio/recovery.h"
#include "app/studio/views/render_setup.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/views/volume_view_widget.h"
#include "core/session/contour_list.h"
#include "core/assist/guidance.h"
#include "core/geometry/mesh_check.h"
#include "core/synthetic/shapes.h"
#include "io/image_io.h"
#include "io/session_json.h"
#include "support/cli_run.h"
#include "support/studio_fixture.h"
#include "vspring/deform.h"
#include "vspring/validate.h"
#include "io/shape_model_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <QAbstractButton>
#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QPushButton>
#include <QElapsedTimer>
#include <QLabel>
#include <QWheelEvent>
#include <QListWidget>
#include <QMessageBox>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QSpinBox>
#include <QScrollArea>
#include <QScrollBar>
#include <QSurfaceFormat>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QVTKOpenGLNativeWidget.h>

#include <vtkActor.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkScalarBarActor.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <set>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using namespace trusmesh::testing;  // tests/support

double panel_number(const QLabel* l) { return l->text().split(' ').front().toDouble(); }

// `trusmesh fit SESSION --report`: the report's JSON.
nlohmann::json cli_fit(const QString& session) {
  const QString out = session + ".stl", report = session + ".report.json";
  const trusmesh::testing::CliResult r = trusmesh::testing::run_trusmesh(
      std::vector<std::string>{"fit", session.toStdString(), "-o", out.toStdString(), "--report", report.toStdString()},
      run_path(QString()).toStdString());
  EXPECT_EQ(r.code, 0) << r.err;
  std::ifstream in(report.toStdString());
  nlohmann::json j;
  if (in) in >> j;
  return j;
}

// The conflict mark's red (kConflictColor): nothing else in the 2D view has
// it; in 3D only the support colours come near, so hide the surface there.
bool is_mark_red(QRgb c) { return qRed(c) >= 200 && qGreen(c) <= 70 && qBlue(c) <= 70; }

std::vector<Eigen::Vector2i> red_pixels(const QImage& img) {
  std::vector<Eigen::Vector2i> px;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (is_mark_red(img.pixel(x, y))) px.emplace_back(x, y);
  return px;
}

double distance_to_polyline(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], d = line[i + 1] - line[i];
    const double t = d.squaredNorm() > 0 ? std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - q).norm());
  }
  return best;
}

// The demo session (15 partial contours of the prostate-like truth on 9
// planes, core/synthetic/shapes.h), moved from its centre (10, -20, 35) mm into the
// test volume at `centre`, with the second half of its longest contour
// displaced 12 mm outward along the contour's in-plane normal (a hand that
// slipped; the step is smoothed over 4 points). `displaced`: that contour's id.
Session conflicting_session(const Eigen::Vector3d& centre, int& displaced) {
  Session s = demo_session();
  const Eigen::Vector3d shift = centre - Eigen::Vector3d(10, -20, 35);
  for (Contour& c : s.contours) {
    for (auto& p : c.points) p += shift;
    if (c.plane) c.plane->origin += shift;
  }
  size_t longest = 0;
  for (size_t i = 0; i < s.contours.size(); ++i)
    if (s.contours[i].points.size() > s.contours[longest].points.size()) longest = i;
  Contour& c = s.contours[longest];
  displaced = c.id;
  const Eigen::Vector3d n = c.plane->normal.normalized();
  const std::vector<Eigen::Vector3d> pts = c.points;
  const int m = static_cast<int>(pts.size());
  std::vector<Eigen::Vector3d> across(pts.size());
  double outward = 0;
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d t = (pts[static_cast<size_t>(std::min(i + 1, m - 1))] - pts[static_cast<size_t>(std::max(i - 1, 0))]).normalized();
    across[static_cast<size_t>(i)] = n.cross(t).normalized();
    outward += across[static_cast<size_t>(i)].dot(pts[static_cast<size_t>(i)] - centre);
  }
  const double sign = outward >= 0 ? 1.0 : -1.0;
  for (int i = m / 2; i < m; ++i) {
    const double u = std::min(1.0, (i - m / 2) / 4.0);
    const double w = u * u * (3 - 2 * u);
    c.points[static_cast<size_t>(i)] = pts[static_cast<size_t>(i)] + sign * 12.0 * w * across[static_cast<size_t>(i)];
  }
  return s;
}

class LiveFitStudio : public trusmesh::testing::StudioTest {
 protected:
  void SetUp() override {
    ASSERT_NO_FATAL_FAILURE(show_window(QSize(1500, 950), [](MainWindow& m) {
      // Recovery copies (another part of the studio) go to this test's own folder, never asked about.
      m.recovery()->setFolder(run_path(QString("recovery-") + ::testing::UnitTest::GetInstance()->current_test_info()->name()));
      m.recovery()->setAnswer(Recovery::Answer::Discard);
    }));
    open_image(test_volume_path());
  }
  LiveFit* live() { return w->liveFit(); }
  const Session& session() { return w->sessionModel()->session(); }

  // The test ellipsoid: semi-axes along the volume's index axes, at its centre.
  Eigen::Vector3d centre() { return grid_center(volume().grid); }
  double semi_axis_along(const Eigen::Vector3d& dir) {
    const Eigen::Vector3d semi(13.0, 10.0, 8.0);
    Eigen::Index k = 0;
    (volume().grid.direction.transpose() * dir).cwiseAbs().maxCoeff(&k);
    return semi(k);
  }

  // Drags a stroke along `uv` (plane mm) in Draw mode on the current plane.
  void drag_stroke(const std::vector<Eigen::Vector2d>& uv) {
    if (w->coordinator()->tool() != StudioTool::Draw) key(*w, Qt::Key_D);
    ASSERT_EQ(w->coordinator()->tool(), StudioTool::Draw);
    mouse(view(), QEvent::MouseButtonPress, local_of_plane(uv.front()), Qt::LeftButton, Qt::LeftButton);
    for (size_t i = 1; i < uv.size(); ++i)
      mouse(view(), QEvent::MouseMove, local_of_plane(uv[i]), Qt::NoButton, Qt::LeftButton);
    mouse(view(), QEvent::MouseButtonRelease, local_of_plane(uv.back()), Qt::LeftButton, Qt::NoButton);
  }

  // Moves the slice to the image's `o` plane through the centre and drags
  // along the test ellipsoid's cut there, released 6 px short of the start
  // (the drawing tool closes it).
  void draw_on(Orientation o) {
    w->coordinator()->setPlane(image_plane(volume().grid, o, centre()));
    view()->centerOn(Eigen::Vector2d::Zero());
    settle();
    const SlicePlane& p = w->coordinator()->plane();
    const double a = semi_axis_along(p.e1()), b = semi_axis_along(p.e2());
    std::vector<Eigen::Vector2d> uv;
    const int n = 160;
    const double end = 2 * M_PI - 6 * view()->view().mm_per_px / std::max(a, b);
    for (int i = 0; i <= n; ++i) {
      const double t = end * i / n;
      uv.emplace_back(a * std::cos(t), b * std::sin(t));
    }
    drag_stroke(uv);
  }

  void draw_three() {
    for (Orientation o : {Orientation::Axial, Orientation::Sagittal, Orientation::Coronal}) draw_on(o);
    ASSERT_EQ(session().contours.size(), 3u);
    for (const Contour& c : session().contours) EXPECT_TRUE(c.closed);
  }

  // The cold fit of the session as it is, computed here (not by the studio).
  vspring::FitResult reference_fit() { return vspring::fit_contours(to_fit_input(session()), session().fit); }

};

}  // namespace

TEST_F(LiveFitStudio, ThreeDraggedContoursGiveAWatertightSurfaceWhoseVolumeEqualsTheCommandLine) {
  draw_on(Orientation::Axial);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_FALSE(live()->fittedMesh().has_value());  // one contour: no surface
  EXPECT_TRUE(live()->panel()->stateLabel()->text().contains("2 contours")) << live()->panel()->stateLabel()->text().toStdString();
  draw_on(Orientation::Sagittal);
  draw_on(Orientation::Coronal);
  ASSERT_EQ(session().contours.size(), 3u);
  // The stroke's end returned before the fit was done: the GUI does not wait for it.
  EXPECT_TRUE(live()->worker()->busy());
  ASSERT_TRUE(live()->waitForFit());

  const auto mesh = w->fittedMesh();
  ASSERT_TRUE(mesh.has_value());
  const MeshCheck check = check_mesh(*mesh);
  EXPECT_TRUE(check.stats.watertight());
  EXPECT_EQ(check.stats.euler, 2);
  EXPECT_EQ(check.self_intersections, 0);
  // About the ellipsoid the contours were cut from (4/3 pi 13 10 8 mm^3).
  const double ellipsoid_ml = 4.0 / 3.0 * M_PI * 13 * 10 * 8 / 1000.0;
  EXPECT_NEAR(check.stats.volume_ml(), ellipsoid_ml, 0.15 * ellipsoid_ml);

  // It is in the 3D view, coloured by support with its colour bar.
  SurfaceView3D* s3 = live()->surface3D();
  EXPECT_TRUE(s3->actor()->GetVisibility());
  EXPECT_EQ(s3->polyData()->GetNumberOfPoints(), mesh->V.rows());
  EXPECT_TRUE(s3->colorBar()->GetVisibility());
  live()->panel()->supportBox()->setChecked(false);
  EXPECT_FALSE(s3->colorBar()->GetVisibility());
  live()->panel()->showSurfaceBox()->setChecked(false);
  EXPECT_FALSE(s3->actor()->GetVisibility());
  live()->panel()->showSurfaceBox()->setChecked(true);
  EXPECT_TRUE(s3->actor()->GetVisibility());

  // The panel's volume equals `trusmesh fit` on the saved session to 0.1 %.
  const double panel_ml = panel_number(live()->panel()->volumeLabel());
  const QString path = run_path("three-contours.json");
  ASSERT_TRUE(w->saveSession(path));
  const nlohmann::json report = cli_fit(path);
  ASSERT_TRUE(report.contains("volume_ml"));
  const double cli_ml = report["volume_ml"].get<double>();
  EXPECT_NEAR(panel_ml, cli_ml, 1e-3 * cli_ml) << "panel " << panel_ml << " mL, trusmesh fit " << cli_ml << " mL";
  // And the surface behind it is the command line's, not just close to it.
  EXPECT_NEAR(check.stats.volume_ml(), cli_ml, 1e-9 * cli_ml);
  EXPECT_EQ(report["quads"].get<long>(), mesh->F.rows());
  EXPECT_NEAR(panel_number(live()->panel()->areaLabel()), report["area_mm2"].get<double>(), 0.1);
  EXPECT_TRUE(report["watertight"].get<bool>());
}

TEST_F(LiveFitStudio, UndoAndRedoOfContoursAndFitSettingsRefitTheSurface) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  const double v3 = live()->fittedOutcome()->stats.volume_ml();

  // Undo: the last contour goes, the surface follows (the cold fit of two).
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  ASSERT_EQ(session().contours.size(), 2u);
  ASSERT_TRUE(live()->waitForFit());
  const auto two = live()->fittedOutcome();
  ASSERT_TRUE(two);
  const double v2 = vspring::mesh_stats(reference_fit().mesh).volume_ml();
  EXPECT_NEAR(two->stats.volume_ml(), v2, 1e-9 * v2);
  EXPECT_GT(std::abs(v2 - v3), 1e-3 * v3);  // it did change
  EXPECT_NEAR(panel_number(live()->panel()->volumeLabel()), v2, 1e-3 * v2);

  // Redo: all three are back and so is the surface.
  key(*w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  ASSERT_EQ(session().contours.size(), 3u);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v3, 1e-12 * v3);

  // A fit setting from the panel goes into the session (and its undo history).
  QSpinBox* res = live()->panel()->resolutionSpin();
  ASSERT_EQ(res->value(), 8);
  res->setValue(6);
  EXPECT_EQ(session().fit.resolution, 6);
  EXPECT_TRUE(session().has_fit);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_EQ(w->fittedMesh()->F.rows(), 6 * 6 * 6 * 4);  // 6 n^2 quads, one refinement level
  const double v6 = live()->fittedOutcome()->stats.volume_ml();
  // ... and `trusmesh fit` reads it from the saved session.
  const QString path = run_path("resolution-6.json");
  ASSERT_TRUE(w->saveSession(path));
  const nlohmann::json report = cli_fit(path);
  EXPECT_EQ(report["quads"].get<long>(), 6 * 6 * 6 * 4);
  EXPECT_NEAR(report["volume_ml"].get<double>(), v6, 1e-9 * v6);

  key(*w, Qt::Key_Z, Qt::ControlModifier);  // undo the setting
  EXPECT_EQ(session().fit.resolution, 8);
  EXPECT_EQ(res->value(), 8);
  EXPECT_EQ(session().contours.size(), 3u);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_EQ(w->fittedMesh()->F.rows(), 6 * 8 * 8 * 4);
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v3, 1e-12 * v3);
  key(*w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);  // redo it
  EXPECT_EQ(session().fit.resolution, 6);
  EXPECT_EQ(res->value(), 6);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v6, 1e-12 * v6);

  // Defaults: back to resolution 8 (one more undoable change).
  live()->panel()->defaultsButton()->click();
  EXPECT_EQ(session().fit.resolution, vspring::FitOptions{}.resolution);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v3, 1e-12 * v3);
}

// The anatomical prior (issue 11): a click on the Fit panel's switch turns
// the shipped shape model on for the session, undoably; the saved session
// carries it and `trusmesh fit` gives the same surface.
TEST_F(LiveFitStudio, ThePriorSwitchIsAnUndoableSessionSettingThatTheCommandLineFollows) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  QCheckBox* prior = live()->panel()->priorCheck();
  ASSERT_TRUE(prior->isEnabled()) << "this build has no shipped shape model";
  EXPECT_FALSE(prior->isChecked());
  EXPECT_FALSE(session().fit.prior);
  EXPECT_FALSE(live()->panel()->priorWeightSpin()->isEnabled());
  const double off = live()->fittedOutcome()->stats.volume_ml();
  QTest::mouseClick(prior, Qt::LeftButton, Qt::NoModifier, QPoint(8, prior->height() / 2));  // the box itself
  ASSERT_TRUE(prior->isChecked());
  ASSERT_TRUE(session().fit.prior);
  EXPECT_EQ(session().fit.prior, io::shipped_prior());
  EXPECT_TRUE(live()->panel()->priorWeightSpin()->isEnabled());
  ASSERT_TRUE(live()->waitForFit());
  const double on = live()->fittedOutcome()->stats.volume_ml();
  EXPECT_GT(std::abs(on - off), 1e-6 * off) << "three contours leave room for the prior to change the surface";
  const QString path = run_path("prior-on.json");
  ASSERT_TRUE(w->saveSession(path));
  EXPECT_NE(trusmesh::testing::slurp(path.toStdString()).find("\"prior\": \"shipped\""), std::string::npos);
  const nlohmann::json report = cli_fit(path);
  EXPECT_TRUE(report["prior"]["used"].get<bool>());
  EXPECT_NEAR(report["volume_ml"].get<double>(), on, 1e-9 * on);
  key(*w, Qt::Key_Z, Qt::ControlModifier);  // undo
  EXPECT_FALSE(session().fit.prior);
  EXPECT_FALSE(prior->isChecked());
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), off, 1e-12 * off);
}

// The Fit panel's uncertainty sigma is the session's default; unset (as by
// default), it is estimated from the contours' crossings and the panel says
// so ("estimated from the contours: 0.01 mm"). Unticking "from the contours"
// makes the shown sigma the session's; an edit is one undoable change that
// re-fits and is saved at the session's top level.
TEST_F(LiveFitStudio, EditingTheUncertaintyChangesTheSessionDefaultUndoablyAndRefits) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  FitPanel* panel = live()->panel();
  QDoubleSpinBox* sigma = panel->uncertaintySpin();
  QCheckBox* estimate = panel->uncertaintyAutoCheck();
  ASSERT_FALSE(session().uncertainty_mm.has_value());
  EXPECT_TRUE(estimate->isChecked());
  EXPECT_FALSE(sigma->isEnabled());
  const auto before = live()->fittedOutcome();
  ASSERT_TRUE(before);
  const vspring::FitReport& rep = before->fit.report;
  const QString note = panel->uncertaintyNote()->text();
  EXPECT_TRUE(panel->uncertaintyNote()->isVisibleTo(panel));
  if (rep.uncertainty_source == "estimated") {
    EXPECT_TRUE(note.contains(QString("estimated from the contours: %1 mm").arg(rep.uncertainty_estimated_mm, 0, 'f', 2)))
        << note.toStdString();
    EXPECT_NEAR(sigma->value(), rep.uncertainty_estimated_mm, 0.005);
  } else {
    EXPECT_EQ(rep.uncertainty_source, "default");
    EXPECT_TRUE(note.contains("too few crossings")) << note.toStdString();
    EXPECT_DOUBLE_EQ(sigma->value(), vspring::kHandDrawnUncertaintyMm);
  }
  EXPECT_EQ(sigma->minimum(), 0.0);
  EXPECT_DOUBLE_EQ(sigma->singleStep(), 0.1);
  const double v_default = before->stats.volume_ml();

  // Unticked: the sigma shown becomes the session's (one undo step).
  const double shown = sigma->value();
  QTest::mouseClick(estimate, Qt::LeftButton);
  EXPECT_FALSE(estimate->isChecked());
  EXPECT_TRUE(sigma->isEnabled());
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_NEAR(*session().uncertainty_mm, shown, 1e-9);
  ASSERT_TRUE(live()->waitForFit());

  // One arrow-key step up: +0.1 mm, into the session, and the fit runs again.
  const quint64 gen = live()->worker()->generation();
  sigma->setFocus();
  QTest::keyClick(sigma, Qt::Key_Up);
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_NEAR(*session().uncertainty_mm, shown + 0.1, 1e-9);
  EXPECT_GT(live()->worker()->generation(), gen);
  EXPECT_TRUE(w->sessionModel()->dirty());
  ASSERT_TRUE(live()->waitForFit());
  const auto edited = live()->fittedOutcome();
  ASSERT_TRUE(edited);
  EXPECT_EQ(edited->uncertainty_mm, session().uncertainty_mm);
  for (double u : edited->fit.report.contour_uncertainty_mm) EXPECT_NEAR(u, *session().uncertainty_mm, 1e-12);
  EXPECT_EQ(edited->fit.report.uncertainty_source, "stated");  // the session's default reaches each contour
  // The studio fitted with it: the same surface as a fit of the session here.
  const double v_edit = vspring::mesh_stats(reference_fit().mesh).volume_ml();
  EXPECT_NEAR(edited->stats.volume_ml(), v_edit, 1e-9 * v_edit);

  // Saved at the session's top level (and `trusmesh fit` reads it there).
  const QString path = run_path("uncertainty.json");
  ASSERT_TRUE(w->saveSession(path));
  const Session saved = io::read_session(path.toStdString());
  ASSERT_TRUE(saved.uncertainty_mm.has_value());
  EXPECT_NEAR(*saved.uncertainty_mm, *session().uncertainty_mm, 1e-12);

  // Ctrl+Z twice: back to the shown value, then unset again (estimated, the
  // box ticked), and the fit follows.
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_NEAR(*session().uncertainty_mm, shown, 1e-9);
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_FALSE(session().uncertainty_mm.has_value());
  EXPECT_TRUE(estimate->isChecked());
  EXPECT_FALSE(sigma->isEnabled());
  EXPECT_TRUE(panel->uncertaintyNote()->isVisibleTo(panel));
  EXPECT_EQ(session().contours.size(), 3u);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_FALSE(live()->fittedOutcome()->uncertainty_mm.has_value());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v_default, 1e-12 * v_default);
  // Ctrl+Shift+Z twice: back.
  key(*w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  key(*w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_NEAR(sigma->value(), *session().uncertainty_mm, 1e-9);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_NEAR(live()->fittedOutcome()->stats.volume_ml(), v_edit, 1e-12 * v_edit);

  // The wheel over the panel scrolls it, never the sigma under the cursor
  // (issue 20): without focus the box keeps its value.
  panel->normalSpin()->setFocus();
  const double kept = sigma->value();
  QWheelEvent wheel(QPointF(5, 5), QPointF(sigma->mapToGlobal(QPoint(5, 5))), QPoint(), QPoint(0, -120), Qt::NoButton, Qt::NoModifier,
                    Qt::NoScrollPhase, false);
  QApplication::sendEvent(sigma, &wheel);
  EXPECT_DOUBLE_EQ(sigma->value(), kept);
  EXPECT_NEAR(*session().uncertainty_mm, kept, 1e-9);

  // 0 = exact interpolation: a value the fit takes as it is.
  sigma->setValue(0.0);
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_EQ(*session().uncertainty_mm, 0.0);
  ASSERT_TRUE(live()->waitForFit());
  for (double u : live()->fittedOutcome()->fit.report.contour_uncertainty_mm) EXPECT_EQ(u, 0.0);

  // Defaults unsets it along with the springs, as one undo step.
  panel->resolutionSpin()->setValue(6);
  panel->defaultsButton()->click();
  EXPECT_FALSE(session().uncertainty_mm.has_value());
  EXPECT_EQ(session().fit.resolution, vspring::FitOptions{}.resolution);
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(session().fit.resolution, 6);
  ASSERT_TRUE(session().uncertainty_mm.has_value());
  EXPECT_EQ(*session().uncertainty_mm, 0.0);
  ASSERT_TRUE(live()->waitForFit());
}

// A contour displaced 12 mm over half its length: the fit lists the conflict
// under the session's ids; clicking it selects both contours, puts the slice
// on the down-weighted contour's plane and marks the stretch in dashed red in
// the 2D and 3D views. Information only: no dialog.
TEST_F(LiveFitStudio, AConflictIsListedAndClickingItSelectsBothContoursAndMarksTheStretch) {
  int displaced = 0;
  const Session input = conflicting_session(centre(), displaced);
  const QString path = run_path("conflict.json");
  io::write_session(path.toStdString(), input);
  w->openSession(path);  // contours only: the test volume stays
  ASSERT_EQ(session().contours.size(), input.contours.size()) << w->lastError().toStdString();
  ASSERT_TRUE(live()->waitForFit(120000));
  const auto shown = live()->shown();
  ASSERT_TRUE(shown && shown->ok()) << (shown ? shown->error : std::string("no result"));
  const auto& conflicts = shown->fit.report.conflicts;
  FitPanel* panel = live()->panel();
  QListWidget* list = panel->conflictList();
  // One row per stretch set aside (then the stretches not reached), not one per pair.
  const auto& aside = shown->fit.report.set_aside;
  ASSERT_EQ(list->count(), static_cast<int>(aside.size() + shown->fit.report.not_reached.size()));
  ASSERT_FALSE(conflicts.empty()) << "the fit reports no conflict (FitReport::conflicts is empty) with contour "
                                  << displaced << " displaced 12 mm over half its length";
  EXPECT_TRUE(panel->conflictsBox()->title().contains(QString("(%1)").arg(list->count())))
      << panel->conflictsBox()->title().toStdString();
  EXPECT_FALSE(panel->noConflictsLabel()->isVisibleTo(panel));
  EXPECT_TRUE(list->isVisibleTo(panel));
  int k = -1;  // the row of the displaced contour's stretch
  for (int i = 0; i < list->count() && k < 0; ++i)
    if (list->item(i)->data(Qt::UserRole + 1).toInt() == displaced && list->item(i)->data(Qt::UserRole).toInt() >= 0) k = i;
  ASSERT_GE(k, 0) << "no row sets aside contour " << displaced << "; the first: " << list->item(0)->text().toStdString();
  const vspring::SetAside& a = aside[static_cast<size_t>(k)];
  EXPECT_EQ(list->item(k)->text(), FitPanel::setAsideText(a));
  EXPECT_TRUE(list->item(k)->text().startsWith(QString("contour %1, points %2–%3: disagrees with ")
                                                   .arg(displaced).arg(a.first_point + 1).arg(a.last_point + 1)))
      << list->item(k)->text().toStdString();
  // The pair the row shows: the largest conflict that down-weights the stretch.
  const vspring::Conflict c = conflicts[static_cast<size_t>(list->item(k)->data(Qt::UserRole).toInt())];
  ASSERT_EQ(c.downweighted, displaced);
  ASSERT_TRUE(c.contour_a == displaced || c.contour_b == displaced);
  EXPECT_LT(c.contour_a, c.contour_b);
  EXPECT_GE(find_contour(session(), c.contour_a), 0);
  EXPECT_GE(find_contour(session(), c.contour_b), 0);
  const int other = c.contour_a == displaced ? c.contour_b : c.contour_a;
  EXPECT_NE(std::find(a.against.begin(), a.against.end(), other), a.against.end()) << "the row's pair is in its list";
  const Contour& dc = session().contours[static_cast<size_t>(find_contour(session(), displaced))];
  ASSERT_TRUE(dc.plane.has_value());
  const int n = static_cast<int>(dc.points.size());
  ASSERT_LE(c.first_point, c.last_point);
  ASSERT_LT(c.last_point, n);
  // The stretch is (mostly) the displaced half.
  const int overlap = std::max(0, c.last_point - std::max(c.first_point, n / 2) + 1);
  EXPECT_GE(overlap, (c.last_point - c.first_point + 1) / 2) << "points " << c.first_point << "-" << c.last_point << " of " << n;

  // Nothing red before.
  view()->renderNow();
  EXPECT_TRUE(red_pixels(view()->grabFramebuffer()).empty());

  QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::NoModifier, list->visualItemRect(list->item(k)).center());
  settle();
  // Both contours are selected, the down-weighted one current; both rows in the contour list.
  EXPECT_EQ(w->sessionModel()->selection(), (std::set<int>{c.contour_a, c.contour_b}));
  EXPECT_EQ(w->sessionModel()->selected(), displaced);
  std::set<int> rows;
  for (const QModelIndex& r : w->panel()->table()->selectionModel()->selectedRows()) rows.insert(r.row());
  EXPECT_EQ(rows, (std::set<int>{w->panel()->rowOf(c.contour_a), w->panel()->rowOf(c.contour_b)}));
  // The slice is the down-weighted contour's plane.
  auto on_its_plane = [&] {
    const SlicePlane& p = w->coordinator()->plane();
    if (std::abs(p.normal().dot(dc.plane->normal.normalized())) < 1 - 1e-9) return false;
    if (std::abs(p.distance(dc.plane->origin)) > 1e-6) return false;
    for (const auto& q : dc.points)
      if (std::abs(p.distance(q)) > 1e-6) return false;
    return true;
  };
  EXPECT_TRUE(on_its_plane());
  // The stretch is marked.
  ASSERT_TRUE(live()->markedConflict().has_value());
  EXPECT_EQ(live()->markedConflict()->downweighted, displaced);
  EXPECT_EQ(list->currentRow(), k);
  ConflictMark* mark = live()->conflictMark();
  ASSERT_EQ(mark->stretch().size(), static_cast<size_t>(c.last_point - c.first_point + 1));
  EXPECT_TRUE(mark->visible2D());
  EXPECT_TRUE(mark->actor2D()->GetVisibility());
  EXPECT_TRUE(mark->actor3D()->GetVisibility());
  EXPECT_GT(mark->polyData3D()->GetNumberOfLines(), 1);  // dashes

  // Red pixels in the 2D view, along the stretch.
  view()->renderNow();
  const QImage img = view()->grabFramebuffer();
  const SliceView& sv = view()->view();
  const SlicePlane& plane = w->coordinator()->plane();
  std::vector<Eigen::Vector2d> stretch_px;
  for (const auto& q : mark->stretch()) stretch_px.push_back(sv.plane_to_screen(plane.to_plane(q)));
  const auto red = red_pixels(img);
  ASSERT_GT(red.size(), 30u) << "no dashed red stretch in the 2D view";
  size_t near = 0;
  for (const auto& q : red)
    if (distance_to_polyline(Eigen::Vector2d(q.x() + 0.5, q.y() + 0.5), stretch_px) <= 5.0) ++near;
  EXPECT_GE(near, static_cast<size_t>(0.95 * red.size())) << near << " of " << red.size() << " red pixels on the stretch";
  // Dashed: some of the stretch's length has no red (the gaps).
  int gaps = 0, samples = 0;
  for (size_t i = 0; i + 1 < stretch_px.size(); ++i)
    for (double t = 0; t < 1; t += 0.25) {
      const Eigen::Vector2d q = stretch_px[i] + t * (stretch_px[i + 1] - stretch_px[i]);
      const int x = static_cast<int>(q.x()), y = static_cast<int>(q.y());
      if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
      ++samples;
      if (!is_mark_red(img.pixel(x, y))) ++gaps;
    }
  EXPECT_GT(gaps, samples / 10) << "not dashed: " << gaps << " of " << samples << " samples along the stretch are not red";
  // And in the 3D view (without the surface, whose support colours have red).
  panel->showSurfaceBox()->setChecked(false);
  w->volumeView()->renderNow();
  EXPECT_FALSE(red_pixels(w->volumeView()->grabFramebuffer()).empty()) << "no red stretch in the 3D view";
  panel->showSurfaceBox()->setChecked(true);

  // The studio's keys still work after a click in the list: S snaps the
  // slice to sagittal; the stretch is then off the slice (3D only).
  key(*w, Qt::Key_S);
  EXPECT_FALSE(on_its_plane());
  EXPECT_FALSE(mark->visible2D());
  EXPECT_TRUE(live()->markedConflict().has_value());
  // A click on it again goes back.
  QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::NoModifier, list->visualItemRect(list->item(k)).center());
  settle();
  EXPECT_TRUE(on_its_plane());
  EXPECT_TRUE(mark->visible2D());

  // Selecting another contour ends the mark.
  int third = 0;
  for (const Contour& o : session().contours)
    if (o.id != c.contour_a && o.id != c.contour_b) third = o.id;
  w->sessionModel()->select(third);
  settle();
  EXPECT_FALSE(live()->markedConflict().has_value());
  EXPECT_TRUE(mark->empty());
  EXPECT_FALSE(mark->actor2D()->GetVisibility());
  EXPECT_FALSE(mark->actor3D()->GetVisibility());
  EXPECT_EQ(list->currentRow(), -1);
  view()->renderNow();
  EXPECT_TRUE(red_pixels(view()->grabFramebuffer()).empty());
  for (QWidget* top : QApplication::topLevelWidgets())
    EXPECT_FALSE(qobject_cast<QMessageBox*>(top) && top->isVisible()) << "a dialog: " << top->objectName().toStdString();
}

// A new result with the marked conflict keeps its mark (following its
// stretch); one without it removes the mark, the selection stays. The results
// are delivered as the worker delivers them (FitWorker::updated), with a
// conflict set here, so that this does not depend on the fitter's detection.
TEST_F(LiveFitStudio, TheConflictMarkFollowsNewResults) {
  int displaced = 0;
  const Session input = conflicting_session(centre(), displaced);
  const QString path = run_path("conflict-follow.json");
  io::write_session(path.toStdString(), input);
  w->openSession(path);
  ASSERT_TRUE(live()->waitForFit(120000));
  const auto real = live()->shown();
  ASSERT_TRUE(real && real->ok());
  // The displaced contour and the contour passing closest to its displaced half (before the displacement).
  const int di = find_contour(input, displaced);
  std::vector<Eigen::Vector3d> truth_points = demo_session().contours[static_cast<size_t>(di)].points;
  for (auto& p : truth_points) p += centre() - Eigen::Vector3d(10, -20, 35);
  const int m = static_cast<int>(truth_points.size());
  int other = 0;
  double best = std::numeric_limits<double>::infinity();
  for (const Contour& o : input.contours) {
    if (o.id == displaced) continue;
    for (int i = m / 2; i < m; ++i)
      for (const auto& q : o.points)
        if ((q - truth_points[static_cast<size_t>(i)]).norm() < best) {
          best = (q - truth_points[static_cast<size_t>(i)]).norm();
          other = o.id;
        }
  }
  ASSERT_GT(other, 0);
  vspring::Conflict c;
  c.contour_a = std::min(displaced, other);
  c.contour_b = std::max(displaced, other);
  c.index_a = find_contour(input, c.contour_a);
  c.index_b = find_contour(input, c.contour_b);
  c.gap_mm = 12.0;
  c.at = input.contours[static_cast<size_t>(di)].points[static_cast<size_t>(3 * m / 4)];
  c.downweighted = displaced;
  c.downweighted_index = di;
  c.first_point = m / 2;
  c.last_point = m - 1;
  auto with = std::make_shared<FitOutcome>(*real);
  with->fit.report.conflicts = {c};
  with->fit.report.set_aside.clear();  // grouped from the conflicts (FitPanel::stretches_of)
  with->fit.report.not_reached.clear();
  emit live()->worker()->updated(with);
  settle();
  QListWidget* list = live()->panel()->conflictList();
  ASSERT_EQ(list->count(), 1);
  EXPECT_EQ(list->item(0)->text(), QString("contour %1, points %2–%3: disagrees with contour %4 by up to 12.0 mm")
                                       .arg(displaced).arg(m / 2 + 1).arg(m).arg(other));
  EXPECT_EQ(live()->panel()->conflictsBox()->title(), QString("Conflicts (1)"));
  QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::NoModifier, list->visualItemRect(list->item(0)).center());
  settle();
  ASSERT_TRUE(live()->markedConflict().has_value());
  EXPECT_EQ(w->sessionModel()->selection(), (std::set<int>{c.contour_a, c.contour_b}));
  EXPECT_EQ(w->sessionModel()->selected(), displaced);
  ConflictMark* mark = live()->conflictMark();
  EXPECT_EQ(mark->stretch().size(), static_cast<size_t>(m - m / 2));
  EXPECT_TRUE(mark->visible2D());
  view()->renderNow();
  EXPECT_GT(red_pixels(view()->grabFramebuffer()).size(), 30u);
  EXPECT_EQ(list->currentRow(), 0);
  EXPECT_FALSE(live()->showConflict(1));  // no such conflict: nothing changes
  EXPECT_TRUE(live()->markedConflict().has_value());

  // The same conflict again, with a shorter stretch: still marked, the mark follows.
  auto shorter = std::make_shared<FitOutcome>(*with);
  shorter->fit.report.conflicts[0].first_point = m / 2 + 5;
  shorter->fit.report.conflicts[0].gap_mm = 11.0;
  emit live()->worker()->updated(shorter);
  settle();
  ASSERT_TRUE(live()->markedConflict().has_value());
  EXPECT_EQ(live()->markedConflict()->first_point, m / 2 + 5);
  EXPECT_EQ(mark->stretch().size(), static_cast<size_t>(m - m / 2 - 5));
  EXPECT_EQ(list->currentRow(), 0);
  EXPECT_TRUE(mark->visible2D());

  // A result without it: the mark goes; the selection stays.
  auto without = std::make_shared<FitOutcome>(*with);
  without->fit.report.conflicts.clear();
  emit live()->worker()->updated(without);
  settle();
  EXPECT_FALSE(live()->markedConflict().has_value());
  EXPECT_TRUE(mark->empty());
  EXPECT_FALSE(mark->actor2D()->GetVisibility());
  EXPECT_FALSE(mark->actor3D()->GetVisibility());
  EXPECT_EQ(list->count(), 0);
  EXPECT_TRUE(live()->panel()->noConflictsLabel()->isVisibleTo(live()->panel()));
  EXPECT_EQ(live()->panel()->conflictsBox()->title(), QString("Conflicts"));
  EXPECT_EQ(w->sessionModel()->selection(), (std::set<int>{c.contour_a, c.contour_b}));
  view()->renderNow();
  EXPECT_TRUE(red_pixels(view()->grabFramebuffer()).empty());

  // Marked again, then the down-weighted contour deleted: the mark goes at once.
  emit live()->worker()->updated(with);
  settle();
  ASSERT_TRUE(live()->showConflict(0));
  ASSERT_TRUE(live()->markedConflict().has_value());
  w->sessionModel()->removeContour(displaced);
  EXPECT_FALSE(live()->markedConflict().has_value());
  EXPECT_TRUE(mark->empty());
  EXPECT_TRUE(w->sessionModel()->selection().empty());
  ASSERT_TRUE(live()->waitForFit(120000));
}

// At the default window size the Fit panel fits its dock: no horizontal
// scrolling, every label whole, conflict rows as tall as their wrapped text.
TEST_F(LiveFitStudio, TheFitPanelReflowsAt1600x1000) {
  draw_three();  // a result: every number filled in
  ASSERT_TRUE(live()->waitForFit());
  w->resize(1600, 1000);
  settle(100);
  FitPanel* panel = live()->panel();
  std::vector<vspring::Conflict> cs(3);
  for (size_t i = 0; i < cs.size(); ++i) {
    cs[i].contour_a = 12 + static_cast<int>(i);
    cs[i].contour_b = 114;
    cs[i].downweighted = cs[i].contour_a;  // three stretches, one row each
    cs[i].gap_mm = 12.34 - static_cast<double>(i);
    cs[i].last_point = 40;
  }
  panel->showConflicts(cs);
  settle(100);
  QScrollArea* scroll = nullptr;
  for (QWidget* p = panel->parentWidget(); p && !scroll; p = p->parentWidget()) scroll = qobject_cast<QScrollArea*>(p);
  ASSERT_TRUE(scroll);
  EXPECT_FALSE(scroll->horizontalScrollBar()->isVisible());
  EXPECT_LE(panel->width(), scroll->viewport()->width());
  for (QLabel* l : panel->findChildren<QLabel*>()) {
    if (!l->isVisibleTo(panel) || l->text().isEmpty()) continue;
    if (l->wordWrap()) {
      EXPECT_GE(l->height(), l->heightForWidth(l->width())) << "cut: " << l->text().toStdString();
    } else {
      EXPECT_GE(l->width(), l->sizeHint().width()) << "cut: " << l->text().toStdString();
    }
  }
  for (QAbstractButton* b : panel->findChildren<QAbstractButton*>()) {
    if (!b->isVisibleTo(panel)) continue;
    EXPECT_GE(b->width(), b->sizeHint().width()) << "cut: " << b->text().toStdString();
  }
  QListWidget* list = panel->conflictList();
  ASSERT_EQ(list->count(), 3);
  for (int i = 0; i < list->count(); ++i) {
    const QRect r = list->visualItemRect(list->item(i));
    const QRect text = list->fontMetrics().boundingRect(QRect(0, 0, r.width() - 8, 1 << 20), Qt::TextWordWrap,
                                                        list->item(i)->text());
    EXPECT_GE(r.height(), text.height()) << list->item(i)->text().toStdString();
    EXPECT_LE(r.right(), list->viewport()->width());
    EXPECT_LE(r.bottom(), list->viewport()->height());
  }
  // A narrower list wraps the rows and keeps them whole.
  const int one_line = list->visualItemRect(list->item(0)).height();
  list->setFixedWidth(120);
  settle(50);
  const QRect r = list->visualItemRect(list->item(0));
  EXPECT_GT(r.height(), one_line);
  EXPECT_GE(r.height(), list->fontMetrics().boundingRect(QRect(0, 0, r.width() - 8, 1 << 20), Qt::TextWordWrap,
                                                         list->item(0)->text()).height());
}

// Before a surface exists (one plane drawn), N says what is missing and
// offers a plane across the contour (issue 12's rough edges): drawing on it
// gives the first surface.
TEST_F(LiveFitStudio, NextPlaneBeforeASurfaceOffersAPlaneAcrossTheContours) {
  draw_on(Orientation::Axial);
  ASSERT_TRUE(live()->waitForFit());
  ASSERT_FALSE(live()->fittedMesh().has_value());
  const SlicePlane start = w->coordinator()->plane();
  QString said;
  QObject::connect(live(), &LiveFit::message, [&said](const QString& m) { said = m; });
  key(*w, Qt::Key_N);
  EXPECT_TRUE(said.contains("second")) << said.toStdString();
  const SlicePlane& p = w->coordinator()->plane();
  EXPECT_LT(std::abs(p.normal().dot(start.normal())), 1e-9) << "the new plane crosses the drawn one";
  // It passes through the drawn contour: points of it on both sides.
  int below = 0, above = 0;
  for (const Eigen::Vector3d& q : session().contours[0].points) (p.distance(q) < 0 ? below : above)++;
  EXPECT_GT(below, 10);
  EXPECT_GT(above, 10);
}

TEST_F(LiveFitStudio, NextPlaneCrossesTheLeastSupportedRegionAndAContourThereReducesIt) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  const auto before = live()->fittedOutcome();
  ASSERT_TRUE(before);
  const vspring::QuadMesh& mesh = before->fit.mesh;
  const std::vector<double> support = support_map(mesh, session().contours);  // core's, computed here
  const double max_support = *std::max_element(support.begin(), support.end());
  ASSERT_GT(max_support, 3.0);  // three orthogonal loops leave the octants unsupported

  const SlicePlane start = w->coordinator()->plane();
  key(*w, Qt::Key_N);
  const SlicePlane& p = w->coordinator()->plane();
  EXPECT_GT((p.normal() - start.normal()).norm() + (p.origin() - start.origin()).norm(), 1e-3);  // it moved
  // The plane passes through a poorly supported part of the surface ...
  const vspring::Points N = vspring::vertex_normals(mesh);
  double best = 0, most_crossing = 1;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (std::abs(p.distance(mesh.V.row(v).transpose())) < 1.0) {
      const double s = support[static_cast<size_t>(v)];
      best = std::max(best, s);
      // ... and crosses it there: the surface normal at such a vertex lies (nearly) in the plane.
      if (s > 0.8 * max_support) most_crossing = std::min(most_crossing, std::abs(p.normal().dot(N.row(v).transpose())));
    }
  EXPECT_GT(best, 0.8 * max_support) << "best support on the plane " << best << " mm, surface max " << max_support << " mm";
  EXPECT_LT(most_crossing, 0.2);
  // At an orientation none of the drawn planes has.
  for (const Contour& c : session().contours) EXPECT_LT(std::abs(p.normal().dot(c.plane->normal)), std::cos(20 * M_PI / 180));
  // The surface's outline is on that slice.
  ASSERT_FALSE(live()->cut2D()->loops().empty());

  // Draw along the outline's longest loop, a 60 % stretch: the unsupported area shrinks, and the panel says by how much.
  const vspring::Points loop = live()->cut2D()->loops().front();
  std::vector<Eigen::Vector2d> uv;
  const Eigen::Index m = static_cast<Eigen::Index>(0.6 * loop.rows());
  for (Eigen::Index i = 0; i < m; ++i) uv.push_back(p.to_plane(loop.row(i).transpose()));
  drag_stroke(uv);
  ASSERT_EQ(session().contours.size(), 4u);
  ASSERT_TRUE(live()->waitForFit());
  const auto after = live()->fittedOutcome();
  ASSERT_TRUE(after);
  EXPECT_LT(after->unsupported_mm2, before->unsupported_mm2);
  EXPECT_NEAR(live()->lastUnsupportedChange(), after->unsupported_mm2 - before->unsupported_mm2, 1e-9);
  EXPECT_TRUE(live()->panel()->changeLabel()->text().contains("reduced")) << live()->panel()->changeLabel()->text().toStdString();
}

TEST_F(LiveFitStudio, OutlinePixelsAreWhereTheMeshCutsThePlaneAndFollowIt) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  const auto mesh = w->fittedMesh();
  ASSERT_TRUE(mesh.has_value());
  const vspring::TriMesh tri = vspring::triangulate(*mesh);
  for (const Contour& c : session().contours) w->sessionModel()->setVisible(c.id, false);  // only the outline is coloured

  SlicePlane plane = image_plane(volume().grid, Orientation::Axial, centre());
  plane.tilt(0.35, -0.25);
  for (int step = 0; step < 2; ++step) {
    if (step == 1) plane.translate_along_normal(3.0);  // the outline follows the plane
    w->coordinator()->setPlane(plane);
    view()->centerOn(Eigen::Vector2d::Zero());
    view()->renderNow();
    const QImage img = view()->grabFramebuffer();
    const SliceView& sv = view()->view();
    ASSERT_EQ(img.width(), sv.width);
    // The outline's pixels: its colour, which nothing else in the view has.
    const QColor want = QColor::fromRgbF(kSurfaceCutColor[0], kSurfaceCutColor[1], kSurfaceCutColor[2]);
    std::vector<Eigen::Vector2i> px;
    vspring::Points world(0, 3);
    std::vector<Eigen::Vector3d> pts;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const QRgb c = img.pixel(x, y);
        if (std::abs(qRed(c) - want.red()) <= 2 && std::abs(qGreen(c) - want.green()) <= 2 && std::abs(qBlue(c) - want.blue()) <= 2) {
          px.emplace_back(x, y);
          pts.push_back(plane.to_world(sv.screen_to_plane(Eigen::Vector2d(x + 0.5, y + 0.5))));
        }
      }
    ASSERT_GT(px.size(), 100u) << "no outline drawn at step " << step;
    world.resize(static_cast<Eigen::Index>(pts.size()), 3);
    for (size_t i = 0; i < pts.size(); ++i) world.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
    // Every outline pixel is on the mesh (within 1.5 px) ...
    const std::vector<double> d = vspring::point_surface_distances(tri, world);
    const double worst = *std::max_element(d.begin(), d.end());
    EXPECT_LT(worst, 1.5 * sv.mm_per_px) << "step " << step << ": an outline pixel is " << worst << " mm off the surface";
    // ... and the mesh's cut (computed here, CGAL) is covered by outline pixels.
    const vspring::Points cut = cut_loop(tri, plane.plane());
    ASSERT_GT(cut.rows(), 10);
    int covered = 0;
    for (Eigen::Index i = 0; i < cut.rows(); ++i) {
      const Eigen::Vector2d s = sv.plane_to_screen(plane.to_plane(cut.row(i).transpose()));
      for (const auto& q : px)
        if (std::abs(q.x() + 0.5 - s.x()) <= 2.0 && std::abs(q.y() + 0.5 - s.y()) <= 2.0) {
          ++covered;
          break;
        }
    }
    EXPECT_GE(covered, static_cast<int>(0.98 * cut.rows())) << "step " << step << ": " << covered << " of " << cut.rows();
  }
  // Hidden with its checkbox.
  live()->panel()->outlineBox()->setChecked(false);
  EXPECT_FALSE(live()->cut2D()->actor()->GetVisibility());
}

TEST_F(LiveFitStudio, ContoursOnParallelSlicesOnlyWarnInThePanelNotInADialog) {
  // Two contours on parallel axial slices 4 mm apart: a surface, and a warning.
  for (double dz : {-2.0, 2.0}) {
    SlicePlane p = image_plane(volume().grid, Orientation::Axial, centre());
    p.translate_along_normal(dz);
    w->coordinator()->setPlane(p);
    view()->centerOn(Eigen::Vector2d::Zero());
    settle();
    std::vector<Eigen::Vector2d> uv;
    for (int i = 0; i <= 120; ++i) {
      const double t = (2 * M_PI - 6 * view()->view().mm_per_px / 12.0) * i / 120;
      uv.emplace_back(12 * std::cos(t), 9 * std::sin(t));
    }
    drag_stroke(uv);
  }
  ASSERT_EQ(session().contours.size(), 2u);
  ASSERT_TRUE(live()->waitForFit());
  ASSERT_TRUE(w->fittedMesh().has_value());
  const QLabel* warnings = live()->panel()->warningsLabel();
  EXPECT_TRUE(warnings->text().contains("parallel")) << warnings->text().toStdString();
  for (QWidget* top : QApplication::topLevelWidgets())
    EXPECT_FALSE(qobject_cast<QMessageBox*>(top) && top->isVisible()) << "a dialog: " << top->objectName().toStdString();
}

// The end of a stroke and its warm preview share one frame: the views hold
// the edit's render for about a fit's time, and the preview's render shows
// both. (When the machine is too slow for the fit to arrive within the hold,
// the edit renders first: at most two frames, never more.)
TEST_F(LiveFitStudio, AStrokeAndItsPreviewAreRenderedInOneFrame) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  settle(100);
  int slice_at_edit = -1, volume_at_edit = -1, slice_at_first = -1, volume_at_first = -1;
  double first_delivered_ms = -1, first_worker_ms = -1;
  auto c1 = QObject::connect(w->sessionModel(), &SessionModel::contoursChanged, w.get(), [&] {
    slice_at_edit = view()->renderCount();
    volume_at_edit = w->volumeView()->renderCount();
  });
  auto c2 = QObject::connect(live(), &LiveFit::surfaceShown, w.get(), [&](bool) {
    if (slice_at_first >= 0) return;  // only the first result of the edit
    slice_at_first = view()->renderCount();
    volume_at_first = w->volumeView()->renderCount();
    first_delivered_ms = live()->lastDeliveredMs();
    first_worker_ms = live()->shown()->worker_ms;
  });
  // A fourth stroke, an open arc on an oblique plane through the centre.
  SlicePlane p = image_plane(volume().grid, Orientation::Axial, centre());
  p.tilt(0.4, 0.25);
  w->coordinator()->setPlane(p);
  view()->centerOn(Eigen::Vector2d::Zero());
  settle(200);
  std::vector<Eigen::Vector2d> arc;
  for (int i = 0; i <= 60; ++i) arc.emplace_back(9 * std::cos(M_PI * i / 60), 7 * std::sin(M_PI * i / 60));
  drag_stroke(arc);
  ASSERT_TRUE(live()->waitForFit());
  QObject::disconnect(c1);
  QObject::disconnect(c2);
  ASSERT_EQ(session().contours.size(), 4u);
  ASSERT_GE(slice_at_edit, 0);
  ASSERT_GE(slice_at_first, 0) << "no fit result was shown";
  EXPECT_GT(live()->lastHoldMs(), 0);
  // renderCount counts renderNow(): the first result's apply renders each view once.
  const int slice_frames = slice_at_first - slice_at_edit, volume_frames = volume_at_first - volume_at_edit;
  EXPECT_EQ(live()->lastHoldMs(), LiveFit::kEditHoldMs);
  // The worker starts at the edit: a result computed well within the hold
  // reaches the idle GUI thread before the hold ends.
  if (first_worker_ms < 0.8 * LiveFit::kEditHoldMs) {
    EXPECT_EQ(slice_frames, 1) << "the fit took " << first_worker_ms << " ms, its result came after "
                               << first_delivered_ms << " ms: the 2D view rendered the edit separately";
    EXPECT_EQ(volume_frames, 1) << "the fit took " << first_worker_ms << " ms, its result came after "
                                << first_delivered_ms << " ms: the 3D view rendered the edit separately";
  } else {
    std::cout << "[ note ] the first fit took " << first_worker_ms << " ms, too close to the hold of "
              << LiveFit::kEditHoldMs << " ms: only the bound of two frames is checked\n";
  }
  EXPECT_LE(slice_frames, 2);
  EXPECT_LE(volume_frames, 2);
}

// A hold defers a render, never drops it: a render requested during a hold
// of 150 ms happens, and not before the hold ends.
TEST_F(LiveFitStudio, AHeldRenderHappensWhenTheHoldEnds) {
  ASSERT_TRUE(live()->waitForFit());
  settle(100);
  for (int which = 0; which < 2; ++which) {
    const bool slice = which == 0;
    const int before = slice ? view()->renderCount() : w->volumeView()->renderCount();
    QElapsedTimer t;
    t.start();
    if (slice) {
      view()->holdRendering(150);
      view()->scheduleRender();
    } else {
      w->volumeView()->holdRendering(150);
      w->volumeView()->scheduleRender();
    }
    qint64 rendered_at = -1;
    while (t.elapsed() < 5000) {
      QApplication::processEvents(QEventLoop::AllEvents, 5);
      const int now = slice ? view()->renderCount() : w->volumeView()->renderCount();
      if (now != before) {
        rendered_at = t.elapsed();
        EXPECT_EQ(now, before + 1) << (slice ? "2D" : "3D");
        break;
      }
    }
    ASSERT_GE(rendered_at, 0) << (slice ? "2D" : "3D") << " view: the held render never happened";
    EXPECT_GE(rendered_at, 140) << (slice ? "2D" : "3D") << " view rendered during the hold";  // QTimer may fire ~5 % early
  }
}

// Software OpenGL (the test X server's llvmpipe) renders without
// multisampling, which would double every frame's cost there; the renderer
// names are recognised.
TEST_F(LiveFitStudio, NoMultisamplingOnSoftwareOpenGL) {
  EXPECT_TRUE(is_software_renderer("llvmpipe (LLVM 15.0.6, 256 bits)"));
  EXPECT_TRUE(is_software_renderer("Software Rasterizer"));
  EXPECT_TRUE(is_software_renderer("softpipe"));
  EXPECT_FALSE(is_software_renderer("NVIDIA GeForce RTX 3060/PCIe/SSE2"));
  EXPECT_FALSE(is_software_renderer("AMD Radeon Pro W6800 (radeonsi, navi21, LLVM 15.0.6, DRM 3.49)"));
  EXPECT_FALSE(is_software_renderer("Mesa Intel(R) UHD Graphics 620 (KBL GT2)"));
  const GlRenderer& gl = gl_renderer();
  ASSERT_FALSE(gl.name.empty()) << "no OpenGL context";
  if (!gl.software) GTEST_SKIP() << "a hardware renderer (" << gl.name << "): VTK's default multisampling is kept";
  EXPECT_EQ(view()->renderWindow()->GetMultiSamples(), 0) << gl.name;
  EXPECT_EQ(w->volumeView()->renderWindow()->GetMultiSamples(), 0) << gl.name;
}

// The convergence recorder keeps M0, at most its budget, evenly spread, and
// ends with the final surface.
TEST(ConvergenceRecorder, KeepsTheTemplateAnEvenSpreadAndTheFinalSurface) {
  for (int offers : {1, 10, 47, 48, 49, 100, 333, 1000}) {
    ConvergenceRecorder rec(16);
    for (int i = 0; i < offers; ++i) {
      vspring::QuadMesh m;
      m.V = vspring::Points::Constant(1, 3, i);  // the offer's index, to read back
      rec.offer(m);
    }
    vspring::QuadMesh final_mesh;
    final_mesh.V = vspring::Points::Constant(1, 3, -1);
    const auto frames = rec.finish(final_mesh);
    ASSERT_LE(frames.size(), 16u) << offers;
    ASSERT_GE(frames.size(), std::min<size_t>(static_cast<size_t>(offers) + 1, 8u)) << offers;
    EXPECT_EQ(frames.front().V(0, 0), 0) << offers << ": M0 first";
    EXPECT_EQ(frames.back().V(0, 0), -1) << offers << ": the final surface last";
    // Between them, offers at one stride.
    std::vector<double> idx;
    for (size_t k = 0; k + 1 < frames.size(); ++k) idx.push_back(frames[k].V(0, 0));
    for (size_t k = 2; k < idx.size(); ++k) EXPECT_EQ(idx[k] - idx[k - 1], idx[1] - idx[0]) << offers;
    if (idx.size() > 1) {
      EXPECT_GT(idx.back(), offers / 2) << offers << ": frames reach the last half";
    }
  }
}

// Fig. 14c of the seed: the Fit panel's button replays the cold fit from the
// placed template M0 to the fitted surface Mf in the 3D view, then shows the
// surface with its support colours again.
TEST_F(LiveFitStudio, ConvergenceReplaysFromTheTemplateToTheSurface) {
  draw_three();
  ASSERT_TRUE(live()->waitForFit());
  const auto shown = live()->shown();
  ASSERT_TRUE(shown && shown->ok());
  const auto& frames = shown->convergence;
  ASSERT_GE(frames.size(), 10u);
  EXPECT_LE(frames.size(), static_cast<size_t>(kMaxConvergenceFrames));
  // M0 is a closed quad sphere; the last frame is the surface itself.
  EXPECT_EQ(vspring::mesh_stats(frames.front()).euler, 2);
  ASSERT_EQ(frames.back().V.rows(), shown->fit.mesh.V.rows());
  EXPECT_EQ((frames.back().V - shown->fit.mesh.V).cwiseAbs().maxCoeff(), 0.0);
  QPushButton* button = live()->panel()->convergenceButton();
  ASSERT_TRUE(button->isEnabled());

  std::vector<int> seen;
  std::vector<vtkIdType> points;
  auto c = QObject::connect(live(), &LiveFit::convergenceFrameShown, w.get(), [&](int index, int) {
    seen.push_back(index);
    points.push_back(live()->surface3D()->polyData()->GetNumberOfPoints());
  });
  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(live()->playingConvergence());
  EXPECT_EQ(button->text().toStdString(), "Stop convergence");
  // Frame 0 is M0, in the 3D view now, without support colours.
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front(), 0);
  EXPECT_EQ(points.front(), frames.front().V.rows());
  EXPECT_FALSE(live()->surface3D()->colorBar()->GetVisibility());
  QElapsedTimer t;
  t.start();
  while (live()->playingConvergence() && t.elapsed() < 60000) QTest::qWait(20);
  QObject::disconnect(c);
  ASSERT_FALSE(live()->playingConvergence()) << "the replay did not end";
  // Every frame once, in order, then the end (-1).
  ASSERT_EQ(seen.size(), frames.size() + 1);
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(seen[k], static_cast<int>(k));
    EXPECT_EQ(points[k], frames[k].V.rows()) << "frame " << k;
  }
  EXPECT_EQ(seen.back(), -1);
  // The surface is back, coloured by support.
  EXPECT_EQ(live()->surface3D()->polyData()->GetNumberOfPoints(), shown->fit.mesh.V.rows());
  EXPECT_TRUE(live()->surface3D()->colorBar()->GetVisibility());
  EXPECT_TRUE(button->isEnabled());

  // A new edit during a replay ends it and shows the new fit.
  ASSERT_TRUE(live()->playConvergence(200));
  w->sessionModel()->removeContour(session().contours.back().id);
  ASSERT_TRUE(live()->waitForFit());
  EXPECT_FALSE(live()->playingConvergence());
}

TEST(StudioCommandLine, BenchmarkFitPrintsPreviewAndFinalTimes) {
  QProcess p;
  p.start(TRUSMESH_STUDIO, {"--benchmark-fit", "3", "--size", "1200x800"});
  ASSERT_TRUE(p.waitForFinished(300000));
  const QString out = p.readAllStandardOutput();
  EXPECT_EQ(p.exitCode(), 0) << p.readAllStandardError().toStdString() << out.toStdString();
  EXPECT_TRUE(out.contains("preview_ms: median")) << out.toStdString();
  EXPECT_TRUE(out.contains("final_ms: median")) << out.toStdString();
  QProcess q;
  q.start(TRUSMESH_STUDIO, {"--benchmark-fit", "x"});
  ASSERT_TRUE(q.waitForFinished(60000));
  EXPECT_EQ(q.exitCode(), 2);
}
