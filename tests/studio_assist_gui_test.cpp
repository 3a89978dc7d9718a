// GUI tests of "Propose contours" in the studio (issue 12 item 3,
// app/studio/assist/proposal.h; label `gui`: under xvfb-run with Mesa's llvmpipe).
// On the phantom (core/synthetic/phantom.h at 0.6 mm voxels, written once per run with
// its demo session and phantom metadata, opened as a session) with the live
// fit's surface: P proposes runs that lie on the phantom's true surface and
// draws them dashed in confidence colours; Enter makes them contours (source
// Proposed, per-point confidence, on the slice) and the fit follows; Ctrl+Z
// restores the contours before; Esc and moving the slice leave the session
// as it was; a click on one run accepts only that one; without a surface P
// says what is missing. Proposing from 2–3 points clicked on the boundary in
// Draw mode (no surface needed; the clicks win over a surface; the stroke
// is consumed). The 3D view frames the contours and the surface once they
// appear, R shows the whole volume again, a refit never moves the camera
// (neither one the view placed nor one the user rotated).
#include "app/studio/views/colors.h"
#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"
#include "app/studio/assist/proposal.h"
#include "app/studio/session_model.h"
#include "app/studio/views/slice_view_widget.h"
#include "app/studio/views/volume_view_widget.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/geometry/surface_distance.h"
#include "io/image_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"
#include "support/studio_fixture.h"
#include "tests/support/plane_curves.h"

#include <gtest/gtest.h>

#include <QAction>
#include <QImage>
#include <QStatusBar>
#include <QTest>

#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using namespace trusmesh::testing;  // tests/support

// The phantom, made once per run: its volume and its demo session (with the
// "phantom" metadata, hence the beam) as files, and its true surface.
struct PhantomFiles : PhantomSessionFiles {  // "assist-phantom": the session naming the volume beside it
  std::string empty;  // the same without contours (the metadata, hence the beam, kept)
  std::unique_ptr<SurfaceDistance> truth;
  std::unique_ptr<MeshSlicer> slicer;  // of the truth
  PhantomMetadata metadata;
};

const PhantomFiles& phantom_files() {
  static const PhantomFiles files = [] {
    PhantomOptions o;
    o.spacing_mm = 0.5;  // coarse enough to be made in a few seconds, fine enough for the detector (docs/assist.md)
    o.threads = 2;
    Phantom p = make_phantom(o);
    PhantomFiles f;
    static_cast<PhantomSessionFiles&>(f) = write_phantom_session(p, "assist-phantom");
    Session s = f.written;
    f.empty = run_path("assist-phantom-empty.json").toStdString();
    s.contours.clear();
    io::write_session(f.empty, s);
    f.truth = std::make_unique<SurfaceDistance>(p.truth);
    f.slicer = std::make_unique<MeshSlicer>(p.truth);
    f.metadata = p.metadata;
    return f;
  }();
  return files;
}

std::string serialized(const Session& s) { return io::serialize_session(s); }

class StudioAssist : public trusmesh::testing::StudioTest {
 protected:
  ProposalController* proposals() { return w->proposals(); }
  const Session& session() { return w->sessionModel()->session(); }

  /// Opens the phantom's session, waits for its fit, goes to the next plane (N).
  void open_phantom() {
    const PhantomFiles& f = phantom_files();
    w->openSession(QString::fromStdString(f.session));
    ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
    settle(100);
    ASSERT_GE(session().contours.size(), 2u);
    ASSERT_TRUE(w->liveFit()->waitForFit(120000)) << "no fit";
    ASSERT_TRUE(w->fittedMesh().has_value());
    key(*w, Qt::Key_N);  // the least-supported plane: where proposing helps
    ASSERT_TRUE(w->liveFit()->lastNextPlane().has_value());
    settle(50);
  }

