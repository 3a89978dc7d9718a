// GUI tests of "Propose contours" in the studio (issue 12 item 3,
// app/studio/proposal.h; label `gui`: under xvfb-run with Mesa's llvmpipe).
// On the phantom (core/phantom.h at 0.6 mm voxels, written once per run with
// its demo session and phantom metadata, opened as a session) with the live
// fit's surface: P proposes runs that lie on the phantom's true surface and
// draws them dashed in confidence colours; Enter makes them contours (source
// Proposed, per-point confidence, on the slice) and the fit follows; Ctrl+Z
// restores the contours before; Esc and moving the slice leave the session
// as it was; a click on one run accepts only that one; without a surface P
// says what is missing.
#include "app/studio/live_fit.h"
#include "app/studio/main_window.h"
#include "app/studio/proposal.h"
#include "app/studio/session_model.h"
#include "app/studio/slice_view_widget.h"
#include "core/phantom.h"
#include "core/surface_distance.h"
#include "io/image_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"
#include "support/studio_fixture.h"

#include <gtest/gtest.h>

#include <QAction>
#include <QImage>
#include <QStatusBar>
#include <QTest>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

using namespace trusmesh;
using namespace trusmesh::studio;

namespace {

using trusmesh::testing::key;
using trusmesh::testing::run_path;
using trusmesh::testing::settle;
using trusmesh::testing::wait_loaded;

// The phantom, made once per run: its volume and its demo session (with the
// "phantom" metadata, hence the beam) as files, and its true surface.
struct PhantomFiles {
  std::string session;  // run_path: the session naming the volume beside it
  std::string image;
  std::unique_ptr<SurfaceDistance> truth;
};

const PhantomFiles& phantom_files() {
  static const PhantomFiles files = [] {
    PhantomOptions o;
    o.spacing_mm = 0.5;  // coarse enough to be made in a few seconds, fine enough for the detector (docs/assist.md)
    o.threads = 2;
    Phantom p = make_phantom(o);
    PhantomFiles f;
    f.image = run_path("assist-phantom.mha").toStdString();
    f.session = run_path("assist-phantom-session.json").toStdString();
    io::write_image(f.image, p.volume);
    Session s = p.session;
    io::set_phantom_metadata(s, p.metadata);  // as `trusmesh phantom` writes it: the probe's beam
    s.image = ImageRef{"assist-phantom.mha", io::sha256_file(f.image), {}};
    io::write_session(f.session, s);
    f.truth = std::make_unique<SurfaceDistance>(p.truth);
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
  key(*w, Qt::Key_P);
  EXPECT_FALSE(proposals()->busy());
  EXPECT_FALSE(proposals()->pending());
  const QString m = w->statusBar()->currentMessage();
  EXPECT_TRUE(m.contains("no fitted surface")) << m.toStdString();
  EXPECT_TRUE(m.contains("2 planes")) << m.toStdString();
  EXPECT_TRUE(session().contours.empty());
}

}  // namespace
