// The boundary detector of assisted contouring (core/assist/boundary_detector.h):
// a drawn image whose answer is known exactly (a dark disc, a bright ring,
// speckle, a shadowed wedge), then the phantom (fixed seed) on several
// planes through the gland with priors off the truth by +-3 mm and an ellipse
// through 3 truth points: precision against the true surface, refusal in the
// the parts the phantom's visibility query (core/synthetic/phantom_visibility.h) says
// cannot be seen (faded sectors, calcification shadows, a grazing beam),
// coverage of the visible boundary, run lengths, determinism; the studio's
// P before a surface exists (3 clicks on the boundary, clicks_prior) at the
// clinical preset over 5 seeds; and the helpers (priors, grids) and bad input.
#include "core/assist/boundary_detector.h"

#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/synthetic/phantom_visibility.h"
#include "core/geometry/surface_distance.h"
#include "io/speckle.h"
#include "tests/support/phantoms.h"
#include "tests/support/proposal_scores.h"
#include "tests/support/plane_curves.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

using namespace trusmesh;
using trusmesh::test::three_points;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// --- the drawn image --------------------------------------------------------

constexpr double kRadius = 15.0;  // mm, the disc's boundary (the ring's centre)

/// The direction of plane point p from the origin, degrees in [0, 360).
double direction_deg(const Eigen::Vector2d& p) {
  const double a = std::atan2(p.y(), p.x()) / kDeg;
  return a < 0 ? a + 360 : a;
}

/// A 60 x 60 mm image at 0.25 mm centred on the plane's origin: a dark disc
/// (60) of radius 15 mm, a bright ring (+150, Gaussian sigma 0.5 mm) on its
/// edge, tissue (130) outside, multiplicative speckle (fixed seed). Within
/// the wedge of directions (shadow_from, shadow_to) degrees everything beyond
/// 8 mm from the centre is shadowed (x 0.15).
SliceImage drawn_image(double shadow_from = 0, double shadow_to = 0, unsigned seed = 3) {
  SliceImage im;
  im.grid.spacing = 0.25;
  im.grid.width = im.grid.height = 241;
  im.grid.origin = Eigen::Vector2d(-30, -30);
  std::mt19937 rng(seed);
  std::gamma_distribution<double> speckle(6.0, 1.0 / 6.0);  // mean 1, CV ~0.4
  im.pixels.resize(static_cast<size_t>(im.grid.width) * im.grid.height);
  for (int j = 0; j < im.grid.height; ++j)
    for (int i = 0; i < im.grid.width; ++i) {
      const Eigen::Vector2d p = im.grid.point(i, j);
      const double r = p.norm();
      const double a = direction_deg(p);
      double v = (r < kRadius ? 60.0 : 130.0) + 150.0 * std::exp(-0.5 * std::pow((r - kRadius) / 0.5, 2));
      if (a > shadow_from && a < shadow_to && r > 8.0) v *= 0.15;
      im.pixels[static_cast<size_t>(j) * im.grid.width + i] = static_cast<float>(v * speckle(rng));
    }
  im.raw = im.pixels;
  return im;
}

/// Like drawn_image(), but the wedge of directions (fade_from, fade_to)
/// degrees is faded as the phantom fades a sector (core/synthetic/phantom_image.cpp):
/// no bright ring there, and the tissue next to the disc at the disc's level,
/// blended into the tissue's over 5-11 mm beyond the boundary (a smoothstep).
/// The end of the blend is a step of the full contrast, 6 mm wide, centred
/// 8 mm outside the boundary: the ramp the sharpness test refuses.
SliceImage faded_image(double fade_from, double fade_to, unsigned seed = 3) {
  SliceImage im = drawn_image(0, 0, seed);
  std::mt19937 rng(seed + 100);
  std::gamma_distribution<double> speckle(6.0, 1.0 / 6.0);
  for (int j = 0; j < im.grid.height; ++j)
    for (int i = 0; i < im.grid.width; ++i) {
      const Eigen::Vector2d p = im.grid.point(i, j);
      const double r = p.norm();
      const double a = direction_deg(p);
      if (!(a > fade_from && a < fade_to)) continue;
      const double t = std::clamp((r - kRadius - 5.0) / 6.0, 0.0, 1.0);
      const double v = 60.0 + 70.0 * t * t * (3 - 2 * t);
      im.pixels[static_cast<size_t>(j) * im.grid.width + i] = static_cast<float>(v * speckle(rng));
    }
  im.raw = im.pixels;
  return im;
}

