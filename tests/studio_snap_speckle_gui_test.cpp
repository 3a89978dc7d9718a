// GUI tests of snapping in Draw mode (G) and View > Speckle reduction (K)
// in the studio (issue 12 item 3; app/studio/assist/snapping.h, the speckle part of
// app/studio/views/slice_view_widget.h; label `gui`: under xvfb-run with Mesa's
// llvmpipe). On the phantom at --difficulty clinical (core/synthetic/phantom.h, seed 4,
// 0.55 mm voxels as tests/contour_snap_test.cpp; written once per run with
// its demo session and phantom metadata, hence the probe's beam, and opened
// as a session):
// - a wobbly freehand drag (the hand-noise model, sigma 1 mm) along the
//   visible true boundary with snapping on becomes a contour with source
//   snapped, per-point confidence, clearly nearer the true surface than the
//   drag; a clicked polyline snaps too; Ctrl+Z restores the session;
// - with snapping off the same drag stays as drawn (source hand);
// - the speckle menu changes the slice's pixels (exactly reduce_speckle of
//   the samples), uses the cheap filter while the plane is dragged and
//   refines after, marks the session modified, survives save / reopen /
//   re-save, and a bad value in a session gives an error naming the file;
// - trusmesh-studio IMAGE --session S.json --speckle FILTER shows the slice
//   filtered; a bad FILTER exits 2.
// TRUSMESH_SNAP_SESSION=FILE.json saves the session with the hand and the
// snapped drag (docs/img/snapping.png is made from it with trusmesh-studio).
#include "app/studio/main_window.h"
#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/assist/snapping.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/synthetic/phantom_visibility.h"
#include "core/geometry/surface_distance.h"
#include "io/image_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"
#include "io/speckle.h"
#include "support/phantoms.h"
#include "support/plane_curves.h"
#include "support/studio_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <QAction>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QStatusBar>
#include <QTest>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using namespace trusmesh::testing;  // tests/support

struct PhantomFiles : PhantomSessionFiles {  // "snap-phantom": the session naming the volume beside it
  Phantom phantom;
  std::unique_ptr<SurfaceDistance> truth;
  std::unique_ptr<PhantomVisibility> visibility;
};

const PhantomFiles& phantom_files() {
  static const PhantomFiles* files = [] {
    auto* f = new PhantomFiles;
    f->phantom = make_phantom(test::test_phantom_options(4, 0.55, PhantomDifficulty::Clinical));
    static_cast<PhantomSessionFiles&>(*f) = write_phantom_session(f->phantom, "snap-phantom");
    f->truth = std::make_unique<SurfaceDistance>(f->phantom.truth);
    f->visibility = std::make_unique<PhantomVisibility>(f->phantom.shape, f->phantom.scene, f->phantom.options);
    return f;
  }();
  return *files;
}

class StudioSnapSpeckle : public trusmesh::testing::StudioTest {
 protected:
  const Session& session() { return w->sessionModel()->session(); }

  void open_phantom() {
    w->openSession(QString::fromStdString(phantom_files().session));
    ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
    settle(100);
    w->snapping()->setEnabled(false);  // a known start (the toggle is a studio setting)
  }