  /// Opens the phantom's session without contours (no surface) and shows
  /// `plane`.
  void open_empty_phantom(const SlicePlane& plane) {
    w->openSession(QString::fromStdString(phantom_files().empty));
    ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
    settle(100);
    ASSERT_TRUE(session().contours.empty());
    ASSERT_FALSE(w->fittedMesh().has_value());
    w->coordinator()->setPlane(plane);
    settle(30);
  }

  /// A plane across the gland: through its centre, `deg` degrees from the
  /// transverse plane (across the probe axis) about the world x axis.
  static SlicePlane gland_plane(double deg) {
    const PhantomMetadata& md = phantom_files().metadata;
    const Eigen::Vector3d n = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitX()) * md.probe_axis.normalized();
    return SlicePlane::from_plane(Plane{md.center, n});
  }

  /// Draw mode (D), then a click at each plane point (mm; sub-pixel).
  void click_points(const std::vector<Eigen::Vector2d>& points) {
    key(*w, Qt::Key_D);
    ASSERT_EQ(w->coordinator()->tool(), StudioTool::Draw);
    for (const Eigen::Vector2d& p : points) {
      const QPointF at = local_of_plane(p);
      ASSERT_TRUE(QRectF(view()->rect()).contains(at)) << "a click off the view";
      trusmesh::testing::mouse(view(), QEvent::MouseMove, at, Qt::NoButton, Qt::NoButton);
      trusmesh::testing::mouse(view(), QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
      trusmesh::testing::mouse(view(), QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton);
      settle(5);
    }
  }

  /// The share of the pending runs' points within 1 mm of the truth, and their number.
  std::pair<double, long> precision() {
    long points = 0, within = 0;
    for (const ProposedRun& r : proposals()->runs())
      for (const Eigen::Vector3d& p : r.world) {
        ++points;
        if (phantom_files().truth->distance(p) <= 1.0) ++within;
      }
    return {points ? static_cast<double>(within) / points : 0.0, points};
  }

  /// P, and waits for the runs.
  void propose() {
    key(*w, Qt::Key_P);
    ASSERT_TRUE(proposals()->busy() || proposals()->pending()) << w->statusBar()->currentMessage().toStdString();
    ASSERT_TRUE(proposals()->waitForProposal(60000));
    settle(30);
    ASSERT_TRUE(proposals()->pending()) << "no runs: " << w->statusBar()->currentMessage().toStdString();
  }

  /// The overlay's pixels: of every point along the pending runs on screen,
  /// how many show the run's colour there (its confidence colour), with the
  /// number of samples.
  std::pair<int, int> run_colour_hits(const QImage& img, const std::vector<ProposedRun>& runs) {
    const SliceView& sv = view()->view();
    const double min_c = proposals()->options().min_confidence;
    int hits = 0, samples = 0;
    for (const ProposedRun& r : runs)
      for (size_t i = 0; i + 1 < r.plane.size(); ++i)
        for (double t = 0; t < 1; t += 0.25) {
          const Eigen::Vector2d s = sv.plane_to_screen(r.plane[i] + t * (r.plane[i + 1] - r.plane[i]));
          const int x = static_cast<int>(s.x()), y = static_cast<int>(s.y());
          if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
          ++samples;
          const auto c = confidence_color((1 - t) * r.confidence[i] + t * r.confidence[i + 1], min_c);
          const QRgb q = img.pixel(x, y);
          if (std::abs(qRed(q) - 255 * c[0]) < 50 && std::abs(qGreen(q) - 255 * c[1]) < 50 &&
              std::abs(qBlue(q) - 255 * c[2]) < 50)
            ++hits;
        }
    return {hits, samples};
  }
};

