// The assisted-contouring loop in-process (core/assist/assist.h): on the phantom at
// the clinical difficulty (coarse voxels, two seeds), from 2 of the demo
// session's hand-drawn partial contours on two planes, K planes visited: the
// accepted points lie on the true surface (>= 95 % within 1 mm) and seldom
// where the phantom's visibility query says the boundary cannot be seen;
// the new contours are "proposed", carry a confidence per point and their
// plane; the record per plane; progress, cancel, determinism, a volume with
// nothing to see, and bad options. The end-to-end target (docs/assist.md):
// from the 2 hand contours plus 8 assisted planes, 3 seeds, the accepted
// points are not biased inwards and the surface meets mean <= 0.8 mm and
// Dice >= 0.93, closer than with the detector's own defaults.
#include "core/assist/assist.h"
#include "core/study/assist_score.h"

#include "core/study/evaluate.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/synthetic/phantom_visibility.h"
#include "io/shape_model_io.h"
#include "io/speckle.h"
#include "tests/support/phantoms.h"
#include "tests/support/proposal_scores.h"
#include "tests/support/plane_curves.h"
#include "vspring/errors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

using namespace trusmesh;

namespace {

/// The clinical phantom at 0.6 mm for a seed, built once per seed.
const Phantom& phantom(unsigned seed) { return trusmesh::test::cached_phantom(seed, 0.6, PhantomDifficulty::Clinical); }

/// The demo session's first contour and the first one on a plane at least
/// 45 degrees from its plane: two hand-drawn partial contours on two planes.
Session two_hand_contours(const Phantom& ph) {
  Session s = ph.session;
  const std::vector<Contour> all = s.contours;
  s.contours.clear();
  s.contours.push_back(all.at(0));
  const Eigen::Vector3d n0 = all[0].plane->normal;
  for (size_t i = 1; i < all.size(); ++i)
    if (all[i].plane && std::abs(all[i].plane->normal.dot(n0)) < std::cos(45.0 * 3.14159265358979 / 180)) {
      s.contours.push_back(all[i]);
      break;
    }
  EXPECT_EQ(s.contours.size(), 2u);
  return s;
}

AssistOptions options_for(const Phantom& ph, int planes) {
  AssistOptions o;
  o.planes = planes;
  o.beam = trusmesh::test::beam_of(ph);
  o.fit.prior = io::shipped_prior();  // from 2 partial contours the fit needs the shape prior (docs/assist.md)
  o.filter = [](std::vector<float>& px, const SliceGrid& g) {
    reduce_speckle(SpeckleFilter::median, px, g.width, g.height, g.spacing);
  };
  return o;
}

}  // namespace

