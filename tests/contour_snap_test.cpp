// Snapping a stroke onto the detected boundary (core/assist/contour_snap.h) and the
// detector's open-curve mode it uses (core/assist/boundary_detector.h,
// detect_boundary_open). First a drawn image whose boundary is known exactly
// (a dark disc with a bright rim in speckle): open arcs drawn either way
// round and a closed loop, with a smooth 1 mm hand wobble, snap onto the rim;
// a flat image leaves a stroke as drawn. Then the phantom at the clinical
// difficulty (fixed seed, 0.55 mm voxels, median speckle reduction, the
// probe's beam): hand-like strokes (the truth's cut on a plane, a visible
// stretch, with the wobble of core/synthetic/shapes.cpp's hand-noise model, sigma
// 1 mm, correlation 5 mm) end up within 0.4 mm (mean) of the true boundary
// where PhantomVisibility says it is visible, stay as drawn where it says
// it is not, and a stroke over tissue far from any boundary stays as drawn.
// Also: no steps (the pull changes smoothly), determinism, bad input.
#include "core/assist/contour_snap.h"

#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/geometry/surface_distance.h"
#include "io/speckle.h"
#include "tests/support/phantoms.h"
#include "tests/support/plane_curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

using namespace trusmesh;
using namespace trusmesh::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The largest change of the pull's displacement (plane - drawn) per mm
/// along the stroke: a step shows as a large value.
double max_displacement_slope(const SnapResult& r) {
  double worst = 0;
  const size_t n = r.plane.size(), m = r.closed ? n : n - 1;
  for (size_t i = 0; i < m; ++i) {
    const size_t j = (i + 1) % n;
    const double ds = (r.drawn[j] - r.drawn[i]).norm();
    if (ds < 1e-6) continue;
    worst = std::max(worst, ((r.plane[j] - r.drawn[j]) - (r.plane[i] - r.drawn[i])).norm() / ds);
  }
  return worst;
}

// --- the drawn image ----------------------------------------------------------

constexpr double kRadius = 15.0;

/// 60 x 60 mm at 0.25 mm: a dark disc (60) of radius 15 mm with a bright rim
/// (+150, sigma 0.5 mm), tissue (130) outside, gamma speckle (fixed seed);
/// `flat`: speckled tissue only.
SliceImage drawn_image(bool flat = false) {
  SliceImage im;
  im.grid.spacing = 0.25;
  im.grid.width = im.grid.height = 241;
  im.grid.origin = Eigen::Vector2d(-30, -30);
  std::mt19937 rng(3);
  std::gamma_distribution<double> speckle(6.0, 1.0 / 6.0);
  im.pixels.resize(static_cast<size_t>(im.grid.width) * im.grid.height);
  for (int j = 0; j < im.grid.height; ++j)
    for (int i = 0; i < im.grid.width; ++i) {
      const double r = im.grid.point(i, j).norm();
      const double v = flat ? 100.0 : (r < kRadius ? 60.0 : 130.0) + 150.0 * std::exp(-0.5 * std::pow((r - kRadius) / 0.5, 2));
      im.pixels[static_cast<size_t>(j) * im.grid.width + i] = static_cast<float>(v * speckle(rng));
    }
  im.raw = im.pixels;
  return im;
}

