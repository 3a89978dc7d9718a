// Snapping a stroke (issue 12, core/assist/contour_snap.h, docs/assist.md
// "Snapping"): the time of one snap, and the same measurement as
// tests/contour_snap_test.cpp over several phantoms.
//   build/bench/snap_bench --benchmark_min_time=1       the benchmarks
//   build/bench/snap_bench study [SEEDS=5] [SPACING_MM=0.55] [SIGMA_MM=1] [DETECTOR=snap|default]
// (SIGMA_MM: the wobble, 0 = strokes exactly on the truth's cut; DETECTOR:
// snap_detector_options() or BoundaryDetectorOptions' defaults;
// TRUSMESH_DETECTOR_SHARPNESS=MIN,FULL or off sets the detector's
// sharpness test, for experiments.)
// Input: the phantom at PhantomDifficulty::clinical. Benchmarks: seed 4 at
// its default 0.35 mm voxels, the plane across the probe axis through the
// gland's centre, a 30 mm stroke = the truth's cut on the longest visible
// stretch with a smooth hand wobble (sigma 1 mm, correlation 5 mm, the
// model of core/synthetic/shapes.cpp's hand noise). Study: per seed, 7 planes through
// the gland; open strokes of up to 30 mm on every visible stretch of the
// truth's cut (>= 16 mm) with that wobble, drawn either way round, scored
// where PhantomVisibility says the boundary is visible (the in-plane
// distance to the cut); strokes along every invisible stretch (>= 8 mm),
// scored where it is invisible (how many points moved, by how much); and
// 25 mm strokes over tissue 8 mm outside the gland, away from the bladder,
// shadows and faded sectors (how many moved). Median speckle reduction and
// the probe's beam throughout, as the studio would.
#include "core/assist/contour_snap.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "io/speckle.h"
#include "tests/support/phantoms.h"
#include "tests/support/plane_curves.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace {

using namespace trusmesh;
using namespace trusmesh::test;

Phantom clinical(unsigned seed, double spacing) {
  return make_phantom(test_phantom_options(seed, spacing, PhantomDifficulty::Clinical));
}