TEST_F(StudioAssist, ProposeFindsRunsOnTheTrueBoundaryAndDrawsThemDashed) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const std::string before = serialized(session());
  view()->renderNow();
  const QImage plain = view()->grabFramebuffer();

  ASSERT_NO_FATAL_FAILURE(propose());
  EXPECT_TRUE(proposals()->usedBeam()) << "the session's phantom metadata gives the beam";
  EXPECT_EQ(serialized(session()), before) << "proposing does not touch the session";
  EXPECT_TRUE(w->action("finish")->isEnabled()) << "Enter accepts";
  EXPECT_TRUE(w->action("cancel")->isEnabled()) << "Esc discards";
  EXPECT_TRUE(w->statusBar()->currentMessage().contains(" mm")) << w->statusBar()->currentMessage().toStdString();

  // The runs lie on the phantom's true surface, on this slice.
  const auto& runs = proposals()->runs();
  const SlicePlane& plane = w->coordinator()->plane();
  long points = 0, within = 0;
  for (const ProposedRun& r : runs) {
    EXPECT_GE(r.length_mm, 8.0);
    ASSERT_EQ(r.world.size(), r.confidence.size());
    for (size_t k = 0; k < r.world.size(); ++k) {
      EXPECT_LT(std::abs(plane.distance(r.world[k])), 1e-6);
      ++points;
      if (phantom_files().truth->distance(r.world[k]) <= 1.0) ++within;
    }
  }
  ASSERT_GT(points, 0);
  EXPECT_GE(static_cast<double>(within) / points, 0.90) << within << " of " << points << " points within 1 mm";
  std::printf("proposed: %zu runs, %ld points, %.1f %% within 1 mm of the truth, %.0f ms in the worker\n", runs.size(),
              points, 100.0 * within / points, proposals()->lastMs());

  // Drawn: along the runs the confidence colours (dashes) where there were
  // none before, and gaps between the dashes.
  view()->renderNow();
  const QImage shown = view()->grabFramebuffer();
  const auto [hits, samples] = run_colour_hits(shown, runs);
  const auto [hits_before, samples_before] = run_colour_hits(plain, runs);
  ASSERT_GT(samples, 20);
  std::printf("overlay: %d of %d samples along the runs in the run colours (before P: %d)\n", hits, samples, hits_before);
  if (const char* shot = std::getenv("TRUSMESH_ASSIST_SHOT")) shown.save(shot);  // to look at it
  EXPECT_GE(hits, samples * 35 / 100) << hits << " of " << samples << " samples along the runs in the run colours";
  EXPECT_LE(hits, samples * 90 / 100) << "not dashed: " << hits << " of " << samples;
  EXPECT_LE(hits_before, samples_before / 20) << "the colours were there before P";
}

TEST_F(StudioAssist, EnterAcceptsTheRunsTheFitFollowsAndUndoRestores) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const Session before = session();
  const auto fit_before = w->liveFit()->fittedOutcome();
  ASSERT_TRUE(fit_before);
  ASSERT_NO_FATAL_FAILURE(propose());
  const std::vector<ProposedRun> runs = proposals()->runs();
  const SlicePlane plane = w->coordinator()->plane();

  key(*w, Qt::Key_Return);
  EXPECT_FALSE(proposals()->pending());
  ASSERT_EQ(session().contours.size(), before.contours.size() + runs.size());
  for (size_t k = 0; k < runs.size(); ++k) {
    const Contour& c = session().contours[before.contours.size() + k];
    EXPECT_EQ(c.source_of(), ContourSource::Proposed);
    EXPECT_FALSE(c.closed);
    ASSERT_EQ(c.points.size(), runs[k].world.size());
    ASSERT_EQ(c.confidence.size(), c.points.size());
    for (size_t i = 0; i < c.points.size(); ++i) {
      EXPECT_EQ(c.points[i], runs[k].world[i]);
      EXPECT_NEAR(c.confidence[i], runs[k].confidence[i], 1e-12);
      EXPECT_GE(c.confidence[i], proposals()->options().min_confidence);
    }
    ASSERT_TRUE(c.plane.has_value());
    EXPECT_NEAR(std::abs(c.plane->normal.normalized().dot(plane.normal())), 1.0, 1e-9);
    EXPECT_NEAR(plane.distance(c.plane->origin), 0.0, 1e-6);
  }
  EXPECT_TRUE(w->sessionModel()->dirty());
  // The session file keeps them (source and confidence).
  const Session reread = io::parse_session(io::serialize_session(session()), "re-read");
  EXPECT_EQ(reread.contours.back().source_of(), ContourSource::Proposed);
  EXPECT_EQ(reread.contours.back().confidence.size(), reread.contours.back().points.size());

  // The live fit follows: a new final fit of the session with the new contours.
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  const auto fit_after = w->liveFit()->fittedOutcome();
  ASSERT_TRUE(fit_after);
  EXPECT_NE(fit_after, fit_before);
  EXPECT_EQ(fit_after->contours.size(), session().contours.size());
  EXPECT_EQ(fit_after->contours.back().source_of(), ContourSource::Proposed);

  // Ctrl+Z: the contours as before.
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(serialized(session()), serialized(before));
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  EXPECT_EQ(w->liveFit()->fittedOutcome()->contours.size(), before.contours.size());
}

