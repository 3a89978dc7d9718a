// core/study/rbf_surface: the RBF baseline's interpolant through closed contours
// (parallel circles cut from a sphere, built in code). It passes through its
// constraint points (0 on the contours, -d / +d at the offsets along the
// in-plane normal), is negative inside and positive outside, refuses what it
// cannot fit with the reason, and its sampled grid is closed (border > 0).
#include "core/study/rbf_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace trusmesh;

namespace {

const Eigen::Vector3d kCentre(5, -3, 20);
constexpr double kRadius = 12;

/// The circle where the plane through kCentre + offset * normal cuts the
/// sphere (kCentre, kRadius): `n` points, closed, with its plane.
Contour circle(const Eigen::Vector3d& normal, double offset, int n = 48, int id = 1) {
  const Eigen::Vector3d nn = normal.normalized(), u = nn.unitOrthogonal(), v = nn.cross(u);
  const Eigen::Vector3d c = kCentre + offset * nn;
  const double r = std::sqrt(kRadius * kRadius - offset * offset);
  Contour out;
  out.id = id;
  out.closed = true;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    out.points.push_back(c + r * (std::cos(t) * u + std::sin(t) * v));
  }
  out.plane = Plane{c, nn};
  return out;
}

/// Three parallel circles (they do not cross, so no point is thinned away).
std::vector<Contour> three_circles() {
  return {circle({0, 0, 1}, -6, 48, 1), circle({0, 0, 1}, 0, 48, 2), circle({0, 0, 1}, 6, 48, 3)};
}

std::string refusal(const std::vector<Contour>& contours, const RbfOptions& o = {}) {
  try {
    fit_rbf(contours, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "fitted";
}

}  // namespace

TEST(RbfSurface, PassesThroughItsConstraintPoints) {
  const std::vector<Contour> contours = three_circles();
  RbfOptions o;
  o.offset_mm = 1.5;
  for (RbfKernel k : {RbfKernel::Biharmonic, RbfKernel::Triharmonic, RbfKernel::ThinPlate}) {
    o.kernel = k;
    const RbfField f = fit_rbf(contours, o);
    ASSERT_EQ(f.contour_points(), 3 * 48) << rbf_kernel_name(k);  // 1.5 mm apart at least: none thinned
    EXPECT_EQ(f.centres(), 3 * f.contour_points());
    EXPECT_EQ(f.kernel(), k);
    for (const Contour& c : contours) {
      const Eigen::Vector3d centre = c.plane->origin;
      for (const Eigen::Vector3d& p : c.points) {
        const Eigen::Vector3d out = (p - centre).normalized();  // a circle's in-plane normal is radial
        EXPECT_NEAR(f(p), 0.0, 2e-3) << rbf_kernel_name(k);
        EXPECT_NEAR(f(p + o.offset_mm * out), o.offset_mm, 2e-3) << rbf_kernel_name(k);
        EXPECT_NEAR(f(p - o.offset_mm * out), -o.offset_mm, 2e-3) << rbf_kernel_name(k);
      }
    }
  }
}

TEST(RbfSurface, IsNegativeInsideAndPositiveOutside) {
  const RbfField f = fit_rbf(three_circles());
  EXPECT_LT(f(kCentre), 0);
  EXPECT_GT(f(kCentre + Eigen::Vector3d(0, 0, 2 * kRadius)), 0);
  EXPECT_GT(f(kCentre + Eigen::Vector3d(-2 * kRadius, kRadius, 0)), 0);
  // The contour box holds every input point.
  for (const Contour& c : three_circles())
    for (const Eigen::Vector3d& p : c.points) EXPECT_TRUE(f.contour_box().exteriorDistance(p) < 1e-12);
}

TEST(RbfSurface, ThinsContourPointsToTheCentreBudget) {
  RbfOptions o;
  o.max_centres = 150;  // 50 contour points of the 3 x 200
  const RbfField f = fit_rbf({circle({0, 0, 1}, 0, 200), circle({1, 0, 0}, 3, 200), circle({0, 1, 1}, -2, 200)}, o);
  EXPECT_LE(f.contour_points(), 50);
  EXPECT_GE(f.separation_mm(), o.min_separation_mm);
  EXPECT_LE(f.centres(), o.max_centres);
}

TEST(RbfSurface, RefusesWhatItCannotFitWithTheReason) {
  std::vector<Contour> open = three_circles();
  open[1].closed = false;
  EXPECT_NE(refusal(open).find("contour 2 (id 2) is open"), std::string::npos) << refusal(open);
  EXPECT_NE(refusal({circle({0, 0, 1}, 0)}).find("at least 2 contours"), std::string::npos);
  std::vector<Contour> two_points = three_circles();
  two_points[0].points.resize(2);
  EXPECT_NE(refusal(two_points).find("fewer than 3 points"), std::string::npos);
  RbfOptions bad;
  bad.offset_mm = 0;
  EXPECT_NE(refusal(three_circles(), bad).find("offset_mm"), std::string::npos);
}

TEST(RbfSurface, TheSampledGridIsClosedAndCoversTheContours) {
  RbfOptions o;
  o.grid_mm = 1.5;
  const RbfField f = fit_rbf(three_circles(), o);
  const SampledField s = sample_rbf_on_grid(f, o);
  ASSERT_EQ(static_cast<long>(s.values.size()), s.grid.count());
  EXPECT_EQ(s.grid.spacing, Eigen::Vector3d::Constant(1.5));
  EXPECT_GT(s.evaluated, 0);
  EXPECT_LT(s.evaluated, s.grid.count());  // the coarse pass spares most points
  const auto& n = s.grid.size;
  long border = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        if (i == 0 || j == 0 || k == 0 || i == n[0] - 1 || j == n[1] - 1 || k == n[2] - 1) {
          EXPECT_GT(s.values[static_cast<size_t>(s.grid.index(i, j, k))], 0.0f);
          ++border;
        }
  EXPECT_GT(border, 0);
  // The grid's box holds the contour box.
  const Eigen::Vector3d lo = s.grid.world(0, 0, 0), hi = s.grid.world(n[0] - 1, n[1] - 1, n[2] - 1);
  EXPECT_TRUE((lo.array() <= f.contour_box().min().array()).all());
  EXPECT_TRUE((hi.array() >= f.contour_box().max().array()).all());
  // The value at the grid point nearest the sphere's centre is inside.
  const Eigen::Vector3d ijk = (kCentre - s.grid.origin).cwiseQuotient(s.grid.spacing);
  EXPECT_LT(s.values[static_cast<size_t>(s.grid.index(static_cast<int>(std::lround(ijk.x())), static_cast<int>(std::lround(ijk.y())),
                                                      static_cast<int>(std::lround(ijk.z()))))],
            0.0f);
}