/// An arc of radius r from angle a0 to a1 (degrees; either way round), a point every `step` mm.
std::vector<Eigen::Vector2d> arc(double r, double a0, double a1, double step = 0.3) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(a1 - a0) * kPi / 180 * r / step)));
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k <= n; ++k) {
    const double a = (a0 + (a1 - a0) * k / n) * kPi / 180;
    out.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

// --- the phantom ----------------------------------------------------------------

const Phantom& phantom() { return cached_phantom(4, 0.55, PhantomDifficulty::Clinical); }

const PhantomVisibility& visibility() {
  static const PhantomVisibility v(phantom().shape, phantom().scene, phantom().options);
  return v;
}

/// Tissue with no edge near p (world): in the fan by 4 mm, 6 mm or more
/// from the bladder's wall, out of every calcification's shadow, and where
/// the boundary radially inwards is not faded (the phantom blends the
/// tissue next to a faded boundary into the gland's level out to 5-11 mm,
/// which leaves an edge there).
bool empty_tissue(const Phantom& ph, const Eigen::Vector3d& p) {
  const PhantomScene& sc = ph.scene;
  if (!sc.in_fan(p, 4.0) || sc.transmission(p) < 0.95 || visibility().at(p).fade > 0.05) return false;
  if (sc.bladder_radii.minCoeff() > 0 &&
      ((p - sc.bladder_center).cwiseQuotient(sc.bladder_radii).norm() - 1.0) * sc.bladder_radii.minCoeff() < 6.0)
    return false;
  return true;
}

/// A plane's truth cut (counter-clockwise, every 0.4 mm) with each point's visibility.
struct Cut {
  SlicePlane plane;
  std::vector<Eigen::Vector2d> loop;
  std::vector<bool> visible;
};

std::vector<Cut> cuts() {
  const Phantom& ph = phantom();
  const MeshSlicer slicer(ph.truth);
  std::vector<Cut> out;
  for (const SlicePlane& plane : gland_planes(ph)) {
    Cut c;
    c.plane = plane;
    c.loop = resample_loop(surface_prior(slicer, plane), 0.4);
    for (const auto& p : c.loop) c.visible.push_back(visibility().visible(plane.to_world(p)));
    out.push_back(c);
  }
  return out;
}

/// The stretches [first, last] (indices into the loop, last may exceed its
/// size: wrap) where visible == want, at least min_mm long, shrunk by trim_mm at each end.
std::vector<std::pair<int, int>> stretches(const Cut& c, bool want, double min_mm, double trim_mm) {
  const int n = static_cast<int>(c.loop.size());
  int start = -1;
  for (int i = 0; i < n; ++i)
    if (c.visible[static_cast<size_t>(i)] != want) {
      start = i;
      break;
    }
  std::vector<std::pair<int, int>> out;
  if (start < 0) return {{0, n - 1}};
  int first = -1;
  const int trim = static_cast<int>(std::lround(trim_mm / 0.4));
  for (int k = 1; k <= n; ++k) {
    const int i = start + k;
    const bool v = c.visible[static_cast<size_t>(i % n)] == want;
    if (v && first < 0) first = i;
    if ((!v || k == n) && first >= 0) {
      const int last = v ? i : i - 1;
      if ((last - first) * 0.4 >= min_mm && last - first > 2 * trim) out.push_back({first + trim, last - trim});
      first = -1;
    }
  }
  return out;
}

/// The loop's points first..last (wrapping), wobbled (sigma 1 mm, 5 mm) and
/// drawn backwards if `backwards`.
std::vector<Eigen::Vector2d> hand_stroke(const Cut& c, int first, int last, unsigned seed, bool backwards) {
  std::vector<Eigen::Vector2d> line, nn;
  const std::vector<Eigen::Vector2d> normal = normals(c.loop, true);
  const size_t n = c.loop.size();
  for (int i = first; i <= last; ++i) line.push_back(c.loop[static_cast<size_t>(i) % n]), nn.push_back(normal[static_cast<size_t>(i) % n]);
  std::vector<Eigen::Vector2d> s = wobble(line, nn, 1.0, 5.0, seed);
  if (backwards) std::reverse(s.begin(), s.end());
  return s;
}

/// Accumulates distances over strokes.
struct Tally {
  long points = 0, moved = 0, full = 0, none = 0;
  double before = 0, after = 0, after3d = 0, shift = 0, worst_shift = 0, err_full = 0, err_none = 0, err_part = 0;
  void print(const char* name) const {
    std::printf("%s: %ld points, mean distance to the truth drawn %.3f mm, snapped %.3f mm (3D %.3f mm); moved %.1f%%, "
                "mean shift %.3f mm, max %.3f mm\n",
                name, points, before / std::max(1L, points), after / std::max(1L, points), after3d / std::max(1L, points),
                100.0 * moved / std::max(1L, points), shift / std::max(1L, points), worst_shift);
    if (full + none == 0) return;
    std::printf("  signed (+ outside) of the fully pulled: %.3f mm\n", signed_full / std::max(1L, full));
    std::printf("  pulled fully: %ld points, mean %.3f mm; not moved: %ld, mean %.3f mm; partly: %ld, mean %.3f mm\n", full,
                err_full / std::max(1L, full), none, err_none / std::max(1L, none), points - full - none,
                err_part / std::max(1L, points - full - none));
  }
  double signed_full = 0;
  /// Point i of r against the truth's cut `loop`: the distances drawn and
  /// snapped, the shift, whether it moved.
  void count(const SnapResult& r, size_t i, const std::vector<Eigen::Vector2d>& loop) {
    ++points;
    before += to_loop(loop, r.drawn[i]);
    after += to_loop(loop, r.plane[i]);
    const double sh = (r.plane[i] - r.drawn[i]).norm();
    shift += sh, worst_shift = std::max(worst_shift, sh);
    moved += r.moved[i];
  }
  void add(const SnapResult& r, size_t i, double err, double sgn = 0) {
    if (r.weight[i] >= 1) ++full, err_full += err, signed_full += sgn;
    else if (r.weight[i] <= 0) ++none, err_none += err;
    else err_part += err;
  }
};

}  // namespace

