// Accuracy of the whole fit against known truth (seed Case Study 2): our
// analytic shapes cut by random oblique planes, messy input with displaced
// contours, and real prostate glands (MSD label maps) where present.
#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/voxelize.h"
#include "io/label_surface.h"
#include "vspring/deform.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <random>

using namespace trusmesh;

namespace {

struct Score {
  DistanceStats sym;
  double dice = 0;
  MeshCheck check;
};

std::vector<Contour> partial_contours(const vspring::TriMesh& truth, int planes, unsigned seed) {
  SampleOptions s;
  s.scheme = Scheme::ObliquePartial;
  s.count = planes;
  s.seed = seed;
  return sample_contours(truth, s);
}

std::vector<vspring::Contour> fit_input(const std::vector<Contour>& cs) {
  Session session;
  session.contours = cs;
  return to_fit_input(session);
}

Score score(const vspring::TriMesh& truth, const vspring::QuadMesh& fitted, bool with_dice = false) {
  Score s;
  const vspring::TriMesh tri = vspring::triangulate(fitted);
  s.sym = symmetric_distance(truth, tri, 4.0);
  s.check = check_mesh(tri);
  if (with_dice) s.dice = dice(truth, tri, 0.25);
  return s;
}

}  // namespace

// Ellipsoid and prostate-like shape (~45 x 35 x 30 mm), 20 random oblique
// planes keeping partial arcs of 25–60 % of each loop: watertight, no self-
// intersections, mean symmetric distance <= 0.2 mm, Hausdorff <= 1.5 mm at
// the default output level.
TEST(FitAccuracy, PartialObliqueContoursOnAnalyticShapes) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  const StarShape shapes[] = {ellipsoid_shape({5, -12, 40}, {22.5, 17.5, 15}, rot), prostate_like_shape({10, -20, 35})};
  const char* names[] = {"ellipsoid", "prostate-like"};
  for (int k = 0; k < 2; ++k) {
    const vspring::TriMesh truth = shape_mesh(shapes[k], 64);
    for (unsigned seed : {1u, 2u, 3u}) {
      const auto cs = partial_contours(truth, 20, seed);
      const vspring::FitResult r = vspring::fit_contours(fit_input(cs));
      const Score s = score(truth, r.mesh);
      std::printf("%s seed %u: %zu contours, %d points, mean %.3f mm, Hausdorff %.3f mm, %d iterations, %.1f ms\n", names[k],
                  seed, cs.size(), r.report.contour_points, s.sym.mean, s.sym.max, r.report.iterations, r.report.fit_ms);
      EXPECT_TRUE(s.check.stats.watertight()) << names[k] << " seed " << seed;
      EXPECT_EQ(s.check.self_intersections, 0) << names[k] << " seed " << seed;
      EXPECT_LE(s.sym.mean, 0.2) << names[k] << " seed " << seed;
      EXPECT_LE(s.sym.max, 1.5) << names[k] << " seed " << seed;
    }
  }
}

// Real contours are messy: 15 good contours plus 2 displaced by 5–10 mm.
// Away from the displaced ones (truth vertices more than 20 mm from them) the
// surface stays as close to the truth as without them.
TEST(FitAccuracy, DisplacedContoursDoNotSpoilTheRest) {
  const vspring::TriMesh truth = shape_mesh(prostate_like_shape({10, -20, 35}), 64);
  const SurfaceDistance to_truth(truth);
  for (unsigned seed : {11u, 12u, 13u, 14u}) {
    SampleOptions so;
    so.scheme = Scheme::ObliqueFull;  // 15 good full loops on random oblique planes
    so.count = 15;
    so.seed = seed;
    std::vector<Contour> cs = sample_contours(truth, so);
    // Two more stretches of boundary (partial arcs on two other planes),
    // shifted within their planes by 5–10 mm.
    SampleOptions bad = so;
    bad.scheme = Scheme::ObliquePartial;
    bad.count = 2;
    bad.seed = seed + 100;
    std::vector<Contour> extra = sample_contours(truth, bad);
    extra.resize(2);
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector3d> displaced;
    for (Contour& c : extra) {
      const Eigen::Vector3d n = c.plane->normal, u = n.unitOrthogonal(), v = n.cross(u);
      const double ang = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
      const double shift = std::uniform_real_distribution<double>(5, 10)(rng);
      for (auto& p : c.points) {
        p += shift * (std::cos(ang) * u + std::sin(ang) * v);
        displaced.push_back(p);
      }
      cs.push_back(c);
    }
    const std::vector<Contour> good(cs.begin(), cs.begin() + 15);
    const vspring::FitResult with = vspring::fit_contours(fit_input(cs));
    const vspring::FitResult without = vspring::fit_contours(fit_input(good));
    // Weighted down where they disagree (parts of a shifted arc may still
    // run along the surface and keep their weight); the good ones not.
    EXPECT_LT(with.report.contour_weights[15], 0.6) << "seed " << seed;
    EXPECT_LT(with.report.contour_weights[16], 0.6) << "seed " << seed;
    for (size_t c = 0; c < 15; ++c) EXPECT_GT(with.report.contour_weights[c], 0.8) << "seed " << seed << " contour " << c;
    for (const vspring::Conflict& k : with.report.conflicts)
      EXPECT_TRUE(k.downweighted_index == 15 || k.downweighted_index == 16) << "seed " << seed << ": contour index " << k.downweighted_index;
    // Distances from the truth's vertices far from the displaced contours.
    const SurfaceDistance dw(vspring::triangulate(with.mesh)), dwo(vspring::triangulate(without.mesh));
    double sw = 0, swo = 0, mw = 0, mwo = 0;
    long n = 0;
    for (Eigen::Index i = 0; i < truth.V.rows(); ++i) {
      const Eigen::Vector3d p = truth.V.row(i).transpose();
      double near = 1e9;
      for (const auto& q : displaced) near = std::min(near, (q - p).norm());
      if (near < 20) continue;
      const double a = dw.distance(p), b = dwo.distance(p);
      sw += a;
      swo += b;
      mw = std::max(mw, a);
      mwo = std::max(mwo, b);
      ++n;
    }
    ASSERT_GT(n, 2000) << "seed " << seed << ": nothing far from the displaced contours";
    std::printf("seed %u: away from displaced contours (%ld points): mean %.3f mm (without them %.3f), max %.3f (%.3f)\n", seed,
                n, sw / n, swo / n, mw, mwo);
    EXPECT_LE(sw / n, 1.25 * swo / n + 0.03) << "seed " << seed;
    EXPECT_LE(mw, 1.25 * mwo + 0.2) << "seed " << seed;
    EXPECT_TRUE(check_mesh(vspring::triangulate(with.mesh)).ok());
  }
}