std::vector<Eigen::Vector2d> circle(double r, int n = 96, Eigen::Vector2d c = Eigen::Vector2d::Zero()) {
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < n; ++k) out.push_back(c + r * Eigen::Vector2d(std::cos(2 * kPi * k / n), std::sin(2 * kPi * k / n)));
  return out;
}

// --- the phantom ------------------------------------------------------------

/// The phantom at its default difficulty (no preset), seed 3, 0.5 mm voxels.
const Phantom& phantom() { return trusmesh::test::cached_phantom(3, 0.5); }

/// Planes through the gland (tests/support/phantoms.h) in this test's order:
/// through the centre across the probe axis, sagittal, coronal-like, the two
/// oblique ones; then the off-centre ones towards the base and the apex.
std::vector<SlicePlane> test_planes(const Phantom& ph) {
  const std::vector<SlicePlane> p = trusmesh::test::gland_planes(ph);
  return {p[0], p[3], p[4], p[5], p[6], p[1], p[2]};
}

/// Where the phantom's boundary cannot be made out (faded sectors,
/// calcification shadows, a grazing beam, outside the fan): the phantom's own
/// visibility query (core/synthetic/phantom_visibility.h), built once per phantom.
const PhantomVisibility& visibility(const Phantom& ph) {
  static const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
  return vis;
}

bool hidden(const Phantom& ph, const Eigen::Vector3d& p) { return !visibility(ph).visible(p); }

/// The truth's cut as a prior (plane mm).
std::vector<Eigen::Vector2d> truth_cut(const MeshSlicer& slicer, const SlicePlane& plane) {
  return surface_prior(slicer, plane);
}


/// What the phantom tests measure over a set of proposals.
struct Score {
  long points = 0, within_1mm = 0, hidden = 0;
  double visible_mm = 0, covered_mm = 0;
  double shortest_run = 1e9;
};

/// Scores one plane's proposal: each run point against the truth surface and
/// the hidden parts; coverage of the truth cut's visible part (sampled every
/// 0.5 mm, where the visibility query says it is visible; covered where a
/// run point lies within 1.5 mm).
void score_plane(const BoundaryProposal& prop, const SlicePlane& plane, const std::vector<Eigen::Vector2d>& cut,
                 const SurfaceDistance& dist, const Phantom& ph, Score& s) {
  std::vector<Eigen::Vector2d> pts;
  for (const auto& run : prop.runs) {
    s.shortest_run = std::min(s.shortest_run, run.length_mm);
    for (size_t k = 0; k < run.world.size(); ++k) {
      ++s.points;
      if (dist.distance(run.world[k]) <= 1.0) ++s.within_1mm;
      if (hidden(ph, run.world[k])) ++s.hidden;
      pts.push_back(run.plane[k]);
    }
  }
  const auto [visible, covered] =
      trusmesh::test::visible_and_covered(cut, plane, pts, [&](const Eigen::Vector3d& w) { return !hidden(ph, w); });
  s.visible_mm += visible;  // outside the fan counts as hidden too
  s.covered_mm += covered;
}

/// Samples, speckle-reduces (median) and detects on one plane.
BoundaryProposal propose(const Phantom& ph, const SlicePlane& plane, const std::vector<Eigen::Vector2d>& prior,
                         const BoundaryDetectorOptions& opt = {}, bool with_beam = true) {
  const SliceImage im = trusmesh::test::sample_median(ph, plane, grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3));
  const BeamModel beam = trusmesh::test::beam_of(ph);
  return detect_boundary(im, prior, opt, with_beam ? &beam : nullptr);
}

}  // namespace

