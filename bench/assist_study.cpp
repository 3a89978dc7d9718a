// The boundary detector's precision, refusal and coverage on the phantom
// over seeds (issue 12, docs/assist.md): the same planes, priors and scoring
// as tests/boundary_detector_test.cpp, as a table.
//   build/bench/assist_study [SEEDS=5] [SPACING_MM=0.5] [DIFFICULTY=none|easy|clinical|hard]
//   build/bench/assist_study --loop [SEEDS=5|A-B] [SPACING_MM=0.5] [DIFFICULTY=clinical] [PLANES=8]
// --loop runs the assist loop (core/assist/assist.h) from 2 of the demo session's
// contours and scores it (the end-to-end target, docs/assist.md); SEEDS
// A-B runs seeds A to B (held-out seeds: 6-10, 11-20). It also prints the
// accepted points' mean signed offset from the truth's cut (in the plane,
// negative inside) and the invisible ones by cause. With TRUSMESH_ASSIST_VERBOSE=1 (or 2) it prints every
// plane and run (and the bad points) and where the final surface is worst;
// TRUSMESH_ASSIST_ORACLE=1 also fits the truth's visible cut on the same
// planes instead of the proposals, =2 the accepted points moved onto the
// truth (what perfect placement or perfect coverage would give);
// TRUSMESH_ASSIST_DEFAULT_DETECTOR (the detector's own defaults instead of
// assist_detector_options), _BEAM_COS, _TRIM, _BAND, _MIN_CONFIDENCE, _SIGMA,
// _PRIOR_WEIGHT and _NO_PRIOR override AssistOptions for experiments;
// TRUSMESH_DETECTOR_SHARPNESS=MIN,FULL (or off), _SHARP_MM and
// _SHARP_COLUMNS_MM the detector's sharpness test (both modes);
// TRUSMESH_ASSIST_DUMP=FILE appends every visited plane's trace, one CSV
// row per column (factors, in a run or not, distance to the truth,
// visibility), for choosing the detector's tests on labelled columns.
// Per seed: 7 planes through the gland x 3 priors (the truth's cut inflated
// and deflated by 3 mm, an ellipse through 3 of its points), sampled at
// 0.3 mm, median speckle reduction, detection with the probe's beam.
//   within 1 mm — returned points within 1 mm of the true surface
//   hidden      — returned points where the phantom's visibility query
//                 (core/synthetic/phantom_visibility.h: faded sectors, calcification
//                 shadows, the grazing beam, outside the fan) says the
//                 boundary cannot be made out
//   coverage    — the truth's cut where visible (the same query), within
//                 1.5 mm of a returned point
#include "core/assist/assist.h"
#include "core/study/assist_score.h"
#include "core/assist/boundary_detector.h"
#include "core/study/evaluate.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/geometry/surface_distance.h"
#include "io/shape_model_io.h"
#include "io/speckle.h"
#include "tests/support/phantoms.h"
#include "tests/support/plane_curves.h"
#include "tests/support/proposal_scores.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>

using namespace trusmesh;
using trusmesh::test::three_points;