TEST(Assist, AcceptedPointsLieOnTheVisibleBoundary) {
  long points = 0, within = 0, hidden = 0;
  double visible = 0, covered = 0;
  for (unsigned seed : {1u, 2u}) {
    const Phantom& ph = phantom(seed);
    const Session in = two_hand_contours(ph);
    int progress_calls = 0;
    const AssistResult r = run_assist(ph.volume, in, options_for(ph, 4), [&](const AssistProgress& p) {
      EXPECT_EQ(p.step, progress_calls - 1);
      EXPECT_EQ(p.planes, 4);
      EXPECT_EQ(p.plane == nullptr, p.step == -1);
      ++progress_calls;
      return true;
    });
    EXPECT_FALSE(r.cancelled);
    EXPECT_EQ(progress_calls, 5);
    ASSERT_EQ(r.planes.size(), 4u);
    EXPECT_GT(r.accepted_contours(), 0) << "seed " << seed;

    // The input's contours come first, unchanged; then the proposed ones.
    ASSERT_EQ(r.session.contours.size(), in.contours.size() + static_cast<size_t>(r.accepted_contours()));
    for (size_t i = 0; i < in.contours.size(); ++i) {
      EXPECT_EQ(r.session.contours[i].points, in.contours[i].points);
      EXPECT_EQ(r.session.contours[i].source_of(), ContourSource::Hand);
    }
    std::set<int> ids;
    for (const Contour& c : r.session.contours) EXPECT_TRUE(ids.insert(c.id).second) << "repeated id " << c.id;
    std::map<int, const AssistPlane*> plane_of;
    for (const AssistPlane& p : r.planes) {
      for (int id : p.accepted_ids) plane_of[id] = &p;
      EXPECT_EQ(p.run_mm.size(), p.run_confidence.size());
      for (double L : p.run_mm) EXPECT_GE(L, 8.0);
      // Accepted: the runs trimmed and split where the beam grazes, each >= 8 mm, no longer than what was proposed.
      ASSERT_EQ(p.accepted_ids.size(), p.accepted_run_mm.size());
      double len = 0, proposed = 0;
      for (double L : p.accepted_run_mm) {
        len += L;
        EXPECT_GE(L, 8.0);
      }
      for (double L : p.run_mm) proposed += L;
      EXPECT_NEAR(p.accepted_mm, len, 1e-9);
      EXPECT_LE(p.accepted_mm, proposed + 1e-9);
    }
    for (size_t i = in.contours.size(); i < r.session.contours.size(); ++i) {
      const Contour& c = r.session.contours[i];
      EXPECT_EQ(c.source_of(), ContourSource::Proposed);
      EXPECT_FALSE(c.closed);
      ASSERT_EQ(c.confidence.size(), c.points.size());
      for (double x : c.confidence) EXPECT_TRUE(x >= 0.5 && x <= 1.0) << x;
      ASSERT_TRUE(c.plane);
      ASSERT_TRUE(plane_of.count(c.id));
      EXPECT_LT((c.plane->normal - plane_of[c.id]->plane.normal).norm(), 1e-12);
      for (const auto& p : c.points) EXPECT_LT(std::abs((p - c.plane->origin).dot(c.plane->normal)), 1e-6);
      ASSERT_TRUE(c.uncertainty_mm);
      EXPECT_EQ(*c.uncertainty_mm, 0.5);
    }
    // The last plane's fit is the final fit, of the whole session.
    EXPECT_EQ(r.planes.back().fit.contours, static_cast<int>(r.session.contours.size()));
    EXPECT_EQ(r.initial_fit.contours, 2);

    if (seed == 1) {
      // Deterministic, and the progress callback stops it: the same first plane, alone.
      const AssistResult q = run_assist(ph.volume, in, options_for(ph, 4), [](const AssistProgress& p) { return p.step < 0; });
      EXPECT_TRUE(q.cancelled);
      ASSERT_EQ(q.planes.size(), 1u);
      EXPECT_EQ(q.planes[0].accepted_ids, r.planes[0].accepted_ids);
      for (size_t i = 0; i < q.session.contours.size(); ++i) {
        EXPECT_EQ(q.session.contours[i].points, r.session.contours[i].points);
        EXPECT_EQ(q.session.contours[i].confidence, r.session.contours[i].confidence);
      }
      // Without a visibility query the whole cut counts as visible.
      const AssistScore plain = score_assist(q, ph.truth);
      EXPECT_EQ(plain.hidden, 0);
      ASSERT_EQ(plain.planes.size(), 1u);
      EXPECT_EQ(plain.planes[0].runs.size(), q.planes[0].accepted_ids.size());
      EXPECT_GT(plain.planes[0].visible_mm, 20.0);
      EXPECT_LE(plain.planes[0].covered_mm, plain.planes[0].visible_mm);
    }
    const PhantomVisibility vis(ph.metadata);  // from the metadata alone, as the CLI does
    const AssistScore s = score_assist(r, ph.truth, &vis);
    std::printf("seed %u: %d contours accepted, %.0f mm, %ld points, %.1f%% within 1 mm, %.2f%% invisible, coverage %.1f%%\n",
                seed, r.accepted_contours(), r.accepted_mm(), s.points, 100 * s.precision(), 100 * s.hidden_fraction(),
                100 * s.coverage());
    points += s.points, within += s.within_1mm, hidden += s.hidden, visible += s.visible_mm, covered += s.covered_mm;
  }
  ASSERT_GT(points, 200);
  EXPECT_GE(static_cast<double>(within) / points, 0.95);
  // The invisible share (<= 2 %, the target's, with 8 planes) is asserted in
  // EndToEndFromTwoHandContoursAndEightPlanes: after 4 planes these two
  // seeds give 1.55 % (2.5 % before the detector's sharpness test, which
  // refuses the faded sectors' blends; docs/assist.md).
  EXPECT_LE(static_cast<double>(hidden) / points, 0.025);
  std::printf("both seeds: %ld points, %.1f%% within 1 mm, %.2f%% invisible, coverage %.1f%%\n", points,
              100.0 * within / points, 100.0 * hidden / points, 100 * covered / std::max(1e-9, visible));
}