// --- the drawn image ----------------------------------------------------------

TEST(BoundaryDetector, DrawnDiscIsFoundExactlyFromAPriorInsideOrOutside) {
  const SliceImage im = drawn_image();
  for (double r0 : {10.0, 12.0, 18.0, 20.0}) {
    const BoundaryProposal p = detect_boundary(im, circle(r0));
    ASSERT_EQ(p.runs.size(), 1u) << "prior radius " << r0;
    const ProposedRun& run = p.runs[0];
    double worst = 0, mean = 0;
    for (const auto& q : run.plane) {
      worst = std::max(worst, std::abs(q.norm() - kRadius));
      mean += std::abs(q.norm() - kRadius) / run.plane.size();
    }
    std::printf("prior r=%.0f: run %.1f mm (of %.1f), mean |r - 15| %.3f mm, max %.3f mm, mean confidence %.2f\n", r0,
                run.length_mm, 2 * kPi * kRadius, mean, worst, run.mean_confidence);
    EXPECT_GT(run.length_mm, 0.95 * 2 * kPi * kRadius);
    EXPECT_LT(worst, 0.5);
    EXPECT_LT(mean, 0.15);
    for (double c : run.confidence) {
      EXPECT_GE(c, BoundaryDetectorOptions{}.min_confidence);
      EXPECT_LE(c, 1.0);
    }
    // The world points are the plane points on the (default) plane z = 0.
    for (size_t k = 0; k < run.plane.size(); ++k)
      EXPECT_LT((run.world[k] - Eigen::Vector3d(run.plane[k].x(), run.plane[k].y(), 0)).norm(), 1e-9);
  }
}

TEST(BoundaryDetector, DrawnShadowIsRefused) {
  const SliceImage im = drawn_image(60, 130);
  const BoundaryProposal p = detect_boundary(im, circle(13.0));
  ASSERT_FALSE(p.runs.empty());
  double len = 0;
  long in_shadow = 0, n = 0;
  for (const auto& run : p.runs) {
    len += run.length_mm;
    EXPECT_GE(run.length_mm, 8.0);
    for (const auto& q : run.plane) {
      const double a = direction_deg(q);
      ++n;
      if (a > 62 && a < 128) ++in_shadow;
      EXPECT_LT(std::abs(q.norm() - kRadius), 0.5);
    }
  }
  std::printf("shadowed wedge 60-130 deg: %zu runs, %.1f mm, %ld of %ld points in the wedge\n", p.runs.size(), len,
              in_shadow, n);
  EXPECT_EQ(in_shadow, 0);
  EXPECT_GT(len, 0.7 * 2 * kPi * kRadius * (290.0 / 360.0));
}