TEST_F(StudioAssist, EscDiscardsAndLeavesTheSessionUnchanged) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const std::string before = serialized(session());
  const bool dirty = w->sessionModel()->dirty();
  const bool could_undo = w->sessionModel()->canUndo();
  ASSERT_NO_FATAL_FAILURE(propose());
  view()->renderNow();
  const std::vector<ProposedRun> runs = proposals()->runs();
  EXPECT_GT(run_colour_hits(view()->grabFramebuffer(), runs).first, 0);

  key(*w, Qt::Key_Escape);
  EXPECT_FALSE(proposals()->pending());
  EXPECT_EQ(serialized(session()), before);
  EXPECT_EQ(w->sessionModel()->dirty(), dirty);
  EXPECT_EQ(w->sessionModel()->canUndo(), could_undo);
  // The overlay is gone; Enter now adds nothing.
  view()->renderNow();
  const auto [hits, samples] = run_colour_hits(view()->grabFramebuffer(), runs);
  EXPECT_LE(hits, samples / 20);
  key(*w, Qt::Key_Return);
  EXPECT_EQ(serialized(session()), before);
}

TEST_F(StudioAssist, MovingTheSliceDiscardsThePendingRuns) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const std::string before = serialized(session());
  ASSERT_NO_FATAL_FAILURE(propose());
  key(*w, Qt::Key_A);  // axial through the same origin: another plane
  EXPECT_FALSE(proposals()->pending());
  key(*w, Qt::Key_Return);
  EXPECT_EQ(serialized(session()), before);
  // A proposal still in flight when the slice moves is dropped too.
  key(*w, Qt::Key_N);
  key(*w, Qt::Key_P);
  key(*w, Qt::Key_S);
  ASSERT_TRUE(proposals()->waitForProposal(60000));
  settle(50);
  EXPECT_FALSE(proposals()->pending());
  EXPECT_EQ(serialized(session()), before);
}

TEST_F(StudioAssist, AClickOnARunAcceptsOnlyThatRun) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const size_t n_before = session().contours.size();
  ASSERT_NO_FATAL_FAILURE(propose());
  const std::vector<ProposedRun> runs = proposals()->runs();
  // The middle point of the first run that is on screen.
  int chosen = -1;
  QPointF at;
  for (size_t k = 0; k < runs.size() && chosen < 0; ++k) {
    const Eigen::Vector2d mid = runs[k].plane[runs[k].plane.size() / 2];
    const QPointF p = local_of_plane(mid);
    if (view()->rect().contains(p.toPoint()) && proposals()->runAt(mid, 0.01) == static_cast<int>(k)) {
      chosen = static_cast<int>(k);
      at = p;
    }
  }
  ASSERT_GE(chosen, 0) << "no run on screen";
  const SlicePlane plane = w->coordinator()->plane();
  QTest::mouseClick(view(), Qt::LeftButton, Qt::NoModifier, at.toPoint());
  settle(30);
  ASSERT_EQ(session().contours.size(), n_before + 1);
  EXPECT_EQ(session().contours.back().points, runs[static_cast<size_t>(chosen)].world);
  EXPECT_EQ(session().contours.back().source_of(), ContourSource::Proposed);
  EXPECT_EQ(proposals()->runs().size(), runs.size() - 1);
  EXPECT_EQ(proposals()->pending(), runs.size() > 1);
  // The click did not tilt the slice.
  EXPECT_LT((w->coordinator()->plane().normal() - plane.normal()).norm(), 1e-12);
}