  /// A hand-like stroke (plane mm of the current plane) along the longest
  /// visible stretch of the truth's cut: up to 25 mm from its middle,
  /// wobbled by the hand-noise model (sigma 1 mm, correlation 5 mm).
  std::vector<Eigen::Vector2d> hand_stroke(unsigned seed) {
    const PhantomFiles& f = phantom_files();
    const SlicePlane& plane = w->coordinator()->plane();
    const MeshSlicer slicer(f.phantom.truth);
    const std::vector<Eigen::Vector2d> loop = test::resample_loop(surface_prior(slicer, plane), 0.4);
    const int n = static_cast<int>(loop.size());
    EXPECT_GT(n, 50) << "the plane misses the gland";
    std::vector<bool> vis;
    for (const auto& p : loop) vis.push_back(f.visibility->visible(plane.to_world(p)));
    int best_first = 0, best_len = 0;
    for (int i = 0; i < n; ++i) {
      if (!vis[static_cast<size_t>(i)] || vis[static_cast<size_t>((i + n - 1) % n)]) continue;  // a stretch's start
      int len = 0;
      while (len < n && vis[static_cast<size_t>((i + len) % n)]) ++len;
      if (len > best_len) best_len = len, best_first = i;
    }
    if (best_len == 0 && n > 0 && vis[0]) best_len = n;  // visible all round
    EXPECT_GE(best_len * 0.4, 16.0) << "no visible stretch of 16 mm on this plane";
    const int len = std::min(best_len - 4, static_cast<int>(25.0 / 0.4));
    const int start = best_first + (best_len - len) / 2;
    std::vector<Eigen::Vector2d> line;
    for (int k = 0; k <= len; ++k) line.push_back(loop[static_cast<size_t>((start + k) % n)]);
    return test::wobble(line, test::normals(line, false), 1.0, 5.0, seed);
  }

  /// A freehand drag through `stroke` (plane mm), a mouse event every 0.25 mm.
  void drag_stroke(const std::vector<Eigen::Vector2d>& stroke) {
    std::vector<QPointF> at;
    for (size_t i = 0; i < stroke.size(); ++i) {
      const int sub = i == 0 ? 1 : std::max(1, static_cast<int>(std::ceil((stroke[i] - stroke[i - 1]).norm() / 0.25)));
      for (int k = 1; k <= sub; ++k) {
        const Eigen::Vector2d p = i == 0 ? stroke[0] : stroke[i - 1] + (stroke[i] - stroke[i - 1]) * (double(k) / sub);
        at.push_back(local_of_plane(p));
      }
    }
    for (const QPointF& q : at) ASSERT_TRUE(view()->rect().contains(q.toPoint())) << "the stroke leaves the view";
    mouse(view(), QEvent::MouseButtonPress, at.front(), Qt::LeftButton, Qt::LeftButton);
    for (size_t i = 1; i < at.size(); ++i) mouse(view(), QEvent::MouseMove, at[i], Qt::NoButton, Qt::LeftButton);
    mouse(view(), QEvent::MouseButtonRelease, at.back(), Qt::LeftButton, Qt::NoButton);
    settle(20);
  }

  /// Mean distance (mm) of world points to the true surface.
  static double mean_to_truth(const std::vector<Eigen::Vector3d>& pts) {
    double s = 0;
    for (const auto& p : pts) s += phantom_files().truth->distance(p);
    return pts.empty() ? 1e9 : s / static_cast<double>(pts.size());
  }
  std::vector<Eigen::Vector3d> to_world(const std::vector<Eigen::Vector2d>& uv) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : uv) out.push_back(w->coordinator()->plane().to_world(p));
    return out;
  }

  /// Renders until the slice shows its chosen filter at full quality.
  void wait_refined() {
    for (int i = 0; i < 400 && view()->speckleRefinePending(); ++i) settle(10);
    view()->renderNow();
    ASSERT_FALSE(view()->speckleRefinePending());
  }
  /// The shown values equal reduce_speckle of the samples at `quality`.
  void expect_shown_is_filtered(SpeckleFilter f, SpeckleQuality quality) {
    const SliceGrid g = view()->sliceGrid();
    const size_t n = static_cast<size_t>(g.width) * g.height;
    std::vector<float> expected(view()->sliceValues(), view()->sliceValues() + n);
    reduce_speckle(f, expected, g.width, g.height, g.spacing, quality);
    const float* shown = view()->shownValues();
    size_t bad = 0, inside = 0;
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(expected[i])) {
        bad += !std::isnan(shown[i]);
        continue;
      }
      ++inside;
      bad += !(std::abs(shown[i] - expected[i]) <= 1e-4f * (1 + std::abs(expected[i])));
    }
    EXPECT_EQ(bad, 0u) << speckle_filter_name(f);
    EXPECT_GT(inside, n / 4);
  }
};