TEST(BoundaryDetector, DrawnFadeIsRefusedAsARamp) {
  // A faded wedge as the phantom draws one: the detector's only edge there
  // is the blend's end, a full-contrast step 6 mm wide about 8 mm out, which
  // it took for the boundary. The sharpness test refuses it (a boundary
  // steps within about a mm) and keeps the sharp rest of the disc, with the
  // detector's defaults and with snapping's (= the assist loop's) windows.
  const SliceImage im = faded_image(60, 200);
  BoundaryDetectorOptions snap_like;  // core/assist/contour_snap.h snap_detector_options()
  snap_like.gap_mm = 1.5;
  snap_like.window_mm = 3.0;
  snap_like.capsule_weight = 2.0;
  for (const auto& [name, base] : {std::pair<const char*, BoundaryDetectorOptions>{"defaults", {}}, {"snapping's", snap_like}}) {
    BoundaryDetectorOptions off = base;  // the test switched off: the ramp always passes
    off.min_sharpness = -3.0;
    off.full_sharpness = -2.0;
    // Points in the wedge; the worst error on the sharp part (> 10 deg from
    // the wedge) and next to the wedge, where the path turns towards the ramp.
    auto wedge_points = [](const BoundaryProposal& p, double* len, double* worst_sharp, double* worst_near) {
      long in = 0;
      *len = 0, *worst_sharp = 0, *worst_near = 0;
      for (const auto& run : p.runs) {
        *len += run.length_mm;
        for (const auto& q : run.plane) {
          const double a = direction_deg(q);
          const double e = std::abs(q.norm() - kRadius);
          if (a > 62 && a < 198) ++in;
          else if (a > 50 && a < 210) *worst_near = std::max(*worst_near, e);
          else *worst_sharp = std::max(*worst_sharp, e);
        }
      }
      return in;
    };
    // The prior 3 mm outside: the blend's end (20-26 mm) lies within its band
    // (the wedge is wide enough for the path's slope limit to reach it).
    double len_off, len, worst_off, worst, near_off, near;
    const BoundaryProposal p_off = detect_boundary(im, circle(18.0), off);
    const BoundaryProposal p = detect_boundary(im, circle(18.0), base);
    const long in_off = wedge_points(p_off, &len_off, &worst_off, &near_off), in = wedge_points(p, &len, &worst, &near);
    // The step ratio along the trace: sharp outside the wedge, a ramp's inside it.
    std::vector<double> sharp, ramp;
    for (size_t c = 0; c < p.trace.point.size(); ++c) {
      const Eigen::Vector2d& q = p.trace.point[c];
      const double a = direction_deg(q);
      if (a > 80 && a < 180 && q.norm() > kRadius + 3) ramp.push_back(p.trace.step_ratio[c]);
      else if ((a < 50 || a > 210) && std::abs(q.norm() - kRadius) < 0.5) sharp.push_back(p.trace.step_ratio[c]);
    }
    ASSERT_GT(ramp.size(), 50u) << name;
    ASSERT_GT(sharp.size(), 100u) << name;
    std::sort(ramp.begin(), ramp.end());
    std::sort(sharp.begin(), sharp.end());
    std::printf("faded wedge 60-200 deg, %s: without the sharpness test %ld points in the wedge (%.1f mm of runs), with it "
                "%ld (%.1f mm); step ratio on the sharp edge median %.2f (10th percentile %.2f), on the ramp median %.2f "
                "(90th %.2f)\n",
                name, in_off, len_off, in, len, sharp[sharp.size() / 2], sharp[sharp.size() / 10], ramp[ramp.size() / 2],
                ramp[ramp.size() * 9 / 10]);
    EXPECT_GE(in_off, 10) << name << ": without the test the ramp is proposed (what the test is for)";
    EXPECT_EQ(in, 0) << name;
    EXPECT_LT(worst, 0.5) << name;
    EXPECT_LT(near, 1.0) << name;
    EXPECT_GT(len, 0.8 * 2 * kPi * kRadius * (220.0 / 360.0)) << name;  // the sharp rest, nearly all of it
    EXPECT_GT(sharp[sharp.size() / 10], base.full_sharpness) << name;
    EXPECT_LT(ramp[ramp.size() * 9 / 10], base.full_sharpness) << name;
  }
}

TEST(BoundaryDetector, FlatImageGivesNothing) {
  SliceImage im = drawn_image();
  std::mt19937 rng(5);
  std::gamma_distribution<double> speckle(6.0, 1.0 / 6.0);
  for (float& v : im.pixels) v = static_cast<float>(100.0 * speckle(rng));
  im.raw = im.pixels;
  const BoundaryProposal p = detect_boundary(im, circle(15.0));
  double len = 0;
  for (const auto& r : p.runs) len += r.length_mm;
  std::printf("speckle only: %zu runs, %.1f mm\n", p.runs.size(), len);
  EXPECT_LT(len, 10.0);
}

// --- the phantom ----------------------------------------------------------------