// --- the detector's open mode on the drawn image -------------------------------

TEST(BoundaryDetectorOpen, FindsTheRimAlongAnArcWithTheOutsideOnItsRight) {
  const SliceImage im = drawn_image();
  // Counter-clockwise arc of radius 13 (inside the rim): its right is outward.
  const std::vector<Eigen::Vector2d> ccw = arc(13.0, 20, 150);
  const BoundaryProposal p = detect_boundary_open(im, ccw);
  EXPECT_FALSE(p.trace.closed);
  ASSERT_EQ(p.runs.size(), 1u);
  const double len = 13.0 * 130 * kPi / 180;
  EXPECT_GT(p.runs[0].length_mm, 0.9 * len * kRadius / 13.0);
  for (const auto& q : p.runs[0].plane) EXPECT_LT(std::abs(q.norm() - kRadius), 0.5);
  // The columns run from the first point to the last, both included.
  EXPECT_LT((p.trace.prior.front() - ccw.front()).norm(), 1e-9);
  EXPECT_LT((p.trace.prior.back() - ccw.back()).norm(), 1e-9);
  // Clockwise (outside on the left): the detector looks the wrong way and finds nothing.
  const std::vector<Eigen::Vector2d> cw(ccw.rbegin(), ccw.rend());
  const BoundaryProposal q = detect_boundary_open(im, cw);
  double sum = 0;
  for (double c : q.trace.confidence) sum += c;
  std::printf("open arc: run %.1f mm; reversed: %zu runs, mean confidence %.3f\n", p.runs[0].length_mm, q.runs.size(),
              sum / q.trace.confidence.size());
  EXPECT_TRUE(q.runs.empty());
  EXPECT_THROW(detect_boundary_open(im, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(detect_boundary_open(im, {{0, 0}, {0.5, 0}}), std::invalid_argument);  // under 1 mm
}

// --- snapping on the drawn image ---------------------------------------------------

TEST(ContourSnap, WobblyArcsSnapOntoTheRimEitherWayRound) {
  const SliceImage im = drawn_image();
  unsigned seed = 10;
  for (bool backwards : {false, true})
    for (double a0 : {0.0, 100.0, 220.0}) {
      const std::vector<Eigen::Vector2d> line = arc(kRadius, a0, a0 + 110);
      std::vector<Eigen::Vector2d> stroke = wobble(line, normals(line, false), 1.0, 5.0, seed++);
      if (backwards) std::reverse(stroke.begin(), stroke.end());
      const SnapResult r = snap_stroke(im, stroke, false);
      ASSERT_TRUE(r.detected);
      EXPECT_EQ(r.side, backwards ? SnapSide::gland_right : SnapSide::gland_left);  // drawn counter-clockwise: gland on the left
      double before = 0, after = 0;
      for (size_t i = 0; i < r.plane.size(); ++i) {
        before += std::abs(r.drawn[i].norm() - kRadius) / r.plane.size();
        after += std::abs(r.plane[i].norm() - kRadius) / r.plane.size();
      }
      std::printf("arc from %.0f deg%s: mean |r - 15| drawn %.3f mm, snapped %.3f mm, moved %.0f%%, max slope %.2f\n", a0,
                  backwards ? " (backwards)" : "", before, after, 100 * r.moved_fraction, max_displacement_slope(r));
      EXPECT_LT(after, 0.3);
      EXPECT_GT(r.moved_fraction, 0.95);
      // Sizes agree; the stroke's own points are all there, in order.
      ASSERT_EQ(r.world.size(), r.plane.size());
      ASSERT_EQ(r.confidence.size(), r.plane.size());
      size_t own = 0;
      for (size_t i = 0; i < r.drawn.size(); ++i)
        if (r.from_stroke[i]) {
          EXPECT_EQ(r.drawn[i], stroke[own++]);
        }
      EXPECT_EQ(own, stroke.size());
    }
}

TEST(ContourSnap, ClosedLoopDrawnClockwiseSnaps) {
  const SliceImage im = drawn_image();
  std::vector<Eigen::Vector2d> loop = arc(kRadius, 0, 359, 0.5);
  loop.pop_back();
  std::vector<Eigen::Vector2d> stroke = wobble(loop, normals(loop, true), 1.0, 5.0, 21);
  std::reverse(stroke.begin(), stroke.end());
  const SnapResult r = snap_stroke(im, stroke, true);
  EXPECT_EQ(r.side, SnapSide::gland_right);
  double after = 0;
  for (const auto& q : r.plane) after += std::abs(q.norm() - kRadius) / r.plane.size();
  std::printf("closed loop: mean |r - 15| snapped %.3f mm, moved %.0f%%\n", after, 100 * r.moved_fraction);
  EXPECT_LT(after, 0.3);
  EXPECT_GT(r.moved_fraction, 0.95);
  EXPECT_EQ(r.drawn.front(), stroke.front());
}

TEST(ContourSnap, FlatImageLeavesTheStrokeAsDrawn) {
  const SliceImage im = drawn_image(true);
  const std::vector<Eigen::Vector2d> line = arc(kRadius, 30, 150);
  const SnapResult r = snap_stroke(im, wobble(line, normals(line, false), 1.0, 5.0, 7), false);
  std::printf("flat image: moved %.1f%%\n", 100 * r.moved_fraction);
  EXPECT_LT(r.moved_fraction, 0.05);
  for (size_t i = 0; i < r.plane.size(); ++i)
    if (!r.moved[i]) {
      EXPECT_EQ(r.plane[i], r.drawn[i]);
    }
}

TEST(ContourSnap, ClickedPolylineIsDensified) {
  const SliceImage im = drawn_image();
  // Five clicks near the rim, 8-9 mm apart: the segments between them snap too.
  std::vector<Eigen::Vector2d> clicks;
  for (int k = 0; k < 5; ++k) {
    const double a = (20 + 33.0 * k) * kPi / 180, r = kRadius + (k % 2 ? 0.8 : -0.6);
    clicks.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const SnapResult r = snap_stroke(im, clicks, false);
  EXPECT_GT(r.plane.size(), 50u);
  for (size_t i = 1; i < r.drawn.size(); ++i) EXPECT_LE((r.drawn[i] - r.drawn[i - 1]).norm(), 0.5 + 1e-9);
  double after = 0;
  for (const auto& q : r.plane) after += std::abs(q.norm() - kRadius) / r.plane.size();
  std::printf("5 clicks: %zu points, mean |r - 15| snapped %.3f mm\n", r.plane.size(), after);
  EXPECT_LT(after, 0.3);
}

// --- the phantom at the clinical difficulty -----------------------------------------

// Each check is a function; two tests call them, so that the phantom is
// made twice (once per test process under ctest), not five times.
void hand_strokes_on_visible_stretches_end_up_on_the_boundary() {
  const Phantom& ph = phantom();
  const SurfaceDistance dist(ph.truth);
  Tally vis, hid;  // hid: the few points at a stretch's ends where the snapped point's boundary is not visible
  double worst_slope = 0;
  unsigned seed = 100;
  int strokes = 0;
  for (const Cut& c : cuts()) {
    for (const auto& [first, last0] : stretches(c, true, 16.0, 0.0)) {
      // Up to 30 mm from the stretch's middle.
      const int len = std::min(last0 - first, static_cast<int>(30.0 / 0.4));
      const int start = first + (last0 - first - len) / 2;
      const std::vector<Eigen::Vector2d> stroke = hand_stroke(c, start, start + len, seed, seed % 2 == 1);
      ++seed, ++strokes;
      const SnapResult r = snap_on_phantom(ph, c.plane, stroke, false);
      worst_slope = std::max(worst_slope, max_displacement_slope(r));
      for (size_t i = 0; i < r.plane.size(); ++i) {
        const bool v = visibility().visible(r.world[i]);
        Tally& t = v ? vis : hid;
        t.count(r, i, c.loop);
        t.add(r, i, to_loop(c.loop, r.plane[i]), (inside(c.loop, r.plane[i]) ? -1 : 1) * to_loop(c.loop, r.plane[i]));
        t.after3d += dist.distance(r.world[i]);
      }
    }
  }
  std::printf("%d strokes\n", strokes);
  vis.print("visible");
  if (hid.points) hid.print("invisible (stretch ends)");
  std::printf("largest change of the displacement per mm along a stroke: %.2f\n", worst_slope);
  EXPECT_GE(strokes, 6);
  EXPECT_GT(vis.points, 600);
  EXPECT_LE(vis.after / vis.points, 0.4);  // the target, in-plane distance to the truth's cut
  EXPECT_LT(vis.after, 0.6 * vis.before);
  EXPECT_LT(worst_slope, 2.0);  // no steps
}

void where_the_boundary_is_invisible_strokes_stay_as_drawn() {
  const Phantom& ph = phantom();
  Tally hid;
  unsigned seed = 300;
  int strokes = 0;
  for (const Cut& c : cuts())
    for (const auto& [first, last] : stretches(c, false, 8.0, 0.0)) {
      const std::vector<Eigen::Vector2d> stroke = hand_stroke(c, first, last, seed, seed % 2 == 1);
      ++seed, ++strokes;
      const SnapResult r = snap_on_phantom(ph, c.plane, stroke, false);
      for (size_t i = 0; i < r.plane.size(); ++i) {
        if (visibility().visible(r.world[i]) || visibility().visible(c.plane.to_world(r.drawn[i]))) continue;
        hid.count(r, i, c.loop);
      }
    }
  std::printf("%d strokes over invisible stretches\n", strokes);
  hid.print("invisible");
  EXPECT_GE(strokes, 4);
  EXPECT_GT(hid.points, 200);
  EXPECT_LE(hid.shift / hid.points, 0.1);
  EXPECT_LE(static_cast<double>(hid.moved) / hid.points, 0.1);
}

void closed_hand_loop_snaps_where_visible_only() {
  const Phantom& ph = phantom();
  const std::vector<Cut> all = cuts();
  Tally vis, hid;
  unsigned seed = 500;
  for (size_t k : {0u, 5u}) {
    const Cut& c = all[k];
    const std::vector<Eigen::Vector2d> stroke = wobble(c.loop, normals(c.loop, true), 1.0, 5.0, seed++);
    const SnapResult r = snap_on_phantom(ph, c.plane, stroke, true);
    for (size_t i = 0; i < r.plane.size(); ++i) {
      const bool v = visibility().visible(r.world[i]);
      (v ? vis : hid).count(r, i, c.loop);
    }
  }
  vis.print("closed, visible");
  hid.print("closed, invisible");
  EXPECT_LE(vis.after / vis.points, 0.5);
  EXPECT_LE(hid.shift / hid.points, 0.2);
}

void stroke_over_tissue_far_from_the_boundary_stays_as_drawn() {
  const Phantom& ph = phantom();
  const std::vector<Cut> all = cuts();
  long points = 0, moved = 0;
  double shift = 0;
  unsigned seed = 700;
  for (const Cut& c : all) {
    // 25 mm of the cut inflated by 8 mm, in empty periprostatic tissue.
    const std::vector<Eigen::Vector2d> far = offset_curve(c.loop, 8.0);
    std::vector<Eigen::Vector2d> line, nn;
    const std::vector<Eigen::Vector2d> normal = normals(far, true);
    for (size_t i = 0; i < far.size() && line.size() < 62; ++i) {
      if (!empty_tissue(ph, c.plane.to_world(far[i]))) {
        line.clear(), nn.clear();
        continue;
      }
      line.push_back(far[i]), nn.push_back(normal[i]);
    }
    if (line.size() < 62) continue;
    const SnapResult r = snap_on_phantom(ph, c.plane, wobble(line, nn, 1.0, 5.0, seed++), false);
    for (size_t i = 0; i < r.plane.size(); ++i) {
      ++points;
      moved += r.moved[i];
      shift += (r.plane[i] - r.drawn[i]).norm();
    }
  }
  std::printf("over tissue 8 mm out: %ld points, moved %.1f%%, mean shift %.3f mm\n", points, 100.0 * moved / std::max(1L, points),
              shift / std::max(1L, points));
  EXPECT_GT(points, 300);
  EXPECT_LE(static_cast<double>(moved) / points, 0.05);
  EXPECT_LE(shift / points, 0.05);
}

void deterministic() {
  const Phantom& ph = phantom();
  const Cut c = cuts()[3];
  const std::vector<Eigen::Vector2d> stroke = hand_stroke(c, 10, 80, 9, false);
  const SnapResult a = snap_on_phantom(ph, c.plane, stroke, false), b = snap_on_phantom(ph, c.plane, stroke, false);
  EXPECT_EQ(a.plane, b.plane);
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_EQ(a.moved, b.moved);
  // The Volume overload (no speckle reduction) agrees with sampling by hand.
  const SnapResult v = snap_stroke(ph.volume, c.plane, stroke, false);
  const SliceImage im = sample_slice(ph.volume, c.plane, snap_grid(stroke));
  EXPECT_EQ(v.plane, snap_stroke(im, stroke, false).plane);
  for (size_t i = 0; i < v.plane.size(); ++i) EXPECT_LT((v.world[i] - c.plane.to_world(v.plane[i])).norm(), 1e-9);
}

TEST(ContourSnapPhantom, HandStrokesSnapWhereVisibleAndDeterministically) {
  {
    SCOPED_TRACE("open strokes on visible stretches");
    hand_strokes_on_visible_stretches_end_up_on_the_boundary();
  }
  {
    SCOPED_TRACE("closed loops");
    closed_hand_loop_snaps_where_visible_only();
  }
  {
    SCOPED_TRACE("determinism");
    deterministic();
  }
}

TEST(ContourSnapPhantom, InvisibleBoundaryAndEmptyTissueStayAsDrawn) {
  {
    SCOPED_TRACE("invisible stretches");
    where_the_boundary_is_invisible_strokes_stay_as_drawn();
  }
  {
    SCOPED_TRACE("tissue far from the boundary");
    stroke_over_tissue_far_from_the_boundary_stays_as_drawn();
  }
}

// --- bad input --------------------------------------------------------------------

TEST(ContourSnap, BadInputThrowsAndShortStrokesComeBackAsDrawn) {
  const SliceImage im = drawn_image();
  EXPECT_THROW(snap_stroke(im, {{0, 0}}, false), std::invalid_argument);
  EXPECT_THROW(snap_stroke(im, {{0, 0}, {1, 0}}, true), std::invalid_argument);
  EXPECT_THROW(snap_stroke(im, {{0, 0}, {std::nan(""), 0}}, false), std::invalid_argument);
  SnapOptions o;
  o.band_mm = 0;
  EXPECT_THROW(snap_stroke(im, arc(15, 0, 90), false, o), std::invalid_argument);
  o = {};
  o.edge_mm = o.band_mm;
  EXPECT_THROW(snap_stroke(im, arc(15, 0, 90), false, o), std::invalid_argument);
  o = {};
  o.min_confidence = 1.5;
  EXPECT_THROW(snap_stroke(im, arc(15, 0, 90), false, o), std::invalid_argument);
  SliceImage bad = im;
  bad.pixels.pop_back();
  EXPECT_THROW(snap_stroke(bad, arc(15, 0, 90), false), std::invalid_argument);
  // Under 1 mm: not run, as drawn.
  const SnapResult r = snap_stroke(im, {{15, 0}, {15, 0.6}}, false);
  EXPECT_FALSE(r.detected);
  EXPECT_EQ(r.plane, r.drawn);
  EXPECT_EQ(r.moved_fraction, 0.0);
}