TEST_F(StudioSnapSpeckle, SnappingMovesAWobblyDragOntoTheBoundaryAndUndoRestores) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const std::string before = io::serialize_session(session());
  const size_t n0 = session().contours.size();
  key(*w, Qt::Key_D);
  ASSERT_EQ(w->coordinator()->tool(), StudioTool::Draw);

  // G turns snapping on: the action is checked and the status bar says so.
  EXPECT_FALSE(w->action("snapping")->isChecked());
  key(*w, Qt::Key_G);
  EXPECT_TRUE(w->snapping()->enabled());
  EXPECT_TRUE(w->action("snapping")->isChecked());
  EXPECT_TRUE(w->statusBar()->currentMessage().contains("Snapping on")) << w->statusBar()->currentMessage().toStdString();

  const std::vector<Eigen::Vector2d> stroke = hand_stroke(7);
  const double drawn_mean = mean_to_truth(to_world(stroke));
  ASSERT_NO_FATAL_FAILURE(drag_stroke(stroke));
  ASSERT_EQ(session().contours.size(), n0 + 1);
  const Contour& c = session().contours.back();
  EXPECT_EQ(c.source_of(), ContourSource::Snapped);
  EXPECT_FALSE(c.closed);
  ASSERT_EQ(c.confidence.size(), c.points.size());
  for (double x : c.confidence) EXPECT_TRUE(x >= 0 && x <= 1);
  ASSERT_TRUE(c.plane.has_value());
  for (const auto& p : c.points) EXPECT_LT(std::abs(w->coordinator()->plane().distance(p)), 1e-6);
  const double snapped_mean = mean_to_truth(c.points);
  const SnapReport& r = w->snapping()->last();
  EXPECT_TRUE(r.snapped);
  EXPECT_TRUE(r.used_beam) << "the session's phantom metadata gives the beam";
  std::printf("drag: %zu points, mean %.3f mm from the truth; snapped: %d points, %.0f %% moved (by %.2f mm), mean %.3f mm; "
              "%.1f ms on the GUI thread\n",
              stroke.size(), drawn_mean, r.points, 100 * r.moved_fraction, r.mean_shift_mm, snapped_mean, r.ms);
  EXPECT_GT(drawn_mean, 0.4) << "the drag should be wobbly";
  EXPECT_LT(snapped_mean, 0.6 * drawn_mean);
  EXPECT_LT(snapped_mean, 0.45);
  EXPECT_GE(r.moved_fraction, 0.5);
  EXPECT_TRUE(w->statusBar()->currentMessage().contains("Snapped")) << w->statusBar()->currentMessage().toStdString();

  // The session file records it.
  const auto j = nlohmann::json::parse(io::serialize_session(session()));
  EXPECT_EQ(j["contours"].back()["source"], "snapped");
  EXPECT_EQ(j["contours"].back()["confidence"].size(), c.points.size());

  // One undo step restores the session as it was before the stroke.
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(io::serialize_session(session()), before);

  // A clicked polyline snaps too: 6 clicks along another wobbly stroke, Enter.
  const std::vector<Eigen::Vector2d> other = hand_stroke(8);
  std::vector<Eigen::Vector2d> clicks;
  for (int k = 0; k < 6; ++k) clicks.push_back(other[static_cast<size_t>(k * (other.size() - 1) / 5)]);
  for (const auto& p : clicks) {
    QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, local_of_plane(p).toPoint());
    settle(5);
  }
  key(*w, Qt::Key_Return);
  ASSERT_EQ(session().contours.size(), n0 + 1);
  const Contour& poly = session().contours.back();
  std::vector<Eigen::Vector2d> clicked_line;  // the polyline's segments, every 0.25 mm
  for (size_t i = 1; i < clicks.size(); ++i)
    for (int k = 0; k < 40; ++k) clicked_line.push_back(clicks[i - 1] + (clicks[i] - clicks[i - 1]) * (k / 40.0));
  const double clicked_mean = mean_to_truth(to_world(clicked_line));
  std::printf("clicked polyline: mean %.3f mm from the truth; snapped %.3f mm (%zu points)\n", clicked_mean,
              mean_to_truth(poly.points), poly.points.size());
  EXPECT_EQ(poly.source_of(), ContourSource::Snapped);
  EXPECT_GT(poly.points.size(), clicks.size()) << "points inserted along the segments";
  EXPECT_LT(mean_to_truth(poly.points), 0.8 * clicked_mean);
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(io::serialize_session(session()), before);
}