TEST(BoundaryDetectorPhantom, PreciseRefusesHiddenPartsAndCovers) {
  const Phantom& ph = phantom();
  const MeshSlicer slicer(ph.truth);
  const SurfaceDistance dist(ph.truth);
  Score total;
  int plane_no = 0;
  for (const SlicePlane& plane : test_planes(ph)) {
    const std::vector<Eigen::Vector2d> cut = truth_cut(slicer, plane);
    ASSERT_GE(cut.size(), 20u) << "plane " << plane_no;
    const std::vector<std::pair<const char*, std::vector<Eigen::Vector2d>>> priors = {
        {"cut+3", offset_curve(cut, 3.0)}, {"cut-3", offset_curve(cut, -3.0)}, {"ellipse", ellipse_prior(three_points(cut))}};
    for (const auto& [name, prior] : priors) {
      const BoundaryProposal p = propose(ph, plane, prior);
      Score s;
      score_plane(p, plane, cut, dist, ph, s);
      std::printf("plane %d %-7s: %zu runs, %ld points, %.1f%% within 1 mm, %ld hidden, coverage %.0f%% of %.0f mm\n",
                  plane_no, name, p.runs.size(), s.points, s.points ? 100.0 * s.within_1mm / s.points : 0.0, s.hidden,
                  s.visible_mm > 0 ? 100.0 * s.covered_mm / s.visible_mm : 0.0, s.visible_mm);
      total.points += s.points, total.within_1mm += s.within_1mm, total.hidden += s.hidden;
      total.visible_mm += s.visible_mm, total.covered_mm += s.covered_mm;
      total.shortest_run = std::min(total.shortest_run, s.shortest_run);
    }
    ++plane_no;
  }
  const double precision = static_cast<double>(total.within_1mm) / std::max(1L, total.points);
  const double hidden_frac = static_cast<double>(total.hidden) / std::max(1L, total.points);
  const double coverage = total.covered_mm / std::max(1e-9, total.visible_mm);
  std::printf("all: %ld points, %.1f%% within 1 mm, %.2f%% hidden, coverage %.1f%%, shortest run %.1f mm\n", total.points,
              100 * precision, 100 * hidden_frac, 100 * coverage, total.shortest_run);
  EXPECT_GE(precision, 0.95);
  EXPECT_LE(hidden_frac, 0.02);
  EXPECT_GE(coverage, 0.5);
  EXPECT_GE(total.shortest_run, 8.0);
}

TEST(BoundaryDetectorPhantom, WithoutBeamOrFilterStillPrecise) {
  // Without the beam the faded sectors' boundary is harder to refuse (no
  // capsule is expected anywhere), and without speckle reduction the
  // profiles are noisier; the points returned stay on the surface.
  const Phantom& ph = phantom();
  const MeshSlicer slicer(ph.truth);
  const SurfaceDistance dist(ph.truth);
  Score nb, nf;
  for (const SlicePlane& plane : test_planes(ph)) {
    const std::vector<Eigen::Vector2d> cut = truth_cut(slicer, plane);
    for (double off : {3.0, -3.0}) {
      const std::vector<Eigen::Vector2d> prior = offset_curve(cut, off);
      score_plane(propose(ph, plane, prior, {}, false), plane, cut, dist, ph, nb);
      score_plane(propose_on_plane(ph.volume, plane, prior), plane, cut, dist, ph, nf);
    }
  }
  for (const auto& [name, s] : {std::pair<const char*, Score&>{"no beam", nb}, {"no filter, no beam", nf}}) {
    const double precision = static_cast<double>(s.within_1mm) / std::max(1L, s.points);
    std::printf("%s: %ld points, %.1f%% within 1 mm, %.2f%% hidden, coverage %.1f%%\n", name, s.points,
                100 * precision, 100.0 * s.hidden / std::max(1L, s.points), 100 * s.covered_mm / s.visible_mm);
    EXPECT_GT(s.points, 500) << name;
    EXPECT_GE(precision, 0.9) << name;
  }
}

