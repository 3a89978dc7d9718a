// Issue 20, the fit on real anatomy: nothing drawn is set aside in silence,
// the smoothing comes from the contours (sigma estimated where they cross),
// every fit converges. Analytic shapes in code; real glands (MSD label maps)
// where ../shared/data is present.
#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "io/label_surface.h"
#include "vspring/deform.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>

using namespace trusmesh;

namespace {

std::vector<vspring::Contour> fit_input(const std::vector<Contour>& cs) {
  Session s;
  s.contours = cs;
  return to_fit_input(s);
}

std::vector<Contour> cut(const vspring::TriMesh& truth, int count, unsigned seed, double noise = 0,
                         NoiseKind kind = NoiseKind::Hand) {
  SampleOptions o;
  o.scheme = Scheme::ObliquePartial;
  o.count = count;
  o.seed = seed;
  o.noise_mm = noise;
  o.noise_kind = kind;
  return study::sample_n_contours(truth, o);
}

/// A circle (or arc) of radius r about c in the plane of unit vectors u, v, world mm.
vspring::Contour arc(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double from,
                     double to, int n, int id) {
  vspring::Contour k;
  k.id = id;
  k.closed = false;
  k.points.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = from + (to - from) * i / (n - 1);
    k.points.row(i) = (c + r * (std::cos(t) * u + std::sin(t) * v)).transpose();
  }
  return k;
}

std::vector<vspring::Contour> great_circles(double R, int count) {
  std::vector<vspring::Contour> cs;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d n = Eigen::AngleAxisd(M_PI * k / count, Eigen::Vector3d(0.2, 1, 0.1).normalized()) *
                              Eigen::Vector3d(1, 0.1, 0.3).normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    vspring::Contour c = arc(Eigen::Vector3d::Zero(), R, u, v, 0, 2 * M_PI * (1 - 1.0 / 200), 200, k + 1);
    c.closed = true;
    cs.push_back(c);
  }
  return cs;
}

}  // namespace

// Exact cuts give sigma ~ 0 (interpolation); a hand that errs by about 1 mm
// gives about 1 mm; white noise of 0.5 mm about its component across the
// boundary. Three shapes, two seeds each.
TEST(FitSigma, EstimatedFromTheContoursCrossings) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  const std::vector<vspring::TriMesh> shapes = {shape_mesh(prostate_like_shape(), 64),
                                                shape_mesh(ellipsoid_shape(Eigen::Vector3d::Zero(), {22.5, 17.5, 15}, rot), 64),
                                                shape_mesh(ellipsoid_shape(Eigen::Vector3d(5, -3, 2), {20, 20, 20}), 64)};
  for (size_t s = 0; s < shapes.size(); ++s)
    for (unsigned seed : {1u, 2u}) {
      const vspring::FitResult exact = vspring::fit_contours(fit_input(cut(shapes[s], 20, seed)));
      EXPECT_EQ(exact.report.uncertainty_source, "estimated") << s << "/" << seed;
      EXPECT_GE(exact.report.uncertainty_crossings, vspring::FitReport{}.uncertainty_crossings + 5);
      EXPECT_LT(exact.report.uncertainty_estimated_mm, 0.1) << "shape " << s << ", seed " << seed << ": exact cuts";
      for (double sigma : exact.report.contour_uncertainty_mm) EXPECT_EQ(sigma, exact.report.uncertainty_estimated_mm);
      const vspring::FitResult hand = vspring::fit_contours(fit_input(cut(shapes[s], 20, seed, 1.0)));
      EXPECT_GT(hand.report.uncertainty_estimated_mm, 0.55) << "shape " << s << ", seed " << seed << ": hand 1 mm";
      EXPECT_LT(hand.report.uncertainty_estimated_mm, 1.45) << "shape " << s << ", seed " << seed << ": hand 1 mm";
    }
  // A stated sigma wins: the estimate is reported, not used.
  vspring::FitOptions stated;
  stated.uncertainty_mm = 0.5;
  const vspring::FitResult r = vspring::fit_contours(fit_input(cut(shapes[0], 20, 1, 1.0)), stated);
  EXPECT_EQ(r.report.uncertainty_source, "option");
  EXPECT_GT(r.report.uncertainty_estimated_mm, 0.55);
  for (double sigma : r.report.contour_uncertainty_mm) EXPECT_EQ(sigma, 0.5);
}