TEST_F(StudioSnapSpeckle, WithSnappingOffTheDragStaysAsDrawn) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  key(*w, Qt::Key_D);
  ASSERT_FALSE(w->snapping()->enabled());
  EXPECT_FALSE(w->action("snapping")->isChecked());
  const size_t n0 = session().contours.size();
  const std::vector<Eigen::Vector2d> stroke = hand_stroke(7);
  ASSERT_NO_FATAL_FAILURE(drag_stroke(stroke));
  ASSERT_EQ(session().contours.size(), n0 + 1);
  const Contour hand = session().contours.back();
  EXPECT_EQ(hand.source_of(), ContourSource::Hand);
  EXPECT_FALSE(hand.source.has_value()) << "written as before (no source field)";
  EXPECT_TRUE(hand.confidence.empty());
  // Every point is on the drag as drawn (the drawing tool keeps every 2nd px of it).
  const std::vector<Eigen::Vector3d> drawn = to_world(stroke);
  for (const auto& p : hand.points) {
    double best = 1e9;
    for (size_t i = 1; i < drawn.size(); ++i) {
      const Eigen::Vector3d ab = drawn[i] - drawn[i - 1];
      const double t = std::clamp((p - drawn[i - 1]).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
      best = std::min(best, (drawn[i - 1] + t * ab - p).norm());
    }
    EXPECT_LT(best, 0.02);
  }
  std::printf("hand: mean %.3f mm from the truth (the drag: %.3f)\n", mean_to_truth(hand.points), mean_to_truth(drawn));

  // With it on, the same drag snaps; the session then holds both (the screenshot's session).
  key(*w, Qt::Key_G);
  ASSERT_NO_FATAL_FAILURE(drag_stroke(stroke));
  ASSERT_EQ(session().contours.size(), n0 + 2);
  EXPECT_EQ(session().contours.back().source_of(), ContourSource::Snapped);
  EXPECT_LT(mean_to_truth(session().contours.back().points), 0.6 * mean_to_truth(hand.points));
  if (const char* out = std::getenv("TRUSMESH_SNAP_SESSION")) {  // with a copy of the image beside it
    const QString file = QString::fromLocal8Bit(out);
    const QString image = QFileInfo(file).absolutePath() + "/snap-phantom.mha";
    QFile::remove(image);
    EXPECT_TRUE(QFile::copy(QString::fromStdString(phantom_files().image), image));
    EXPECT_TRUE(w->saveSession(file)) << w->lastError().toStdString();
  }
  key(*w, Qt::Key_G);  // off again: the setting outlives the window (QSettings)
  EXPECT_FALSE(w->snapping()->enabled());
  EXPECT_TRUE(w->statusBar()->currentMessage().contains("Snapping off"));
}

