// Tests of trusmesh::SurfaceDistance, sample_surface and the directed /
// symmetric statistics (CGAL AABB tree).
#include "core/geometry/surface_distance.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <tuple>

namespace {

using trusmesh::DistanceStats;
using trusmesh::SurfaceDistance;
using vspring::Points;
using vspring::TriMesh;

// Cube-sphere triangle mesh: 12 n^2 outward triangles on a sphere of radius r.
TriMesh sphere(int n, double r, const Eigen::RowVector3d& center = Eigen::RowVector3d::Zero()) {
  return trusmesh::testing::split02(trusmesh::testing::cube_sphere(n, r, center));
}

TriMesh one_triangle() {
  TriMesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 4, 0, 0, 0, 3, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

TEST(SurfaceDistanceTest, ClosestPointOnOneTriangle) {
  const SurfaceDistance d(one_triangle());
  // Above the interior: straight down.
  EXPECT_TRUE(d.closest_point({1, 1, 5}).isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  EXPECT_NEAR(d.distance({1, 1, 5}), 5, 1e-12);
  EXPECT_NEAR(d.distance({1, 1, -2}), 2, 1e-12);
  // Beyond the edge y = 0: onto the edge.
  EXPECT_TRUE(d.closest_point({2, -3, 4}).isApprox(Eigen::Vector3d(2, 0, 0), 1e-12));
  EXPECT_NEAR(d.distance({2, -3, 4}), 5, 1e-12);
  // Beyond the hypotenuse (3x + 4y = 12, outward normal (3,4)/5).
  const Eigen::Vector3d foot(2, 1.5, 0);
  const Eigen::Vector3d p = foot + 2.0 * Eigen::Vector3d(0.6, 0.8, 0);
  EXPECT_TRUE(d.closest_point(p).isApprox(foot, 1e-12));
  EXPECT_NEAR(d.distance(p), 2, 1e-12);
  // Beyond a corner: the corner.
  EXPECT_TRUE(d.closest_point({-1, -1, 0}).isApprox(Eigen::Vector3d(0, 0, 0), 1e-12));
  EXPECT_NEAR(d.distance({-1, -1, 0}), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(d.distance({7, 0, 4}), 5, 1e-12);
  // On the triangle.
  EXPECT_EQ(d.distance({1, 1, 0}), 0);

  Points pts(2, 3);
  pts << 1, 1, 5, 2, -3, 4;
  const std::vector<double> ds = d.distances(pts);
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_NEAR(ds[0], 5, 1e-12);
  EXPECT_NEAR(ds[1], 5, 1e-12);
}

TEST(SurfaceDistanceTest, MoveKeepsTheTree) {
  SurfaceDistance a(one_triangle());
  SurfaceDistance b(std::move(a));
  EXPECT_NEAR(b.distance({1, 1, 3}), 3, 1e-12);
  SurfaceDistance c(sphere(2, 1));
  c = std::move(b);
  EXPECT_NEAR(c.distance({1, 1, 3}), 3, 1e-12);
}

TEST(SurfaceDistanceTest, SamplingCountAndDeterminism) {
  const TriMesh m = one_triangle();  // area 6
  const Points a = trusmesh::sample_surface(m, 10.0, 3);
  EXPECT_EQ(a.rows(), 60);
  const Points b = trusmesh::sample_surface(m, 10.0, 3);
  EXPECT_EQ(a, b);
  const Points c = trusmesh::sample_surface(m, 10.0, 4);
  EXPECT_NE(a, c);
  EXPECT_EQ(trusmesh::sample_surface(m, 1e-6).rows(), 1);  // at least one point
  // Every sample lies in the triangle.
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    EXPECT_EQ(a(i, 2), 0);
    EXPECT_GE(a(i, 0), -1e-12);
    EXPECT_GE(a(i, 1), -1e-12);
    EXPECT_LE(3 * a(i, 0) + 4 * a(i, 1), 12 + 1e-9);
  }
}

TEST(SurfaceDistanceTest, SamplingIsAreaWeighted) {
  // Two triangles with areas 1 : 3, far apart.
  TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 2, 0,  // area 1
      10, 0, 0, 13, 0, 0, 10, 2, 0;  // area 3
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const Points s = trusmesh::sample_surface(m, 5000.0, 11);  // 20,000 points
  ASSERT_EQ(s.rows(), 20000);
  const double first = (s.col(0).array() < 5).cast<double>().mean();
  EXPECT_NEAR(first, 0.25, 0.015);
  // Uniform within a triangle: the mean is the centroid.
  double cx = 0, cy = 0;
  long n = 0;
  for (Eigen::Index i = 0; i < s.rows(); ++i)
    if (s(i, 0) < 5) {
      cx += s(i, 0);
      cy += s(i, 1);
      ++n;
    }
  EXPECT_NEAR(cx / n, 1.0 / 3, 0.02);
  EXPECT_NEAR(cy / n, 2.0 / 3, 0.03);
}

TEST(SurfaceDistanceTest, SphereToItselfIsZero) {
  const TriMesh m = sphere(16, 10.0, Eigen::RowVector3d(30, -20, 100));
  const SurfaceDistance d(m);
  const Points s = trusmesh::sample_surface(m, 2.0);
  for (double x : d.distances(s)) EXPECT_LT(x, 1e-9);
  const DistanceStats st = trusmesh::symmetric_distance(m, m, 2.0);
  EXPECT_LT(st.max, 1e-9);
  EXPECT_LT(st.mean, 1e-10);
}

TEST(SurfaceDistanceTest, ConcentricSpheresAreOneApart) {
  const TriMesh a = sphere(48, 10.0), b = sphere(48, 11.0);
  const DistanceStats ab = trusmesh::directed_distance(a, b, 4.0);
  const DistanceStats ba = trusmesh::directed_distance(b, a, 4.0);
  const auto t0 = std::chrono::steady_clock::now();
  const DistanceStats s = trusmesh::symmetric_distance(a, b, 4.0);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ stats    ] r10 vs r11 (2 x %ld triangles): mean %.4f rms %.4f p50 %.4f p95 %.4f max %.4f "
              "(%ld samples, %.0f ms)\n",
              static_cast<long>(a.F.rows()), s.mean, s.rms, s.p50, s.p95, s.max, s.samples, ms);
  for (const DistanceStats& x : {ab, ba, s}) {
    EXPECT_NEAR(x.mean, 1.0, 0.02);
    EXPECT_NEAR(x.rms, 1.0, 0.02);
    EXPECT_NEAR(x.p50, 1.0, 0.02);
    EXPECT_NEAR(x.max, 1.0, 0.02);  // Hausdorff
    EXPECT_LE(x.p25, x.p50);
    EXPECT_LE(x.p50, x.p75);
    EXPECT_LE(x.p75, x.p95);
    EXPECT_LE(x.p95, x.max);
  }
  // Sample counts: round(area * density), the symmetric one pools both.
  EXPECT_NEAR(static_cast<double>(ab.samples), 4 * M_PI * 100 * 4.0, 4 * M_PI * 100 * 4.0 * 0.01);
  EXPECT_EQ(s.samples, ab.samples + ba.samples);
}

TEST(SurfaceDistanceTest, ShiftedSphereGivesTheOffsetAsHausdorff) {
  // Sphere moved by 2 mm along x: max distance 2, mean about 1.
  const TriMesh a = sphere(32, 10.0), b = sphere(32, 10.0, Eigen::RowVector3d(2, 0, 0));
  const DistanceStats s = trusmesh::symmetric_distance(a, b, 2.0);
  std::printf("[ stats    ] shifted 2 mm: mean %.4f max %.4f\n", s.mean, s.max);
  EXPECT_NEAR(s.max, 2.0, 0.05);
  EXPECT_NEAR(s.mean, 1.0, 0.05);  // |2 cos(theta)| averaged over the sphere, for small offsets
}

TEST(SurfaceDistanceTest, BadInputThrows) {
  EXPECT_THROW(SurfaceDistance(TriMesh{}), std::invalid_argument);
  EXPECT_THROW(trusmesh::sample_surface(TriMesh{}, 1.0), std::invalid_argument);
  EXPECT_THROW(trusmesh::sample_surface(one_triangle(), 0.0), std::invalid_argument);
  EXPECT_THROW(trusmesh::sample_surface(one_triangle(), -1.0), std::invalid_argument);
  EXPECT_THROW(trusmesh::sample_surface(one_triangle(), NAN), std::invalid_argument);
  TriMesh bad = one_triangle();
  bad.F(0, 2) = 3;
  EXPECT_THROW(SurfaceDistance{bad}, std::invalid_argument);
}

}  // namespace