TEST_F(StudioAssist, WithoutASurfacePSaysWhatIsMissing) {
  open_image(phantom_files().image);  // a new session: no contours, no surface
  const std::string before = serialized(session());
  key(*w, Qt::Key_P);
  EXPECT_FALSE(proposals()->busy());
  EXPECT_FALSE(proposals()->pending());
  QString m = w->statusBar()->currentMessage();
  EXPECT_TRUE(m.contains("no fitted surface")) << m.toStdString();
  EXPECT_TRUE(m.contains("click 2–3 points on the boundary")) << m.toStdString();
  EXPECT_TRUE(m.contains("2 planes")) << m.toStdString();
  EXPECT_EQ(serialized(session()), before);
  EXPECT_FALSE(w->sessionModel()->dirty());
  EXPECT_TRUE(w->action("propose")->toolTip().contains("2–3 points")) << w->action("propose")->toolTip().toStdString();
  // One click is not enough: P says so and keeps it.
  const SliceView& sv = view()->view();
  click_points({sv.screen_to_plane(view()->toScreen(QPointF(view()->width() * 0.5, view()->height() * 0.5)))});
  key(*w, Qt::Key_P);
  EXPECT_FALSE(proposals()->busy());
  m = w->statusBar()->currentMessage();
  EXPECT_TRUE(m.contains("1 point clicked")) << m.toStdString();
  EXPECT_EQ(view()->drawingTool().points().size(), 1u);
  EXPECT_EQ(serialized(session()), before);
}

TEST_F(StudioAssist, ClicksOnTheBoundaryProposeBeforeASurfaceExists) {
  const SlicePlane plane = gland_plane(0);
  ASSERT_NO_FATAL_FAILURE(open_empty_phantom(plane));
  const std::string before = serialized(session());
  // Three clicks on the true boundary of this slice.
  const std::vector<Eigen::Vector2d> cut = surface_prior(*phantom_files().slicer, plane);
  ASSERT_GE(cut.size(), 20u);
  ASSERT_NO_FATAL_FAILURE(click_points(trusmesh::test::three_points(cut)));
  ASSERT_EQ(view()->drawingTool().points().size(), 3u);

  ASSERT_NO_FATAL_FAILURE(propose());
  EXPECT_EQ(proposals()->lastPrior(), ProposalController::Prior::Clicks);
  EXPECT_TRUE(proposals()->usedBeam());
  EXPECT_FALSE(view()->drawingTool().active()) << "the clicks were consumed";
  EXPECT_EQ(serialized(session()), before) << "no contour from the clicks, nothing accepted yet";
  EXPECT_TRUE(w->action("finish")->isEnabled());
  const auto [prec, points] = precision();
  std::printf("from 3 clicks, no surface: %zu runs, %ld points, %.1f %% within 1 mm of the truth\n",
              proposals()->runs().size(), points, 100 * prec);
  EXPECT_GT(points, 100);
  EXPECT_GE(prec, 0.95);
  if (const char* shot = std::getenv("TRUSMESH_PROPOSE_SHOT")) {
    // docs/img/propose-clicks.png: the slice view about the gland (the
    // truth's cut + 8 mm), the dashed runs with their lengths.
    view()->renderNow();
    const QImage fb = view()->grabFramebuffer();
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Eigen::Vector2d& p : cut) {
      const Eigen::Vector2d sc = view()->view().plane_to_screen(p);
      x0 = std::min(x0, sc.x()), y0 = std::min(y0, sc.y()), x1 = std::max(x1, sc.x()), y1 = std::max(y1, sc.y());
    }
    const double m = 8.0 / view()->view().mm_per_px;
    const QRect crop = QRect(QPoint(static_cast<int>(x0 - m), static_cast<int>(y0 - m)),
                             QPoint(static_cast<int>(x1 + m), static_cast<int>(y1 + m)))
                           .intersected(fb.rect());
    fb.copy(crop).save(shot);
  }

  // Enter accepts them all: proposed contours on this slice, one undo step.
  const std::vector<ProposedRun> runs = proposals()->runs();
  key(*w, Qt::Key_Return);
  EXPECT_FALSE(proposals()->pending());
  ASSERT_EQ(session().contours.size(), runs.size());
  for (size_t k = 0; k < runs.size(); ++k) {
    const Contour& c = session().contours[k];
    EXPECT_EQ(c.source_of(), ContourSource::Proposed);
    EXPECT_EQ(c.points, runs[k].world);
    ASSERT_TRUE(c.plane.has_value());
    EXPECT_NEAR(plane.distance(c.plane->origin), 0.0, 1e-6);
  }
  key(*w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(serialized(session()), before);
}