TEST_F(StudioSnapSpeckle, SpeckleMenuChangesThePixelsRefinesAfterMotionAndRoundTripsThroughTheSession) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::off) << "a session without display.speckle shows it off";
  EXPECT_TRUE(w->action("speckleOff")->isChecked());
  EXPECT_FALSE(w->sessionModel()->dirty());
  view()->renderNow();
  const QImage plain = view()->grabFramebuffer();
  EXPECT_EQ(view()->shownValues(), view()->sliceValues()) << "off: the samples as they are";

  // View > Speckle reduction > Median: other pixels, exactly reduce_speckle of the samples.
  w->action("speckleMedian")->trigger();
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::median);
  EXPECT_TRUE(w->action("speckleMedian")->isChecked());
  EXPECT_FALSE(w->action("speckleOff")->isChecked());
  EXPECT_TRUE(w->sessionModel()->dirty()) << "a change to the saved display settings";
  EXPECT_TRUE(w->isWindowModified());
  ASSERT_NO_FATAL_FAILURE(wait_refined());
  EXPECT_EQ(view()->shownSpeckle(), SpeckleFilter::median);
  EXPECT_EQ(view()->shownSpeckleQuality(), SpeckleQuality::full);
  expect_shown_is_filtered(SpeckleFilter::median, SpeckleQuality::full);
  const QImage median = view()->grabFramebuffer();
  ASSERT_EQ(median.size(), plain.size());
  long changed = 0, total = 0;
  for (int y = median.height() / 4; y < 3 * median.height() / 4; ++y)
    for (int x = median.width() / 4; x < 3 * median.width() / 4; ++x, ++total)
      changed += std::abs(qRed(median.pixel(x, y)) - qRed(plain.pixel(x, y))) > 2;
  std::printf("median: %.1f %% of the central pixels changed; %.1f ms per slice (%d x %d px at %.3f mm)\n",
              100.0 * changed / total, view()->lastSpeckleMs(), view()->sliceGrid().width, view()->sliceGrid().height,
              view()->sliceGrid().spacing);
  EXPECT_GT(changed, total / 10);

  // K cycles: curvature flow, anisotropic diffusion, off, median.
  key(*w, Qt::Key_K);
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::curvature_flow);
  EXPECT_TRUE(w->action("speckleCurvatureFlow")->isChecked());
  ASSERT_NO_FATAL_FAILURE(wait_refined());
  expect_shown_is_filtered(SpeckleFilter::curvature_flow, SpeckleQuality::full);
  key(*w, Qt::Key_K);
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::anisotropic_diffusion);
  ASSERT_NO_FATAL_FAILURE(wait_refined());
  expect_shown_is_filtered(SpeckleFilter::anisotropic_diffusion, SpeckleQuality::full);
  std::printf("anisotropic diffusion: %.1f ms per slice\n", view()->lastSpeckleMs());

  // While the plane is dragged the cheap filter shows; it refines once the motion stops.
  key(*w, Qt::Key_V);
  const QPointF a(view()->width() / 2.0, view()->height() / 2.0);
  mouse(view(), QEvent::MouseButtonPress, a, Qt::LeftButton, Qt::LeftButton);
  mouse(view(), QEvent::MouseMove, a + QPointF(12, 5), Qt::NoButton, Qt::LeftButton);
  view()->renderNow();
  EXPECT_EQ(view()->shownSpeckleQuality(), SpeckleQuality::cheap);
  EXPECT_TRUE(view()->speckleRefinePending());
  expect_shown_is_filtered(SpeckleFilter::anisotropic_diffusion, SpeckleQuality::cheap);
  std::printf("cheap while moving: %.1f ms per slice\n", view()->lastSpeckleMs());
  mouse(view(), QEvent::MouseButtonRelease, a + QPointF(12, 5), Qt::LeftButton, Qt::NoButton);
  ASSERT_NO_FATAL_FAILURE(wait_refined());
  EXPECT_EQ(view()->shownSpeckleQuality(), SpeckleQuality::full);
  expect_shown_is_filtered(SpeckleFilter::anisotropic_diffusion, SpeckleQuality::full);

  // Saved in the session's display settings; reopening shows it again; a re-save keeps it.
  key(*w, Qt::Key_K);  // off
  key(*w, Qt::Key_K);  // median
  key(*w, Qt::Key_K);  // curvature flow
  ASSERT_EQ(w->coordinator()->speckle(), SpeckleFilter::curvature_flow);
  const QString file = run_path("speckle-session.json");
  ASSERT_TRUE(w->saveSession(file)) << w->lastError().toStdString();
  EXPECT_FALSE(w->sessionModel()->dirty());
  auto speckle_in = [](const QString& f) {
    std::ifstream in(f.toStdString());
    const auto j = nlohmann::json::parse(in);
    return j.at("display").value("speckle", std::string("(absent)"));
  };
  EXPECT_EQ(speckle_in(file), "curvature-flow");
  key(*w, Qt::Key_K);  // anisotropic diffusion, unsaved
  w->openSession(file);
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  settle(50);
  EXPECT_EQ(w->coordinator()->speckle(), SpeckleFilter::curvature_flow);
  EXPECT_TRUE(w->action("speckleCurvatureFlow")->isChecked());
  EXPECT_FALSE(w->sessionModel()->dirty());
  ASSERT_NO_FATAL_FAILURE(wait_refined());
  expect_shown_is_filtered(SpeckleFilter::curvature_flow, SpeckleQuality::full);
  const QString again = run_path("speckle-session-2.json");
  ASSERT_TRUE(w->saveSession(again));
  EXPECT_EQ(speckle_in(again), "curvature-flow");
  // Off on a session that had it is written as "off" (and reads back as off).
  w->action("speckleOff")->trigger();
  ASSERT_TRUE(w->saveSession(again));
  EXPECT_EQ(speckle_in(again), "off");
  // A session that never had it re-saves without it.
  w->openSession(QString::fromStdString(phantom_files().session));
  ASSERT_TRUE(wait_loaded(*w));
  const QString plain_file = run_path("speckle-session-3.json");
  ASSERT_TRUE(w->saveSession(plain_file));
  EXPECT_EQ(speckle_in(plain_file), "(absent)");
}