// Only parallel slices: no crossing, no estimate; the hand-drawn default is
// used, and the report says so.
TEST(FitSigma, TooFewCrossingsFallBackToTheHandDrawnDefault) {
  SampleOptions o;
  o.scheme = Scheme::ParallelFull;
  o.count = 8;
  const vspring::FitResult r = vspring::fit_contours(fit_input(sample_contours(shape_mesh(prostate_like_shape(), 48), o)));
  EXPECT_EQ(r.report.uncertainty_source, "default");
  EXPECT_TRUE(std::isnan(r.report.uncertainty_estimated_mm));
  for (double sigma : r.report.contour_uncertainty_mm) EXPECT_EQ(sigma, vspring::kHandDrawnUncertaintyMm);
}

// An arc that no other contour crosses, 5 mm outside the sphere the others
// draw: nothing contradicts it, so every one of its points keeps its full
// weight, and the surface either reaches it or the report names it as not
// reached. Nothing in between.
TEST(FitSilence, AStretchThatNothingContradictsIsNeverSetAside) {
  const double R = 20;
  std::vector<vspring::Contour> cs = great_circles(R, 3);
  // On the plane z = 14 (a small circle of radius ~14.3 of the sphere), a
  // short arc pushed 5 mm outward, between the great circles' crossings.
  const Eigen::Vector3d c(0, 0, 14), X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY();
  const double rr = std::sqrt(R * R - 14 * 14) + 5;
  cs.push_back(arc(c, rr, X, Y, 0.2, 0.6, 40, 9));
  const vspring::FitResult r = vspring::fit_contours(cs);
  ASSERT_EQ(r.report.point_weights.size(), cs.size());
  for (double w : r.report.point_weights.back()) EXPECT_EQ(w, 1.0);
  EXPECT_EQ(r.report.contour_weights.back(), 1.0);
  EXPECT_TRUE(r.report.set_aside.empty());
  const std::vector<double> d = vspring::point_surface_distances(vspring::triangulate(r.mesh), cs.back().points);
  const double far = std::max(2.0, 4.0 * r.report.contour_uncertainty_mm.back());
  for (size_t p = 0; p < d.size(); ++p) {
    if (d[p] <= far) continue;
    bool named = false;
    for (const vspring::NotReached& n : r.report.not_reached)
      named = named || (n.contour == 9 && static_cast<int>(p) >= n.first_point && static_cast<int>(p) <= n.last_point);
    EXPECT_TRUE(named) << "point " << p << " is " << d[p] << " mm off the surface and named nowhere";
  }
  EXPECT_TRUE(r.report.converged);
}

// A narrow spike (2 mm wide, 12 mm out) on one contour, nothing crossing
// it: at a coarse template the surface cannot bend that far, and the report
// names the stretch as not reached, with the contour's id, its points, the
// distance and the cause; the contour keeps its full weight.
TEST(FitSilence, AStretchTheSurfaceCannotReachIsNamedNotReached) {
  const double R = 20;
  std::vector<vspring::Contour> cs = great_circles(R, 4);
  vspring::Contour spike = arc(Eigen::Vector3d::Zero(), R, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0.6, 0.8), -0.5, 0.5, 101, 7);
  for (int i = 45; i <= 55; ++i) {
    const double bump = 12.0 * std::exp(-0.5 * std::pow((i - 50) / 2.0, 2));
    spike.points.row(i) *= (R + bump) / R;
  }
  cs.push_back(spike);
  vspring::FitOptions coarse;
  coarse.resolution = 4;
  coarse.levels = 0;
  const vspring::FitResult r = vspring::fit_contours(cs, coarse);
  ASSERT_FALSE(r.report.not_reached.empty()) << "the spike was not named";
  const vspring::NotReached& n = r.report.not_reached.front();
  EXPECT_EQ(n.contour, 7);
  EXPECT_EQ(n.index, 4);
  EXPECT_LE(n.first_point, 50);
  EXPECT_GE(n.last_point, 50);
  EXPECT_GT(n.distance_mm, 2.0);
  EXPECT_FALSE(n.cause.empty());
  EXPECT_EQ(n.suggested_levels, 1);
  EXPECT_TRUE(r.report.set_aside.empty());
  for (double w : r.report.point_weights[4]) EXPECT_EQ(w, 1.0);
  bool warned = false;
  for (const std::string& w : r.report.warnings) warned = warned || w.find("contour 7, points") != std::string::npos;
  EXPECT_TRUE(warned);
}