TEST(BoundaryDetectorPhantom, Deterministic) {
  const Phantom& ph = phantom();
  const MeshSlicer slicer(ph.truth);
  const SlicePlane plane = test_planes(ph)[3];
  const std::vector<Eigen::Vector2d> prior = offset_curve(truth_cut(slicer, plane), 3.0);
  const BoundaryProposal a = propose(ph, plane, prior), b = propose(ph, plane, prior);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (size_t r = 0; r < a.runs.size(); ++r) {
    EXPECT_EQ(a.runs[r].plane, b.runs[r].plane);
    EXPECT_EQ(a.runs[r].confidence, b.runs[r].confidence);
  }
  EXPECT_EQ(a.trace.offset, b.trace.offset);
}

TEST(BoundaryDetectorPhantom, ThreeClicksOnTheBoundaryAtClinicalOverSeeds) {
  // The studio's P before a surface exists: 3 clicks on the boundary (the
  // truth's cut: the two points farthest apart and the one farthest from
  // their chord) make the prior (clicks_prior), then as the studio does:
  // median speckle reduction, the beam from the phantom. At the clinical
  // preset, over 5 seeds, on the test planes. The same without the
  // sharpness test, for its effect: it refuses the faded sectors' blends
  // (hidden points far off the boundary); 3.45 % hidden without it.
  const BoundaryDetectorOptions opt;
  BoundaryDetectorOptions no_sharpness = opt;
  no_sharpness.min_sharpness = -3.0;
  no_sharpness.full_sharpness = -2.0;
  Score total, total_off;
  long hidden_far = 0, hidden_far_off = 0;  // hidden points > 2 mm from the true surface
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    const Phantom ph = make_phantom(trusmesh::test::test_phantom_options(seed, 0.5, PhantomDifficulty::Clinical));
    const MeshSlicer slicer(ph.truth);
    const SurfaceDistance dist(ph.truth);
    const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
    Score s;
    double worst_off = 0;  // the farthest the ellipse strays from the true cut, mm
    for (const SlicePlane& plane : test_planes(ph)) {
      const std::vector<Eigen::Vector2d> cut = truth_cut(slicer, plane);
      ASSERT_GE(cut.size(), 20u);
      const std::vector<Eigen::Vector2d> prior = clicks_prior(three_points(cut));
      for (const auto& q : cut) worst_off = std::max(worst_off, trusmesh::test::to_loop(prior, q));
      const SliceImage im = trusmesh::test::sample_median(ph, plane, grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3));
      const BeamModel beam = trusmesh::test::beam_of(ph);
      const BoundaryProposal p = detect_boundary(im, prior, opt, &beam);
      for (const auto& run : p.runs) {
        s.shortest_run = std::min(s.shortest_run, run.length_mm);
        for (const auto& w : run.world) {
          ++s.points;
          if (dist.distance(w) <= 1.0) ++s.within_1mm;
          if (!vis.visible(w)) ++s.hidden, hidden_far += dist.distance(w) > 2.0;
        }
      }
      for (const auto& run : detect_boundary(im, prior, no_sharpness, &beam).runs)
        for (const auto& w : run.world) {
          ++total_off.points;
          if (dist.distance(w) <= 1.0) ++total_off.within_1mm;
          if (!vis.visible(w)) ++total_off.hidden, hidden_far_off += dist.distance(w) > 2.0;
        }
    }
    std::printf("seed %u clinical, 3 clicks: %ld points, %.1f%% within 1 mm, %.2f%% hidden, shortest run %.1f mm; "
                "the ellipse up to %.1f mm off the true cut\n",
                seed, s.points, 100.0 * s.within_1mm / std::max(1L, s.points), 100.0 * s.hidden / std::max(1L, s.points),
                s.shortest_run, worst_off);
    EXPECT_GT(s.points, 300) << "seed " << seed;
    EXPECT_GE(static_cast<double>(s.within_1mm) / std::max(1L, s.points), 0.93) << "seed " << seed;
    total.points += s.points, total.within_1mm += s.within_1mm, total.hidden += s.hidden;
    total.shortest_run = std::min(total.shortest_run, s.shortest_run);
  }
  const double precision = static_cast<double>(total.within_1mm) / std::max(1L, total.points);
  const double hidden_frac = static_cast<double>(total.hidden) / std::max(1L, total.points);
  const double hidden_off = static_cast<double>(total_off.hidden) / std::max(1L, total_off.points);
  std::printf("5 seeds clinical, 3 clicks: %ld points, %.1f%% within 1 mm, %.2f%% hidden (%ld > 2 mm off); without the "
              "sharpness test %ld points, %.1f%% within 1 mm, %.2f%% hidden (%ld > 2 mm off)\n",
              total.points, 100 * precision, 100 * hidden_frac, hidden_far, total_off.points,
              100.0 * total_off.within_1mm / std::max(1L, total_off.points), 100 * hidden_off, hidden_far_off);
  EXPECT_GE(precision, 0.95);
  EXPECT_LE(hidden_frac, 0.0275);
  EXPECT_LT(hidden_frac, 0.75 * hidden_off);
  EXPECT_LE(2 * hidden_far, hidden_far_off);
  EXPECT_GT(total.points, 0.9 * total_off.points);  // the visible boundary stays
  EXPECT_GE(total.shortest_run, 8.0);
}