TEST_F(StudioSnapSpeckle, AnUnknownSpeckleValueIsAnErrorNamingTheFile) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const std::string before = io::serialize_session(session());
  std::ifstream in(phantom_files().session);
  auto j = nlohmann::json::parse(in);
  j["display"]["speckle"] = "gaussian";
  const QString bad = run_path("bad-speckle-session.json");
  std::ofstream(bad.toStdString()) << j.dump(2);
  w->setBatchMode(true);  // the error to lastError (and stderr), no dialog
  w->openSession(bad);
  settle(20);
  EXPECT_TRUE(w->lastError().contains(bad)) << w->lastError().toStdString();
  EXPECT_TRUE(w->lastError().contains("display.speckle")) << w->lastError().toStdString();
  EXPECT_TRUE(w->lastError().contains("gaussian")) << w->lastError().toStdString();
  EXPECT_EQ(io::serialize_session(session()), before) << "the open session stays";
}

TEST(StudioSnapSpeckleCommandLine, SpeckleOptionFiltersTheSliceAndABadOneExitsTwo) {
  const PhantomFiles& f = phantom_files();
  auto shoot = [&](const QString& filter, const QString& out) {
    QProcess p;
    p.start(TRUSMESH_STUDIO, {QString::fromStdString(f.image), "--session", QString::fromStdString(f.session), "--speckle",
                              filter, "--screenshot", out, "--size", "1000x700"});
    EXPECT_TRUE(p.waitForFinished(180000));
    EXPECT_EQ(p.exitCode(), 0) << p.readAllStandardError().toStdString();
    return QImage(out);
  };
  const QImage off = shoot("off", run_path("cli-speckle-off.png"));
  const QImage median = shoot("median", run_path("cli-speckle-median.png"));
  ASSERT_FALSE(off.isNull());
  ASSERT_EQ(off.size(), median.size());
  // The middle of the slice view (the window's left part): the same session and window/level, filtered.
  long changed = 0, total = 0;
  for (int y = off.height() / 3; y < 2 * off.height() / 3; ++y)
    for (int x = off.width() / 10; x < off.width() / 3; ++x, ++total)
      changed += std::abs(qRed(off.pixel(x, y)) - qRed(median.pixel(x, y))) > 2;
  EXPECT_GT(changed, total / 10) << changed << " of " << total;

  QProcess q;
  q.start(TRUSMESH_STUDIO, {QString::fromStdString(f.image), "--speckle", "blur", "--screenshot", run_path("x.png")});
  ASSERT_TRUE(q.waitForFinished(60000));
  EXPECT_EQ(q.exitCode(), 2);
  EXPECT_TRUE(QString(q.readAllStandardError()).contains("--speckle")) << "the option named";
}

}  // namespace