// Real glands: 20 partial contours cut from the smoothed surface of each MSD
// label map (label > 0): mean <= 0.5 mm, Dice >= 0.96.
TEST(FitAccuracy, RealProstateGlandsFromMSD) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real data not found at " << dir << " (../shared/data is absent): skipped";
  int glands = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (path.size() < 7 || path.substr(path.size() - 7) != ".nii.gz") continue;
    const vspring::TriMesh truth = io::label_surface(path);
    std::vector<Contour> cs = partial_contours(truth, 14, 5);
    if (cs.size() > 20) cs.resize(20);
    ASSERT_EQ(cs.size(), 20u) << path;
    vspring::FitOptions exact;
    exact.uncertainty_mm = 0;  // contours cut exactly from the truth
    const vspring::FitResult r = vspring::fit_contours(fit_input(cs), exact);
    const Score s = score(truth, r.mesh, true);
    std::printf("%s: %zu contours, mean %.3f mm, p95 %.3f, Hausdorff %.3f mm, Dice %.4f, %.1f ms\n",
                entry.path().filename().string().c_str(), cs.size(), s.sym.mean, s.sym.p95, s.sym.max, s.dice, r.report.fit_ms);
    EXPECT_TRUE(s.check.ok()) << path;
    EXPECT_LE(s.sym.mean, 0.5) << path;
    EXPECT_GE(s.dice, 0.96) << path;
    ++glands;
  }
  EXPECT_GT(glands, 0);
}

// Issue 10, "a clean session reports no conflict": two hands erring in
// opposite directions. The case that used to report one (bench/robustness_study
// --part 1: the rotated 45 x 35 x 30 mm ellipsoid, seed 1, 30 partial
// contours with hand-like noise at the stated sigma): contours 6 and 16 cross
// about 3 sigma either side of the boundary, a gap of 6.2 sigma (over the 4
// sqrt(2) sigma a pair may differ by), yet each is within its own noise of the
// surface, which averages them. A conflict needs one of the two further from
// the surface than 4 of its own sigma (vspring/conflicts.h,
// off_surface_threshold).
TEST(FitConflicts, OppositeHandErrorsWithinTheirNoiseAreNoConflict) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  const vspring::TriMesh truth = shape_mesh(ellipsoid_shape(Eigen::Vector3d::Zero(), {22.5, 17.5, 15}, rot), 64);
  for (double sigma : {0.5, 1.0}) {
    SampleOptions so;
    so.scheme = Scheme::ObliquePartial;
    so.count = 30;
    so.seed = 1;
    so.noise_mm = sigma;
    so.noise_kind = NoiseKind::Hand;
    Session s;
    s.contours = study::sample_n_contours(truth, so);
    vspring::FitOptions o;
    o.uncertainty_mm = sigma;
    const vspring::FitResult r = vspring::fit_contours(to_fit_input(s), o);
    for (const vspring::Conflict& k : r.report.conflicts)
      ADD_FAILURE() << "sigma " << sigma << ": conflict between contours " << k.contour_a << " and " << k.contour_b << ", gap "
                    << k.gap_mm << " mm";
  }
  // The same contours with one of them really off: 12 mm along its in-plane
  // normal over its second half is still a conflict, under its session id.
  SampleOptions so;
  so.scheme = Scheme::ObliquePartial;
  so.count = 30;
  so.seed = 1;
  so.noise_mm = 1.0;
  so.noise_kind = NoiseKind::Hand;
  Session s;
  s.contours = study::sample_n_contours(truth, so);
  Contour& c = s.contours[5];
  const size_t P = c.points.size();
  std::vector<Eigen::Vector3d> shifted = c.points;
  for (size_t i = P / 2; i < P; ++i) {
    const Eigen::Vector3d t = c.points[std::min(i + 1, P - 1)] - c.points[i - 1];
    Eigen::Vector3d m = c.plane->normal.cross(t).normalized();
    if (m.dot(c.points[i]) < 0) m = -m;  // outward: the ellipsoid is centred at the origin
    shifted[i] += 12.0 * m;
  }
  c.points = shifted;
  vspring::FitOptions o;
  o.uncertainty_mm = 1.0;
  const vspring::FitResult r = vspring::fit_contours(to_fit_input(s), o);
  ASSERT_FALSE(r.report.conflicts.empty());
  for (const vspring::Conflict& k : r.report.conflicts) EXPECT_EQ(k.downweighted, s.contours[5].id) << k.gap_mm;
}
