// The assisted-contouring loop in-process (core/assist.h): on the phantom at
// the clinical difficulty (coarse voxels, two seeds), from 2 of the demo
// session's hand-drawn partial contours on two planes, K planes visited: the
// accepted points lie on the true surface (>= 95 % within 1 mm) and not where
// the phantom's visibility query says the boundary cannot be seen (<= 2 %);
// the new contours are "proposed", carry a confidence per point and their
// plane; the record per plane; progress, cancel, determinism, a volume with
// nothing to see, and bad options.
#include "core/assist.h"

#include "core/phantom.h"
#include "io/shape_model_io.h"
#include "io/speckle.h"
#include "vspring/errors.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

using namespace trusmesh;

namespace {

/// The clinical phantom at 0.6 mm for a seed, built once per seed.
const Phantom& phantom(unsigned seed) {
  static std::map<unsigned, Phantom> cache;
  auto it = cache.find(seed);
  if (it == cache.end()) {
    PhantomOptions o;
    apply_difficulty(o, PhantomDifficulty::Clinical);
    o.seed = seed;
    o.spacing_mm = 0.6;
    o.mesh_resolution = 48;
    o.threads = 2;
    it = cache.emplace(seed, make_phantom(o)).first;
  }
  return it->second;
}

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
  o.beam = BeamModel{ph.metadata.probe_origin, ph.metadata.probe_axis};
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
  EXPECT_LE(static_cast<double>(hidden) / points, 0.02);
  std::printf("both seeds: %ld points, %.1f%% within 1 mm, %.2f%% invisible, coverage %.1f%%\n", points,
              100.0 * within / points, 100.0 * hidden / points, 100 * covered / std::max(1e-9, visible));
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
