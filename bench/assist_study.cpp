// The boundary detector's precision, refusal and coverage on the phantom
// over seeds (issue 12, docs/assist.md): the same planes, priors and scoring
// as tests/boundary_detector_test.cpp, as a table.
//   build/bench/assist_study [SEEDS=5] [SPACING_MM=0.5] [DIFFICULTY=none|easy|clinical|hard]
// Per seed: 7 planes through the gland x 3 priors (the truth's cut inflated
// and deflated by 3 mm, an ellipse through 3 of its points), sampled at
// 0.3 mm, median speckle reduction, detection with the probe's beam.
//   within 1 mm — returned points within 1 mm of the true surface
//   hidden      — returned points in a faded sector's cone (within its
//                 half-angle about the gland centre) or in a calcification's
//                 shadow (the beam from the probe axis passes within 1.1
//                 radius of the spot before the point), from the metadata
//   coverage    — the truth's cut, where in the fan and not hidden (sectors,
//                 shadows widened to 2 radii), within 1.5 mm of a returned point
#include "core/boundary_detector.h"
#include "core/mesh_slicer.h"
#include "core/phantom.h"
#include "core/surface_distance.h"
#include "io/speckle.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace trusmesh;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

bool hidden(const PhantomMetadata& md, const Eigen::Vector3d& p, double widen) {
  const Eigen::Vector3d d = (p - md.center).normalized();
  for (const auto& s : md.faded_sectors)
    if (std::acos(std::clamp(d.dot(s.axis), -1.0, 1.0)) < s.half_angle_deg * kDeg) return true;
  const Eigen::Vector3d a = md.probe_axis.normalized();
  const Eigen::Vector3d foot = md.probe_origin + (p - md.probe_origin).dot(a) * a;
  const double depth = (p - foot).norm();
  if (depth < 1e-9) return false;
  const Eigen::Vector3d u = (p - foot) / depth;
  for (const auto& s : md.calcifications) {
    const Eigen::Vector3d q = s.center - foot;
    const double t = q.dot(u);
    if (t > 0 && t < depth && (q - t * u).norm() < widen * s.radius_mm) return true;
  }
  return false;
}

std::vector<Eigen::Vector2d> three_points(const std::vector<Eigen::Vector2d>& cut) {
  size_t a = 0, b = 0;
  double best = -1;
  for (size_t i = 0; i < cut.size(); i += 2)
    for (size_t j = i + 1; j < cut.size(); j += 2)
      if ((cut[i] - cut[j]).norm() > best) best = (cut[i] - cut[j]).norm(), a = i, b = j;
  const Eigen::Vector2d ex = (cut[b] - cut[a]).normalized();
  size_t c = 0;
  double far = -1;
  for (size_t i = 0; i < cut.size(); ++i) {
    const Eigen::Vector2d q = cut[i] - cut[a];
    const double h = std::abs(q.x() * ex.y() - q.y() * ex.x());
    if (h > far) far = h, c = i;
  }
  return {cut[a], cut[b], cut[c]};
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  const double spacing = argc > 2 ? std::atof(argv[2]) : 0.5;
  const std::string difficulty = argc > 3 ? argv[3] : "none";
  std::printf("seed  points  within1mm  hidden  coverage  runs  shortest_mm  mean_run_mm\n");
  long all_points = 0, all_within = 0, all_hidden = 0;
  double all_visible = 0, all_covered = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    PhantomOptions o;
    if (difficulty == "easy") apply_difficulty(o, PhantomDifficulty::Easy);
    else if (difficulty == "clinical") apply_difficulty(o, PhantomDifficulty::Clinical);
    else if (difficulty == "hard") apply_difficulty(o, PhantomDifficulty::Hard);
    else if (difficulty != "none") {
      std::fprintf(stderr, "assist_study: difficulty '%s' is not none, easy, clinical or hard\n", difficulty.c_str());
      return 2;
    }
    o.seed = static_cast<unsigned>(seed);
    o.spacing_mm = spacing;
    o.mesh_resolution = 48;
    o.threads = 2;
    const Phantom ph = make_phantom(o);
    const MeshSlicer slicer(ph.truth);
    const SurfaceDistance dist(ph.truth);
    const BeamModel beam{ph.metadata.probe_origin, ph.metadata.probe_axis};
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
        const BoundaryDetectorOptions opt;
        const SliceGrid grid = grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3);
        SliceImage im = sample_slice(ph.volume, plane, grid);
        reduce_speckle(SpeckleFilter::median, im.pixels, grid.width, grid.height, grid.spacing);
        const BoundaryProposal p = detect_boundary(im, prior, opt, &beam);
        std::vector<Eigen::Vector2d> pts;
        for (const auto& r : p.runs) {
          ++runs;
          run_mm += r.length_mm;
          shortest = std::min(shortest, r.length_mm);
          for (size_t k = 0; k < r.world.size(); ++k) {
            ++points;
            if (dist.distance(r.world[k]) <= 1.0) ++within;
            if (hidden(ph.metadata, r.world[k], 1.1)) ++hid;
            pts.push_back(r.plane[k]);
          }
        }
        for (size_t i = 0; i < cut.size(); ++i) {
          const Eigen::Vector2d u = cut[i], v = cut[(i + 1) % cut.size()];
          const double L = (v - u).norm();
          const int n = std::max(1, static_cast<int>(std::ceil(L / 0.5)));
          for (int k = 0; k < n; ++k) {
            const Eigen::Vector2d x = u + (k + 0.5) / n * (v - u);
            const Eigen::Vector3d w = plane.to_world(x);
            if (!ph.scene.in_fan(w, 2.0) || hidden(ph.metadata, w, 2.0)) continue;
            visible += L / n;
            for (const auto& y : pts)
              if ((y - x).norm() <= 1.5) {
                covered += L / n;
                break;
              }
          }
        }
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