TEST_F(StudioAssist, ClicksWinOverTheSurface) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  const SlicePlane plane = gland_plane(35);
  w->coordinator()->setPlane(plane);
  settle(30);
  const std::string before = serialized(session());
  const std::vector<Eigen::Vector2d> cut = surface_prior(*phantom_files().slicer, plane);
  ASSERT_NO_FATAL_FAILURE(click_points(trusmesh::test::three_points(cut)));
  ASSERT_NO_FATAL_FAILURE(propose());
  EXPECT_EQ(proposals()->lastPrior(), ProposalController::Prior::Clicks);
  EXPECT_FALSE(view()->drawingTool().active());
  EXPECT_EQ(serialized(session()), before);
  const auto [prec, points] = precision();
  std::printf("from 3 clicks, with a surface: %ld points, %.1f %% within 1 mm\n", points, 100 * prec);
  EXPECT_GE(prec, 0.95);
  // Esc: nothing changed; P again without clicks searches along the surface.
  key(*w, Qt::Key_Escape);
  EXPECT_FALSE(proposals()->pending());
  EXPECT_EQ(serialized(session()), before);
  ASSERT_NO_FATAL_FAILURE(propose());
  EXPECT_EQ(proposals()->lastPrior(), ProposalController::Prior::Surface);
}

// --- the 3D view's framing --------------------------------------------------------

/// The fractions of the 3D viewport's width and height that `box` (world mm)
/// spans when projected, and whether it lies wholly inside the viewport.
struct Projection {
  double width = 0, height = 0;
  bool inside = false;
};

Projection project(VolumeViewWidget* v3, const Eigen::AlignedBox3d& box) {
  vtkRenderer* r = v3->renderer();
  const int* size = r->GetSize();
  double lo[2] = {1e18, 1e18}, hi[2] = {-1e18, -1e18};
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    r->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
    r->WorldToDisplay();
    const double* d = r->GetDisplayPoint();
    for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], d[a]), hi[a] = std::max(hi[a], d[a]);
  }
  const int* origin = r->GetOrigin();
  Projection out;
  out.width = (hi[0] - lo[0]) / size[0];
  out.height = (hi[1] - lo[1]) / size[1];
  out.inside = lo[0] >= origin[0] && lo[1] >= origin[1] && hi[0] <= origin[0] + size[0] && hi[1] <= origin[1] + size[1];
  return out;
}

Eigen::AlignedBox3d contours_box(const Session& s) {
  Eigen::AlignedBox3d box;
  for (const Contour& c : s.contours)
    for (const Eigen::Vector3d& p : c.points) box.extend(p);
  return box;
}