namespace {

/// Experiments on the detector's sharpness test (core/assist/boundary_detector.h):
/// TRUSMESH_DETECTOR_SHARPNESS=MIN,FULL (its ramp; "off": no test),
/// TRUSMESH_DETECTOR_SHARP_MM, TRUSMESH_DETECTOR_SHARP_COLUMNS_MM.
void detector_env(BoundaryDetectorOptions& o) {
  if (const char* v = std::getenv("TRUSMESH_DETECTOR_SHARPNESS")) {
    if (std::string(v) == "off") o.min_sharpness = -3, o.full_sharpness = -2;
    else if (std::sscanf(v, "%lf,%lf", &o.min_sharpness, &o.full_sharpness) != 2)
      std::fprintf(stderr, "assist_study: TRUSMESH_DETECTOR_SHARPNESS '%s' is not MIN,FULL or off (ignored)\n", v);
  }
  if (const char* v = std::getenv("TRUSMESH_DETECTOR_SHARP_MM")) o.sharp_mm = std::atof(v);
  if (const char* v = std::getenv("TRUSMESH_DETECTOR_SHARP_COLUMNS_MM")) o.sharp_columns_mm = std::atof(v);
}

/// With TRUSMESH_ASSIST_DUMP=FILE: every visited plane detected again as
/// the loop did (same prior, grid, filter, options, beam), one CSV row per
/// column of the trace (appended): its confidence and factors, whether it is
/// in a returned run, its distance to the truth and what the visibility
/// query says there. For choosing the detector's tests on labelled columns.
void dump_columns(const char* path, int seed, const AssistResult& r, const AssistOptions& ao, const Phantom& ph,
                  const PhantomVisibility& vis) {
  FILE* f = std::fopen(path, "a");
  if (!f) return;
  std::fseek(f, 0, SEEK_END);
  if (std::ftell(f) == 0)
    std::fprintf(f, "seed,step,col,in_run,confidence,contrast,margin,stability,echo,capsule,sharpness,step_ratio,inside,"
                    "outside,prominence,beam_cos,offset,dist,visible,vis_contrast,sector_fade,tangential,transmission,"
                    "cos_incidence\n");
  BoundaryDetectorOptions det = ao.detector;
  det.min_confidence = ao.min_confidence;
  const SurfaceDistance d(ph.truth);
  for (const AssistPlane& p : r.planes) {
    if (p.prior.size() < 3 || !p.skipped.empty()) continue;
    const SlicePlane sp(p.plane.origin, p.e1, p.e2);
    const SliceGrid grid = grid_around(p.prior, det.band_mm + det.window_mm + 1.0, ao.pixel_mm);
    SliceImage im = sample_slice(ph.volume, sp, grid);
    if (ao.filter) ao.filter(im.pixels, grid);
    const BoundaryProposal bp = detect_boundary(im, p.prior, det, ao.beam ? &*ao.beam : nullptr);
    const BoundaryTrace& t = bp.trace;
    for (size_t c = 0; c < t.point.size(); ++c) {
      bool in_run = false;
      for (const ProposedRun& run : bp.runs)
        for (const auto& q : run.plane) in_run = in_run || q == t.point[c];
      const Eigen::Vector3d w = sp.to_world(t.point[c]);
      const BoundaryVisibility b = vis.at(w);
      std::fprintf(f, "%d,%d,%zu,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%d,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                   seed, p.step, c, in_run ? 1 : 0, t.confidence[c], t.contrast[c], t.margin[c], t.stability[c], t.echo[c],
                   t.capsule[c], t.sharpness[c], t.step_ratio[c], t.inside[c], t.outside[c], t.prominence[c], t.beam_cos[c],
                   t.offset[c], d.distance(w), b.visible ? 1 : 0, b.contrast, b.sector_fade, b.tangential, b.transmission,
                   b.cos_incidence);
    }
  }
  std::fclose(f);
}


/// The phantom of a seed: DIFFICULTY's preset ("none": the defaults),
/// SPACING mm voxels, the mesh at resolution 48, 2 threads. False (with a
/// message) for an unknown difficulty.
bool study_phantom(int seed, double spacing, const std::string& difficulty, Phantom* out) {
  const std::optional<PhantomDifficulty> d = parse_difficulty(difficulty);
  if (!d && difficulty != "none") {
    std::fprintf(stderr, "assist_study: difficulty '%s' is not none, easy, clinical or hard\n", difficulty.c_str());
    return false;
  }
  *out = make_phantom(test::test_phantom_options(static_cast<unsigned>(seed), spacing, d));
  return true;
}

/// With TRUSMESH_ASSIST_VERBOSE set: per plane, the prior's distance to the
/// truth and each accepted run's precision, invisible share and confidence.
void print_planes(const AssistResult& r, const Phantom& ph, const PhantomVisibility& vis) {
  const SurfaceDistance d(ph.truth);
  for (const auto& p : r.planes) {
    const SlicePlane sp(p.plane.origin, p.e1, p.e2);
    double pm = 0, px = 0;
    for (const auto& q : p.prior) {
      const double x = d.distance(sp.to_world(q));
      pm += x / p.prior.size();
      px = std::max(px, x);
    }
    std::printf("  plane %d: support %.1f mm, prior %.0f mm (from the truth: mean %.2f, max %.2f mm), normal (%.2f %.2f %.2f) %s\n",
                p.step, p.target_support_mm, p.prior_mm, pm, px, p.plane.normal.x(), p.plane.normal.y(), p.plane.normal.z(),
                p.skipped.c_str());
    for (int id : p.accepted_ids) {
      const Contour* c = nullptr;
      for (const auto& k : r.session.contours)
        if (k.id == id) c = &k;
      long n = 0, w = 0, h = 0;
      double mc = 0, dm = 0;
      for (size_t k = 0; k < c->points.size(); ++k) {
        const double x = d.distance(c->points[k]);
        ++n, dm += x, mc += c->confidence[k];
        if (x <= 1) ++w;
        if (!vis.visible(c->points[k])) ++h;
      }
      std::printf("    run %d: %ld points, %.0f%% within 1 mm, %.0f%% invisible, mean distance %.2f mm, confidence %.2f\n", id,
                  n, 100.0 * w / n, 100.0 * h / n, dm / n, mc / n);
      if (std::getenv("TRUSMESH_ASSIST_VERBOSE") && std::string(std::getenv("TRUSMESH_ASSIST_VERBOSE")) == "2")
        for (size_t k = 0; k < c->points.size(); k += 3) {
          const double x = d.distance(c->points[k]);
          const BoundaryVisibility b = vis.at(c->points[k]);
          if (x > 1 || !b.visible)
            std::printf("      point %zu: %.2f mm, confidence %.2f, contrast %.2f, cos %.2f, %s\n", k, x, c->confidence[k],
                        b.contrast, b.cos_incidence, b.why().c_str());
        }
    }
  }
}

/// With TRUSMESH_ASSIST_VERBOSE: where the final surface is farthest from
/// the truth (both ways), and how far that is from every contour point and
/// from every visited plane.
void print_worst(const AssistResult& r, const Phantom& ph, const PhantomVisibility& vis) {
  const vspring::TriMesh fit = vspring::triangulate(r.final_fit.mesh);
  const SurfaceDistance to_fit(fit), to_truth(ph.truth);
  const auto report = [&](const char* what, const Eigen::Vector3d& p, double err) {
    double dc = 1e9, dp = 1e9;
    for (const Contour& c : r.session.contours)
      for (const auto& q : c.points) dc = std::min(dc, (q - p).norm());
    for (const AssistPlane& pl : r.planes) dp = std::min(dp, std::abs((p - pl.plane.origin).dot(pl.plane.normal)));
    const BoundaryVisibility b = vis.at(p);
    std::printf("  worst %s: %.2f mm at (%.1f %.1f %.1f), %.1f mm from a contour point, %.1f mm from a visited plane, %s (cos %.2f)\n",
                what, err, p.x(), p.y(), p.z(), dc, dp, b.why().c_str(), b.cos_incidence);
  };
  Eigen::Index bt = 0, bf = 0;
  double et = -1, ef = -1;
  for (Eigen::Index v = 0; v < ph.truth.V.rows(); ++v) {
    const double x = to_fit.distance(ph.truth.V.row(v).transpose());
    if (x > et) et = x, bt = v;
  }
  for (Eigen::Index v = 0; v < fit.V.rows(); ++v) {
    const double x = to_truth.distance(fit.V.row(v).transpose());
    if (x > ef) ef = x, bf = v;
  }
  report("truth->fit", ph.truth.V.row(bt).transpose(), et);
  report("fit->truth", fit.V.row(bf).transpose(), ef);
}

/// --loop: the end-to-end target of issue 12. Per seed: the demo session's
/// first contour and the first one on a plane >= 45 degrees from it (two
/// hand-drawn partial contours), then the assist loop (core/assist/assist.h) with
/// PLANES planes, median speckle reduction and the beam; the accepted points
/// scored against the truth and the visibility query, the final surface as
/// `trusmesh eval` scores it (mean, Hausdorff, Dice at 0.25 mm).
int loop_study(int first_seed, int last_seed, double spacing, const std::string& difficulty, int planes) {
  const int seeds = last_seed - first_seed + 1;
  std::printf("seed  contours  accepted_mm  points  within1mm  invisible  coverage  mean_mm  hausdorff_mm  dice    "
              "2-contour: mean  hausdorff  dice   seconds\n");
  long all_points = 0, all_within = 0, all_hidden = 0, all_signed_n = 0;
  std::map<std::string, long> hidden_why;  // the invisible accepted points by cause
  double all_signed = 0;
  double all_visible = 0, all_covered = 0, sum_mean = 0, sum_h = 0, sum_d = 0, worst_mean = 0, worst_h = 0, worst_d = 1;
  for (int seed = first_seed; seed <= last_seed; ++seed) {
    Phantom ph;
    if (!study_phantom(seed, spacing, difficulty, &ph)) return 2;
    Session in = ph.session;
    in.contours.clear();
    in.contours.push_back(ph.session.contours.at(0));
    const Eigen::Vector3d n0 = ph.session.contours[0].plane->normal;
    for (size_t i = 1; i < ph.session.contours.size(); ++i)
      if (std::abs(ph.session.contours[i].plane->normal.dot(n0)) < std::cos(45.0 * 3.14159265358979 / 180)) {
        in.contours.push_back(ph.session.contours[i]);
        break;
      }
    AssistOptions ao;
    ao.planes = planes;
    if (std::getenv("TRUSMESH_ASSIST_DEFAULT_DETECTOR")) ao.detector = BoundaryDetectorOptions{};  // the detector's own defaults, for comparison
    detector_env(ao.detector);
    if (!std::getenv("TRUSMESH_ASSIST_NO_PRIOR")) ao.fit.prior = io::shipped_prior();  // the shipped shape model
    ao.beam = BeamModel{ph.metadata.probe_origin, ph.metadata.probe_axis};
    if (const char* v = std::getenv("TRUSMESH_ASSIST_BEAM_COS")) ao.min_beam_cos = std::atof(v);  // experiments
    if (const char* v = std::getenv("TRUSMESH_ASSIST_TRIM")) ao.trim_mm = std::atof(v);
    if (const char* v = std::getenv("TRUSMESH_ASSIST_BAND")) ao.detector.band_mm = std::atof(v);
    if (const char* v = std::getenv("TRUSMESH_ASSIST_MIN_CONFIDENCE")) ao.min_confidence = std::atof(v);
    if (const char* v = std::getenv("TRUSMESH_ASSIST_SIGMA")) ao.proposed_uncertainty_mm = std::atof(v);
    if (const char* v = std::getenv("TRUSMESH_ASSIST_PRIOR_WEIGHT")) ao.fit.prior_weight = std::atof(v);
    ao.filter = [](std::vector<float>& px, const SliceGrid& g) {
      reduce_speckle(SpeckleFilter::median, px, g.width, g.height, g.spacing);
    };
    const auto t0 = std::chrono::steady_clock::now();
    const AssistResult r = run_assist(ph.volume, in, ao);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
    const AssistScore sc = score_assist(r, ph.truth, &vis);
    if (const char* dump = std::getenv("TRUSMESH_ASSIST_DUMP")) dump_columns(dump, seed, r, ao, ph, vis);
    if (std::getenv("TRUSMESH_ASSIST_VERBOSE")) {
      print_planes(r, ph, vis);
      print_worst(r, ph, vis);
    }
    {
      // Signed in-plane offset of the accepted points from the truth's cut (negative: inside).
      const auto [mean, cnt] = test::signed_offset(r, MeshSlicer(ph.truth));
      all_signed += mean * cnt, all_signed_n += cnt;
    }
    const Reference ref(ph.truth);
    if (std::getenv("TRUSMESH_ASSIST_ORACLE")) {
      // Experiment: the truth's visible cut on the same planes, in stretches of >= 8 mm, as the proposals.
      Session os = in;
      int id = 1000;
      const MeshSlicer ts(ph.truth);
      for (const AssistPlane& p : r.planes) {
        const vspring::Points loop = ts.loop(p.plane);
        std::vector<Eigen::Vector3d> cur;
        const auto flush = [&] {
          double L = 0;
          for (size_t k = 1; k < cur.size(); ++k) L += (cur[k] - cur[k - 1]).norm();
          if (L >= 8.0) {
            Contour c;
            c.id = id++;
            c.closed = false;
            c.plane = p.plane;
            c.points = cur;
            c.uncertainty_mm = ao.proposed_uncertainty_mm;
            os.contours.push_back(c);
          }
          cur.clear();
        };
        for (Eigen::Index k = 0; k < loop.rows(); ++k) {
          const Eigen::Vector3d w = loop.row(k).transpose();
          const BoundaryVisibility b = vis.at(w);
          if (b.visible && b.cos_incidence >= ao.min_beam_cos) cur.push_back(w);
          else flush();
        }
        flush();
      }
      if (std::string(std::getenv("TRUSMESH_ASSIST_ORACLE")) == "2") {
        // The accepted contours with each point moved onto the truth: the same coverage, no error.
        os = r.session;
        const SurfaceDistance sd(ph.truth);
        for (size_t k = in.contours.size(); k < os.contours.size(); ++k)
          for (auto& q : os.contours[k].points) q = sd.closest_point(q);
      }
      const Evaluation eo = ref.evaluate(vspring::triangulate(vspring::fit_contours(to_fit_input(os), ao.fit).mesh));
      std::printf("  oracle (%s): mean %.3f, hausdorff %.3f, dice %.4f\n",
                  std::string(std::getenv("TRUSMESH_ASSIST_ORACLE")) == "2" ? "the accepted points moved onto the truth"
                                                                           : "the truth's visible cut on the same planes",
                  eo.symmetric.mean, eo.symmetric.max, eo.dice);
    }
    const Evaluation e = ref.evaluate(vspring::triangulate(r.final_fit.mesh));
    const Evaluation e0 = ref.evaluate(vspring::triangulate(vspring::fit_contours(to_fit_input(in), ao.fit).mesh));
    std::printf("%4d  %8zu  %11.1f  %6ld  %8.1f%%  %8.2f%%  %7.1f%%  %7.3f  %12.3f  %.4f  %15.3f  %9.3f  %.4f  %7.1f\n", seed,
                r.session.contours.size(), r.accepted_mm(), sc.points, 100 * sc.precision(), 100 * sc.hidden_fraction(),
                100 * sc.coverage(), e.symmetric.mean, e.symmetric.max, e.dice, e0.symmetric.mean, e0.symmetric.max,
                e0.dice, sec);
    all_points += sc.points, all_within += sc.within_1mm, all_hidden += sc.hidden;
    for (const AssistPlane& p : r.planes)
      for (int id : p.accepted_ids)
        for (const Contour& c : r.session.contours)
          if (c.id == id)
            for (const auto& q : c.points) {
              const BoundaryVisibility b = vis.at(q);
              if (!b.visible) ++hidden_why[b.why()];
            }
    all_visible += sc.visible_mm, all_covered += sc.covered_mm;
    sum_mean += e.symmetric.mean, sum_h += e.symmetric.max, sum_d += e.dice;
    worst_mean = std::max(worst_mean, e.symmetric.mean), worst_h = std::max(worst_h, e.symmetric.max);
    worst_d = std::min(worst_d, e.dice);
  }
  std::printf(" all  points %ld, %.1f%% within 1 mm, %.2f%% invisible, coverage %.1f%%; surface mean %.3f mm (worst %.3f), "
              "Hausdorff %.3f mm (worst %.3f), Dice %.4f (worst %.4f)   (spacing %.2f mm, difficulty %s, %d planes)\n",
              all_points, 100.0 * all_within / std::max(1L, all_points), 100.0 * all_hidden / std::max(1L, all_points),
              100.0 * all_covered / std::max(1e-9, all_visible), sum_mean / seeds, worst_mean, sum_h / seeds, worst_h,
              sum_d / seeds, worst_d, spacing, difficulty.c_str(), planes);
  std::printf(" accepted points' mean signed in-plane offset from the truth's cut: %+.3f mm (negative: inside)\n",
              all_signed / std::max(1L, all_signed_n));
  std::printf(" invisible accepted points by cause:");
  for (const auto& [why, n] : hidden_why) std::printf(" %s: %ld;", why.c_str(), n);
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--loop") {
    // SEEDS: N (seeds 1..N) or A-B (seeds A..B, e.g. held-out 6-10).
    int first = 1, last = 5;
    if (argc > 2) {
      const std::string a = argv[2];
      const size_t dash = a.find('-');
      if (dash == std::string::npos) last = std::atoi(a.c_str());
      else first = std::atoi(a.substr(0, dash).c_str()), last = std::atoi(a.substr(dash + 1).c_str());
    }
    if (first < 1 || last < first) {
      std::fprintf(stderr, "assist_study: seeds '%s' is not N or A-B with 1 <= A <= B\n", argv[2]);
      return 2;
    }
    return loop_study(first, last, argc > 3 ? std::atof(argv[3]) : 0.5, argc > 4 ? argv[4] : "clinical",
                      argc > 5 ? std::atoi(argv[5]) : 8);
  }
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  const double spacing = argc > 2 ? std::atof(argv[2]) : 0.5;
  const std::string difficulty = argc > 3 ? argv[3] : "none";
  std::printf("seed  points  within1mm  hidden  coverage  runs  shortest_mm  mean_run_mm\n");
  long all_points = 0, all_within = 0, all_hidden = 0;
  double all_visible = 0, all_covered = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Phantom ph;
    if (!study_phantom(seed, spacing, difficulty, &ph)) return 2;
    const MeshSlicer slicer(ph.truth);
    const SurfaceDistance dist(ph.truth);
    const BeamModel beam{ph.metadata.probe_origin, ph.metadata.probe_axis};
    const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
    const Eigen::Vector3d c = ph.metadata.center, a = ph.metadata.probe_axis;
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> planes = {
        {c, a}, {c, Eigen::Vector3d::UnitX()}, {c, Eigen::Vector3d::UnitY()}, {c, Eigen::Vector3d(0.5, 0.2, 1.0)},
        {c, Eigen::Vector3d(-0.6, 0.4, 0.7)}, {c + 8.0 * a, a}, {c - 8.0 * a, a}};
    long points = 0, within = 0, hid = 0, runs = 0;
    double visible = 0, covered = 0, shortest = 1e9, run_mm = 0;
    for (const auto& [origin, normal] : planes) {
      const SlicePlane plane = SlicePlane::from_plane(Plane{origin, normal.normalized()});
      const std::vector<Eigen::Vector2d> cut = surface_prior(slicer, plane);
      if (cut.size() < 20) continue;
      for (const auto& prior : {offset_curve(cut, 3.0), offset_curve(cut, -3.0), ellipse_prior(three_points(cut))}) {
        BoundaryDetectorOptions opt;
        detector_env(opt);
        const SliceGrid grid = grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3);
        const SliceImage im = test::sample_median(ph, plane, grid);
        const BoundaryProposal p = detect_boundary(im, prior, opt, &beam);
        std::vector<Eigen::Vector2d> pts;
        for (const auto& r : p.runs) {
          ++runs;
          run_mm += r.length_mm;
          shortest = std::min(shortest, r.length_mm);
          for (size_t k = 0; k < r.world.size(); ++k) {
            ++points;
            if (dist.distance(r.world[k]) <= 1.0) ++within;
            if (!vis.visible(r.world[k])) ++hid;
            pts.push_back(r.plane[k]);
          }
        }
        const auto [vis_mm, cov_mm] =
            test::visible_and_covered(cut, plane, pts, [&](const Eigen::Vector3d& w) { return vis.visible(w); });
        visible += vis_mm, covered += cov_mm;
      }
    }
    std::printf("%4d  %6ld  %8.1f%%  %5.2f%%  %7.1f%%  %4ld  %11.1f  %11.1f\n", seed, points,
                100.0 * within / std::max(1L, points), 100.0 * hid / std::max(1L, points),
                100.0 * covered / std::max(1e-9, visible), runs, shortest, run_mm / std::max(1L, runs));
    all_points += points, all_within += within, all_hidden += hid, all_visible += visible, all_covered += covered;
  }
  std::printf(" all  %6ld  %8.1f%%  %5.2f%%  %7.1f%%   (spacing %.2f mm, difficulty %s)\n", all_points,
              100.0 * all_within / std::max(1L, all_points), 100.0 * all_hidden / std::max(1L, all_points),
              100.0 * all_covered / std::max(1e-9, all_visible), spacing, difficulty.c_str());
  return 0;
}