// A contour displaced 8 mm within its plane disagrees with the six that
// cross it: one set-aside entry per stretch, naming it (id 7), its points
// (those far off the sphere), the contours it disagrees with (ids of the
// great circles) and the largest gap.
TEST(FitSilence, TheSetAsideSummaryNamesTheStretchItsPointsAndTheContoursItDisagreesWith) {
  const double R = 20;
  std::vector<vspring::Contour> cs = great_circles(R, 6);
  const Eigen::Vector3d n(0.3, -0.4, 1.0), u = n.normalized().unitOrthogonal(), v = n.normalized().cross(u);
  vspring::Contour shifted = arc(8.0 * u, R, u, v, 0, 2 * M_PI * (1 - 1.0 / 200), 200, 7);
  shifted.closed = true;
  cs.push_back(shifted);
  const vspring::FitResult r = vspring::fit_contours(cs);
  ASSERT_FALSE(r.report.set_aside.empty());
  for (const vspring::SetAside& a : r.report.set_aside) {
    EXPECT_EQ(a.contour, 7);
    EXPECT_EQ(a.index, 6);
    EXPECT_GT(a.max_gap_mm, 2.0);
    EXPECT_FALSE(a.against.empty());
    for (int id : a.against) {
      EXPECT_GE(id, 1);
      EXPECT_LE(id, 6);
    }
    EXPECT_TRUE(std::is_sorted(a.against.begin(), a.against.end()));
  }
  // Every point that counts less than 1/2 is in a set-aside stretch (a
  // closed contour's may wrap past its end), and most of those far off the
  // sphere (> 4 mm) count less.
  const auto in_aside = [&](Eigen::Index p) {
    for (const vspring::SetAside& a : r.report.set_aside)
      if (a.first_point <= a.last_point ? p >= a.first_point && p <= a.last_point : p >= a.first_point || p <= a.last_point)
        return true;
    return false;
  };
  int far = 0, far_aside = 0;
  for (Eigen::Index p = 0; p < shifted.points.rows(); ++p) {
    if (r.report.point_weights[6][static_cast<size_t>(p)] < 0.5) EXPECT_TRUE(in_aside(p)) << "point " << p << " counts less, unnamed";
    if (std::abs(shifted.points.row(p).norm() - R) < 4.0) continue;
    ++far;
    far_aside += in_aside(p);
  }
  ASSERT_GT(far, 0);
  EXPECT_GE(far_aside, 2 * far / 3) << far_aside << " of " << far;
  for (size_t k = 0; k < 6; ++k) EXPECT_GT(r.report.contour_weights[k], 0.8) << k;
  EXPECT_TRUE(r.report.not_reached.empty());
  EXPECT_TRUE(r.report.converged);
}

// Clean contours on the largest real gland, scaled up to about 200 mL (MSD's
// largest kind): the fit converges, every contour keeps its full weight and
// no stretch is set aside or left unreached.
TEST(FitSilence, ACleanSessionOnALargeRealGlandConvergesWithEveryWeightOne) {
  namespace fs = std::filesystem;
  const fs::path path = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels" / "prostate_13.nii.gz";
  if (!fs::exists(path)) GTEST_SKIP() << "real data not found at " << path << " (../shared/data is absent): skipped";
  vspring::TriMesh truth = io::label_surface(path.string());
  const Eigen::RowVector3d c = truth.V.colwise().mean();
  const double volume = std::abs(vspring::mesh_stats(truth).volume_ml());
  const double scale = std::cbrt(200.0 / volume);
  truth.V = ((truth.V.rowwise() - c) * scale).rowwise() + c;
  for (unsigned seed : {1u, 2u}) {
    const vspring::FitResult r = vspring::fit_contours(fit_input(cut(truth, 20, seed)));
    EXPECT_TRUE(r.report.converged) << "seed " << seed << ": " << r.report.iterations << " iterations";
    for (size_t k = 0; k < r.report.contour_weights.size(); ++k)
      EXPECT_EQ(r.report.contour_weights[k], 1.0) << "seed " << seed << ", contour " << k + 1;
    EXPECT_TRUE(r.report.set_aside.empty()) << "seed " << seed;
    EXPECT_TRUE(r.report.not_reached.empty()) << "seed " << seed << ": " << r.report.not_reached.size() << " not reached";
    EXPECT_LT(r.report.uncertainty_estimated_mm, 0.15) << "seed " << seed;
    EXPECT_TRUE(check_mesh(vspring::triangulate(r.mesh)).ok());
  }
}