// --- helpers and bad input --------------------------------------------------------

TEST(BoundaryDetector, ClicksPriorFitsMoreThanThreeClicks) {
  // 2 and 3 clicks: ellipse_prior itself.
  const std::vector<Eigen::Vector2d> three = {{-20, 1}, {20, 1}, {0, 13}};
  EXPECT_EQ(clicks_prior(three, 90), ellipse_prior(three, 90));
  EXPECT_EQ(clicks_prior({{0, 0}, {10, 0}}, 64), ellipse_prior({{0, 0}, {10, 0}}, 64));
  // 5 clicks on a rotated ellipse (a = 20, b = 12, centre (3, -2), 30 deg),
  // the two ends of its major axis among them: the ellipse comes back.
  const Eigen::Vector2d c(3, -2), ex(std::cos(30 * kDeg), std::sin(30 * kDeg)), ey(-ex.y(), ex.x());
  auto on = [&](double t) { return Eigen::Vector2d(c + 20 * std::cos(t) * ex + 12 * std::sin(t) * ey); };
  const std::vector<Eigen::Vector2d> five = {on(0), on(1.1), on(kPi), on(2.2), on(4.4)};
  const std::vector<Eigen::Vector2d> e = clicks_prior(five, 360);
  ASSERT_EQ(e.size(), 360u);
  double area2 = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    const Eigen::Vector2d q = e[i] - c;
    EXPECT_NEAR(std::pow(q.dot(ex) / 20, 2) + std::pow(q.dot(ey) / 12, 2), 1.0, 1e-9);
    const Eigen::Vector2d& u = e[i];
    const Eigen::Vector2d& v = e[(i + 1) % e.size()];
    area2 += u.x() * v.y() - u.y() * v.x();
  }
  EXPECT_GT(area2, 0) << "counter-clockwise";
  // Noisy clicks (+-0.5 mm): within 1 mm of each.
  const std::vector<Eigen::Vector2d> noisy = {on(0) + Eigen::Vector2d(0.3, -0.2), on(0.8) + Eigen::Vector2d(-0.4, 0.1),
                                              on(1.9) + Eigen::Vector2d(0.2, 0.5), on(kPi) + Eigen::Vector2d(0.1, 0.1),
                                              on(4.0) + Eigen::Vector2d(-0.3, -0.4), on(5.3)};
  const std::vector<Eigen::Vector2d> en = clicks_prior(noisy, 720);
  for (const auto& q : noisy) {
    double best = 1e9;
    for (const auto& p : en) best = std::min(best, (p - q).norm());
    EXPECT_LT(best, 1.0);
  }
  // All but the ends at the ends of the axis: the 3-point ellipse through the farthest from the chord.
  const std::vector<Eigen::Vector2d> ends = {{-20, 0}, {20, 0}, {19.9, 1.5}, {-19.9, -1.2}};
  EXPECT_EQ(clicks_prior(ends, 64), ellipse_prior({{-20, 0}, {20, 0}, {19.9, 1.5}}, 64));
  // Bad input.
  EXPECT_THROW(clicks_prior({}), std::invalid_argument);
  EXPECT_THROW(clicks_prior({{0, 0}}), std::invalid_argument);
  EXPECT_THROW(clicks_prior({{0, 0}, {0.2, 0}, {0, 0.2}, {0.1, 0.1}}), std::invalid_argument);          // < 1 mm apart
  EXPECT_THROW(clicks_prior({{0, 0}, {10, 0}, {5, 0.2}, {7, -0.3}}), std::invalid_argument);            // collinear
  EXPECT_THROW(clicks_prior({{0, 0}, {10, 0}, {5, std::nan("")}, {7, 3}}), std::invalid_argument);  // not finite
}