// The end-to-end target of issue 12 (docs/assist.md, "The end-to-end
// target"): 2 hand contours + 8 assisted planes on three seeds. With the
// loop's detector settings (assist_detector_options) the accepted points sit
// on the boundary on average (with the detector's defaults they lay about
// 0.5 mm inside, and the surface with them), and the surfaces meet mean <=
// 0.8 mm and Dice >= 0.93, closer to the truth than with the defaults.
TEST(Assist, EndToEndFromTwoHandContoursAndEightPlanes) {
  double mean_new = 0, mean_old = 0, dice_new = 0, hausdorff_new = 0, offset_new = 0, offset_old = 0;
  long points = 0, within = 0, hidden = 0;
  const std::vector<unsigned> seeds = {1u, 2u, 3u};
  for (unsigned seed : seeds) {
    const Phantom& ph = phantom(seed);
    const Session in = two_hand_contours(ph);
    const Reference ref(ph.truth);
    AssistOptions o = options_for(ph, 8);
    const AssistResult r = run_assist(ph.volume, in, o);
    o.detector = BoundaryDetectorOptions{};  // the detector's own defaults, for comparison
    const AssistResult d = run_assist(ph.volume, in, o);
    const Evaluation e = ref.evaluate(vspring::triangulate(r.final_fit.mesh));
    const Evaluation f = ref.evaluate(vspring::triangulate(d.final_fit.mesh));
    const auto [off, n] = trusmesh::test::signed_offset(r, MeshSlicer(ph.truth));
    const auto [off_old, n_old] = trusmesh::test::signed_offset(d, MeshSlicer(ph.truth));
    ASSERT_GT(n, 300) << "seed " << seed;
    ASSERT_GT(n_old, 100) << "seed " << seed;
    const PhantomVisibility vis(ph.metadata);
    const AssistScore s = score_assist(r, ph.truth, &vis);
    std::printf("seed %u: accepted %.0f mm, offset %+.3f mm (detector defaults %+.3f); surface mean %.3f mm, Hausdorff %.2f mm, "
                "Dice %.4f (detector defaults: %.3f, %.2f, %.4f)\n",
                seed, r.accepted_mm(), off, off_old, e.symmetric.mean, e.symmetric.max, e.dice, f.symmetric.mean,
                f.symmetric.max, f.dice);
    EXPECT_GE(e.dice, 0.93) << "seed " << seed;
    EXPECT_LE(e.symmetric.mean, 0.8) << "seed " << seed;
    mean_new += e.symmetric.mean / seeds.size(), mean_old += f.symmetric.mean / seeds.size();
    dice_new += e.dice / seeds.size(), hausdorff_new += e.symmetric.max / seeds.size();
    offset_new += off / seeds.size(), offset_old += off_old / seeds.size();
    points += s.points, within += s.within_1mm, hidden += s.hidden;
  }
  std::printf("seeds 1-3: mean %.3f mm (detector defaults %.3f), Hausdorff %.2f mm, Dice %.4f, offset %+.3f mm (%+.3f)\n",
              mean_new, mean_old, hausdorff_new, dice_new, offset_new, offset_old);
  EXPECT_LT(std::abs(offset_new), 0.25);  // on the boundary on average
  EXPECT_LT(offset_old, offset_new);      // the defaults' points lie farther inside
  EXPECT_LE(mean_new, 0.8);
  EXPECT_LT(mean_new, mean_old);
  EXPECT_GE(dice_new, 0.93);
  // Precision and refusal hold with 8 planes too.
  EXPECT_GE(static_cast<double>(within) / points, 0.95);
  EXPECT_LE(static_cast<double>(hidden) / points, 0.02);
}