Eigen::AlignedBox3d volume_box(const Volume& v) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : grid_corners(v.grid)) box.extend(p);
  return box;
}

std::array<double, 9> camera_of(VolumeViewWidget* v3) {
  vtkCamera* cam = v3->renderer()->GetActiveCamera();
  std::array<double, 9> c{};
  cam->GetPosition(&c[0]);
  cam->GetFocalPoint(&c[3]);
  cam->GetViewUp(&c[6]);
  return c;
}

/// The fraction of the 3D view's height spanned by the contours' pixels:
/// the rows where the frame differs from one with every contour hidden.
double contour_pixel_rows(VolumeViewWidget* v3, SessionModel* model) {
  v3->renderNow();
  const QImage with = v3->grabFramebuffer();
  for (const Contour& c : model->session().contours) model->setVisible(c.id, false);
  v3->renderNow();
  const QImage without = v3->grabFramebuffer();
  for (const Contour& c : model->session().contours) model->setVisible(c.id, true);
  v3->renderNow();
  int top = with.height(), bottom = -1;
  for (int y = 0; y < with.height(); ++y)
    for (int x = 0; x < with.width(); ++x) {
      const QRgb a = with.pixel(x, y), b = without.pixel(x, y);
      if (std::abs(qRed(a) - qRed(b)) + std::abs(qGreen(a) - qGreen(b)) + std::abs(qBlue(a) - qBlue(b)) > 90) {
        top = std::min(top, y), bottom = std::max(bottom, y);
        break;
      }
    }
  return bottom >= top ? static_cast<double>(bottom - top + 1) / with.height() : 0.0;
}

TEST_F(StudioAssist, TheThreeDViewFramesTheContoursAndSurfaceOnceAndRShowsTheVolume) {
  const PhantomFiles& f = phantom_files();
  w->openSession(QString::fromStdString(f.session));
  ASSERT_TRUE(wait_loaded(*w)) << w->lastError().toStdString();
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  settle(50);
  VolumeViewWidget* v3 = w->volumeView();
  v3->renderNow();
  EXPECT_EQ(v3->autoFrame(), VolumeViewWidget::AutoFrame::Off) << "contours and the final surface framed";
  EXPECT_GE(v3->contentFramings(), 1);
  const Eigen::AlignedBox3d contours = contours_box(session());
  const Projection framed = project(v3, contours);
  const Projection content = project(v3, v3->contentBounds());
  const Projection vol_framed = project(v3, volume_box(volume()));
  const double rows = contour_pixel_rows(v3, w->sessionModel());
  if (const char* d = std::getenv("TRUSMESH_FRAME_SHOTS")) v3->grabFramebuffer().save(QString(d) + "/framed.png");
  std::printf("framed: the contours' box spans %.0f %% x %.0f %% of the 3D view (contours + surface %.0f %% x %.0f %%), "
              "contour pixels %.0f %% of its rows; the volume's box %.0f %% x %.0f %%\n",
              100 * framed.width, 100 * framed.height, 100 * content.width, 100 * content.height, 100 * rows,
              100 * vol_framed.width, 100 * vol_framed.height);
  // The 3D view is narrow (about 420 x 820 px in the 1400 x 900 window):
  // the box fills its width, the limiting direction, within the margin.
  EXPECT_TRUE(content.inside) << "the contours and the surface are all in view";
  EXPECT_GT(std::max(content.width, content.height), 0.75) << "framed tightly";
  EXPECT_GT(std::max(framed.width, framed.height), 0.7);
  EXPECT_GT(framed.height, 0.3);
  EXPECT_GT(rows, 0.25);
  const auto cam_framed = camera_of(v3);

  // A refit (a contour removed, then undone) does not move it.
  const int last = session().contours.back().id;
  w->sessionModel()->removeContour(last);
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  v3->renderNow();
  EXPECT_EQ(camera_of(v3), cam_framed) << "a refit moved the framed camera";

  // R: the whole volume's box in view, the contours smaller.
  key(*w, Qt::Key_R);
  settle(30);
  v3->renderNow();
  if (const char* d = std::getenv("TRUSMESH_FRAME_SHOTS")) v3->grabFramebuffer().save(QString(d) + "/reset.png");
  const Projection whole = project(v3, volume_box(volume()));
  const Projection small = project(v3, contours);
  std::printf("after R: the volume's box spans %.0f %% x %.0f %% (inside: %d), the contours' %.0f %% x %.0f %%\n",
              100 * whole.width, 100 * whole.height, whole.inside, 100 * small.width, 100 * small.height);
  EXPECT_TRUE(whole.inside) << "R shows the whole volume";
  EXPECT_LT(small.height, 0.6 * framed.height);
  const double rows_r = contour_pixel_rows(v3, w->sessionModel());
  std::printf("after R: contour pixels %.0f %% of the rows\n", 100 * rows_r);
  EXPECT_LT(rows_r, 0.6 * rows);
  // ... and stays so through a refit.
  const auto cam_r = camera_of(v3);
  w->sessionModel()->undo();
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  v3->renderNow();
  EXPECT_EQ(camera_of(v3), cam_r) << "a refit undid R";
}