TEST(BoundaryDetector, EllipsePriorPassesThroughTheClicks) {
  const std::vector<Eigen::Vector2d> clicks = {{-20, 1}, {20, 1}, {0, 13}};
  const std::vector<Eigen::Vector2d> e = ellipse_prior(clicks, 360);
  for (const auto& c : clicks) {
    double best = 1e9;
    for (const auto& q : e) best = std::min(best, (q - c).norm());
    EXPECT_LT(best, 0.3);
  }
  // Two clicks: the circle on their diameter.
  const std::vector<Eigen::Vector2d> c2 = ellipse_prior({{0, 0}, {10, 0}}, 64);
  for (const auto& q : c2) EXPECT_NEAR((q - Eigen::Vector2d(5, 0)).norm(), 5.0, 1e-9);
  EXPECT_THROW(ellipse_prior({{0, 0}}), std::invalid_argument);
  EXPECT_THROW(ellipse_prior({{0, 0}, {0.1, 0}}), std::invalid_argument);
  EXPECT_THROW(ellipse_prior({{0, 0}, {1, 0}, {2, 0}, {3, 3}}), std::invalid_argument);
}

TEST(BoundaryDetector, OffsetCurveAndGrid) {
  const std::vector<Eigen::Vector2d> c = circle(10.0, 200);
  std::vector<Eigen::Vector2d> cw(c.rbegin(), c.rend());
  for (const auto& q : offset_curve(cw, 3.0)) EXPECT_NEAR(q.norm(), 13.0, 0.01);
  for (const auto& q : offset_curve(c, -3.0)) EXPECT_NEAR(q.norm(), 7.0, 0.01);
  const SliceGrid g = grid_around(c, 5.0, 0.5);
  EXPECT_NEAR(g.origin.x(), -15.0, 1e-9);
  EXPECT_GE(g.origin.x() + g.spacing * (g.width - 1), 15.0);
  EXPECT_THROW(grid_around({}, 1.0), std::invalid_argument);
  EXPECT_THROW(grid_around(c, 1.0, 0.0), std::invalid_argument);
}

TEST(BoundaryDetector, BadInputThrows) {
  const SliceImage im = drawn_image();
  EXPECT_THROW(detect_boundary(im, {{0, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(detect_boundary(im, {{0, 0}, {0.5, 0}, {0, 0.5}}), std::invalid_argument);  // under 3 mm
  SliceImage bad = im;
  bad.pixels.pop_back();
  EXPECT_THROW(detect_boundary(bad, circle(12.0)), std::invalid_argument);
  BoundaryDetectorOptions o;
  o.band_mm = 0;
  EXPECT_THROW(detect_boundary(im, circle(12.0), o), std::invalid_argument);
  o = {};
  o.min_contrast = o.full_contrast;
  EXPECT_THROW(detect_boundary(im, circle(12.0), o), std::invalid_argument);
  o = {};
  o.min_sharpness = o.full_sharpness;
  EXPECT_THROW(detect_boundary(im, circle(12.0), o), std::invalid_argument);
  o = {};
  o.sharp_mm = 0;
  EXPECT_THROW(detect_boundary(im, circle(12.0), o), std::invalid_argument);
  o = {};
  o.sharp_columns_mm = -1;
  EXPECT_THROW(detect_boundary(im, circle(12.0), o), std::invalid_argument);
}