/// Stretches [first, last] of loop indices (last may pass the end: wrap)
/// where visible == want, at least min_mm long (points every 0.4 mm).
std::vector<std::pair<int, int>> stretches(const std::vector<bool>& visible, bool want, double min_mm) {
  const int n = static_cast<int>(visible.size());
  int start = -1;
  for (int i = 0; i < n; ++i)
    if (visible[static_cast<size_t>(i)] != want) {
      start = i;
      break;
    }
  if (start < 0) return {{0, n - 1}};
  std::vector<std::pair<int, int>> out;
  int first = -1;
  for (int k = 1; k <= n; ++k) {
    const int i = start + k;
    const bool v = visible[static_cast<size_t>(i % n)] == want;
    if (v && first < 0) first = i;
    if ((!v || k == n) && first >= 0) {
      const int last = v ? i : i - 1;
      if ((last - first) * 0.4 >= min_mm) out.push_back({first, last});
      first = -1;
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> piece(const std::vector<Eigen::Vector2d>& loop, int first, int last) {
  std::vector<Eigen::Vector2d> out;
  for (int i = first; i <= last; ++i) out.push_back(loop[static_cast<size_t>(i) % loop.size()]);
  return out;
}

int study(int seeds, double spacing, double sigma, const SnapOptions& opt) {
  std::printf("seed | visible: points, drawn mm, snapped mm, signed of the moved (+ outside), moved %% | invisible: points, "
              "moved %%, mean shift mm | tissue: points, moved %%\n");
  double all_before = 0, all_after = 0;
  long all_vis = 0, all_hid = 0, all_hid_moved = 0, all_t = 0, all_t_moved = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Phantom ph = clinical(static_cast<unsigned>(seed), spacing);
    const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
    const MeshSlicer slicer(ph.truth);
    long nv = 0, mv = 0, nh = 0, mh = 0, nt = 0, mt = 0;
    double before = 0, after = 0, shift = 0, signed_moved = 0;
    unsigned wseed = 100;
    for (const SlicePlane& plane : gland_planes(ph)) {
      const std::vector<Eigen::Vector2d> loop = resample_loop(surface_prior(slicer, plane), 0.4);
      const std::vector<Eigen::Vector2d> nn = normals(loop, true);
      std::vector<bool> visible;
      for (const auto& p : loop) visible.push_back(vis.visible(plane.to_world(p)));
      auto stroke_of = [&](int first, int last) {
        std::vector<Eigen::Vector2d> s = wobble(piece(loop, first, last), piece(nn, first, last), sigma, 5.0, wseed);
        if (wseed++ % 2) std::reverse(s.begin(), s.end());
        return s;
      };
      for (const auto& [first, last] : stretches(visible, true, 16.0)) {
        const int len = std::min(last - first, 75);
        const int start = first + (last - first - len) / 2;
        const SnapResult r = snap_on_phantom(ph, plane, stroke_of(start, start + len), false, opt);
        for (size_t i = 0; i < r.plane.size(); ++i) {
          if (!vis.visible(r.world[i])) continue;
          ++nv, mv += r.moved[i];
          before += to_loop(loop, r.drawn[i]), after += to_loop(loop, r.plane[i]);
          if (r.moved[i]) signed_moved += (inside(loop, r.plane[i]) ? -1 : 1) * to_loop(loop, r.plane[i]);
        }
      }
      for (const auto& [first, last] : stretches(visible, false, 8.0)) {
        const SnapResult r = snap_on_phantom(ph, plane, stroke_of(first, last), false, opt);
        for (size_t i = 0; i < r.plane.size(); ++i) {
          if (vis.visible(r.world[i]) || vis.visible(plane.to_world(r.drawn[i]))) continue;
          ++nh, mh += r.moved[i], shift += (r.plane[i] - r.drawn[i]).norm();
        }
      }
      const std::vector<Eigen::Vector2d> far = offset_curve(loop, 8.0);
      const std::vector<Eigen::Vector2d> fn = normals(far, true);
      std::vector<Eigen::Vector2d> line, ln;
      for (size_t i = 0; i < far.size() && line.size() < 62; ++i) {
        const Eigen::Vector3d w = plane.to_world(far[i]);
        const PhantomScene& sc = ph.scene;
        const bool near_bladder =
            sc.bladder_radii.minCoeff() > 0 &&
            ((w - sc.bladder_center).cwiseQuotient(sc.bladder_radii).norm() - 1.0) * sc.bladder_radii.minCoeff() < 6.0;
        if (!sc.in_fan(w, 4.0) || sc.transmission(w) < 0.95 || vis.at(w).fade > 0.05 || near_bladder) {
          line.clear(), ln.clear();
          continue;
        }
        line.push_back(far[i]), ln.push_back(fn[i]);
      }
      if (line.size() >= 62) {
        const SnapResult r = snap_on_phantom(ph, plane, wobble(line, ln, sigma, 5.0, wseed++), false, opt);
        for (size_t i = 0; i < r.plane.size(); ++i) ++nt, mt += r.moved[i];
      }
    }
    std::printf("%4d | %5ld %.3f %.3f %+.3f %5.1f | %5ld %5.1f %.3f | %5ld %5.1f\n", seed, nv, before / std::max(1L, nv),
                after / std::max(1L, nv), signed_moved / std::max(1L, mv), 100.0 * mv / std::max(1L, nv), nh, 100.0 * mh / std::max(1L, nh),
                shift / std::max(1L, nh), nt, 100.0 * mt / std::max(1L, nt));
    all_before += before, all_after += after, all_vis += nv, all_hid += nh, all_hid_moved += mh, all_t += nt, all_t_moved += mt;
  }
  std::printf(" all | %5ld %.3f %.3f       | %5ld %5.1f       | %5ld %5.1f\n", all_vis, all_before / std::max(1L, all_vis),
              all_after / std::max(1L, all_vis), all_hid, 100.0 * all_hid_moved / std::max(1L, all_hid), all_t,
              100.0 * all_t_moved / std::max(1L, all_t));
  return 0;
}

// --- benchmarks -------------------------------------------------------------

struct Setup {
  Phantom ph;
  SlicePlane plane;
  std::vector<Eigen::Vector2d> stroke;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup st{clinical(4, 0.35), {}, {}};
    st.plane = SlicePlane::from_plane(Plane{st.ph.metadata.center, st.ph.metadata.probe_axis});
    const PhantomVisibility vis(st.ph.shape, st.ph.scene, st.ph.options);
    const MeshSlicer slicer(st.ph.truth);
    const std::vector<Eigen::Vector2d> loop = resample_loop(surface_prior(slicer, st.plane), 0.4);
    std::vector<bool> visible;
    for (const auto& p : loop) visible.push_back(vis.visible(st.plane.to_world(p)));
    std::pair<int, int> best{0, 75};
    for (const auto& r : stretches(visible, true, 16.0))
      if (r.second - r.first > best.second - best.first) best = r;
    const int len = std::min(best.second - best.first, 75);  // 30 mm
    const int start = best.first + (best.second - best.first - len) / 2;
    st.stroke = wobble(piece(loop, start, start + len), piece(normals(loop, true), start, start + len), 1.0, 5.0, 7);
    return st;
  }();
  return s;
}

// Arg 0: snap_stroke alone on an already sampled, median-filtered slice;
// 1: sampling the stroke's grid + median + snap (what a stroke costs).
void BM_SnapStroke(benchmark::State& state) {
  const Setup& s = setup();
  const BeamModel beam = beam_of(s.ph);
  const SliceGrid grid = snap_grid(s.stroke);
  const SliceImage pre = sample_median(s.ph, s.plane, grid);
  double moved = 0;
  for (auto _ : state) {
    SnapResult r;
    if (state.range(0) == 0) {
      r = snap_stroke(pre, s.stroke, false, {}, &beam);
    } else {
      r = snap_stroke(sample_median(s.ph, s.plane, grid), s.stroke, false, {}, &beam);
    }
    moved = r.moved_fraction;
    benchmark::DoNotOptimize(r.plane.data());
  }
  state.SetLabel(state.range(0) ? "sample + median + snap" : "snap only");
  state.counters["points"] = static_cast<double>(snap_stroke(pre, s.stroke, false, {}, &beam).plane.size());
  state.counters["pixels"] = static_cast<double>(grid.width) * grid.height;
  state.counters["moved"] = moved;
}
BENCHMARK(BM_SnapStroke)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "study") == 0) {
    const int seeds = argc >= 3 ? std::atoi(argv[2]) : 5;
    const double spacing = argc >= 4 ? std::atof(argv[3]) : 0.55;
    const double sigma = argc >= 5 ? std::atof(argv[4]) : 1.0;
    const std::string det = argc >= 6 ? argv[5] : "snap";
    if (seeds < 1 || !(spacing >= 0.1 && spacing <= 2.0) || !(sigma >= 0) || (det != "snap" && det != "default")) {
      std::fprintf(stderr, "usage: snap_bench study [SEEDS >= 1] [SPACING_MM in 0.1..2] [SIGMA_MM >= 0] [snap|default]\n");
      return 2;
    }
    SnapOptions opt;
    if (det == "default") opt.detector = BoundaryDetectorOptions{};
    // Experiments on the detector's sharpness test: TRUSMESH_DETECTOR_SHARPNESS=MIN,FULL (or "off").
    if (const char* v = std::getenv("TRUSMESH_DETECTOR_SHARPNESS")) {
      if (std::string(v) == "off") opt.detector.min_sharpness = -3, opt.detector.full_sharpness = -2;
      else if (std::sscanf(v, "%lf,%lf", &opt.detector.min_sharpness, &opt.detector.full_sharpness) != 2)
        std::fprintf(stderr, "snap_bench: TRUSMESH_DETECTOR_SHARPNESS '%s' is not MIN,FULL or off (ignored)\n", v);
    }
    return study(seeds, spacing, sigma, opt);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