TEST_F(StudioAssist, ARefitDoesNotMoveACameraTheUserRotated) {
  ASSERT_NO_FATAL_FAILURE(open_phantom());
  VolumeViewWidget* v3 = w->volumeView();
  v3->renderNow();
  const auto framed = camera_of(v3);
  const QPointF c(v3->width() * 0.5, v3->height() * 0.5);
  trusmesh::testing::drag(v3, c, c + QPointF(120, 40), Qt::LeftButton, Qt::NoModifier, 12);
  settle();
  v3->renderNow();
  const auto rotated = camera_of(v3);
  ASSERT_NE(rotated, framed) << "the drag did not rotate the camera";
  // Accepting proposed runs refits (the first final surface of nothing new).
  ASSERT_NO_FATAL_FAILURE(propose());
  key(*w, Qt::Key_Return);
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  v3->renderNow();
  EXPECT_EQ(camera_of(v3), rotated);
  // A new session frames its content again (what the user did before counts no more).
  w->openSession(QString::fromStdString(phantom_files().session));
  ASSERT_TRUE(wait_loaded(*w));
  ASSERT_TRUE(w->liveFit()->waitForFit(120000));
  v3->renderNow();
  EXPECT_NE(camera_of(v3), rotated);
  const Projection p = project(v3, contours_box(session()));
  EXPECT_GT(std::max(p.width, p.height), 0.7);
}

TEST_F(StudioAssist, ANewImageFramesTheFirstContourDrawn) {
  open_image(phantom_files().image);
  VolumeViewWidget* v3 = w->volumeView();
  v3->renderNow();
  EXPECT_EQ(v3->autoFrame(), VolumeViewWidget::AutoFrame::Contours);
  EXPECT_TRUE(project(v3, volume_box(volume())).inside);
  const auto whole = camera_of(v3);
  // A contour proposed from clicks appears: framed on it.
  const SlicePlane plane = gland_plane(0);
  w->coordinator()->setPlane(plane);
  settle(30);
  ASSERT_NO_FATAL_FAILURE(click_points(trusmesh::test::three_points(surface_prior(*phantom_files().slicer, plane))));
  ASSERT_NO_FATAL_FAILURE(propose());
  key(*w, Qt::Key_Return);
  ASSERT_FALSE(session().contours.empty());
  settle(50);
  v3->renderNow();
  EXPECT_NE(camera_of(v3), whole);
  EXPECT_NE(v3->autoFrame(), VolumeViewWidget::AutoFrame::Contours);
  const Projection p = project(v3, contours_box(session()));
  EXPECT_TRUE(p.inside);
  EXPECT_GT(std::max(p.width, p.height), 0.6);
}

}  // namespace