/// A small volume (world mm, identity direction, 1 mm voxels, 40^3 from the
/// origin) and two crossing closed contours in it: enough to fit, nothing to see.
Volume small_volume() {
  Volume v;
  v.grid.size = {40, 40, 40};
  v.grid.spacing = Eigen::Vector3d::Ones();
  v.grid.origin = Eigen::Vector3d::Zero();
  v.grid.direction = Eigen::Matrix3d::Identity();
  v.data.assign(40 * 40 * 40, 100.0f);
  return v;
}

Session two_circles() {
  Session s;
  for (int k = 0; k < 2; ++k) {
    Contour c;
    c.id = k + 1;
    c.closed = true;
    c.plane = Plane{Eigen::Vector3d(20, 20, 20), k == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX()};
    for (int i = 0; i < 36; ++i) {
      const double a = 2 * 3.14159265358979 * i / 36;
      c.points.push_back(k == 0 ? Eigen::Vector3d(20 + 10 * std::cos(a), 20 + 10 * std::sin(a), 20)
                                : Eigen::Vector3d(20, 20 + 10 * std::cos(a), 20 + 10 * std::sin(a)));
    }
    s.contours.push_back(c);
  }
  return s;
}

TEST(Assist, BadInput) {
  const Volume v = small_volume();
  const Session in = two_circles();
  AssistOptions o;
  o.planes = 0;
  EXPECT_THROW(run_assist(v, in, o), std::invalid_argument);
  o = {};
  o.min_confidence = 1.5;
  EXPECT_THROW(run_assist(v, in, o), std::invalid_argument);
  o.min_confidence = std::nan("");
  EXPECT_THROW(run_assist(v, in, o), std::invalid_argument);
  o = {};
  o.pixel_mm = 0;
  EXPECT_THROW(run_assist(v, in, o), std::invalid_argument);
  o = {};
  o.min_beam_cos = 1;
  EXPECT_THROW(run_assist(v, in, o), std::invalid_argument);
  Session one = in;
  one.contours.resize(1);
  EXPECT_THROW(run_assist(v, one, AssistOptions{}), vspring::InputError);
}

TEST(Assist, CancelFlagStopsInTheFirstFit) {
  const std::atomic<bool> cancel{true};
  const AssistResult c = run_assist(small_volume(), two_circles(), AssistOptions{}, {}, &cancel);
  EXPECT_TRUE(c.cancelled);
  EXPECT_TRUE(c.planes.empty());
  EXPECT_EQ(c.session.contours.size(), 2u);
}

TEST(Assist, NothingToSeeAcceptsNothing) {
  // A flat volume: every plane is visited, nothing is proposed, the session is unchanged.
  const Volume v = small_volume();
  AssistOptions o;
  o.planes = 2;
  o.fit.levels = 0;
  const AssistResult r = run_assist(v, two_circles(), o);
  ASSERT_EQ(r.planes.size(), 2u);
  EXPECT_EQ(r.accepted_contours(), 0);
  EXPECT_EQ(r.session.contours.size(), 2u);
  // Visited planes count as support: the second is not the first again.
  EXPECT_GT((r.planes[0].target - r.planes[1].target).norm(), 1.0);
}

TEST(Assist, PlaneCutsVolume) {
  const Volume v = small_volume();
  const Eigen::Vector3d c(20, 20, 20);
  EXPECT_TRUE(plane_cuts_volume(v.grid, Plane{c, Eigen::Vector3d::UnitZ()}));
  EXPECT_FALSE(plane_cuts_volume(v.grid, Plane{c + Eigen::Vector3d(0, 0, 500), Eigen::Vector3d::UnitZ()}));
  EXPECT_FALSE(plane_cuts_volume(v.grid, Plane{c, Eigen::Vector3d::Zero()}));
  const SlicePlane sp = next_slice_plane(Plane{c, Eigen::Vector3d(0, 0, 2)}, Eigen::Vector3d(0, 1, 0.3));
  EXPECT_LT((sp.normal() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((sp.e2() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}
