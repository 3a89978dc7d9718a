// The quad-sphere template (seed Sec. 2.2.1) and Catmull–Clark refinement.
#include "vspring/subdivision.h"
#include "vspring/template.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

using namespace vspring;

TEST(QuadSphere, SeedTemplateCounts) {
  const QuadMesh m = quad_sphere(8);
  EXPECT_EQ(m.F.rows(), 384);
  EXPECT_EQ(m.V.rows(), 386);
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.euler, 2);
  EXPECT_TRUE(s.watertight());
}

TEST(QuadSphere, CountsForAnyResolution) {
  for (int n : {1, 2, 3, 5, 16}) {
    const QuadMesh m = quad_sphere(n);
    EXPECT_EQ(m.F.rows(), 6 * n * n) << n;
    EXPECT_EQ(m.V.rows(), 6 * n * n + 2) << n;
    EXPECT_TRUE(mesh_stats(m).watertight()) << n;
  }
  EXPECT_THROW(quad_sphere(0), std::invalid_argument);
}

TEST(QuadSphere, VerticesOnUnitSphereAndEvenlySpread) {
  const QuadMesh m = quad_sphere(8);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) EXPECT_NEAR(m.V.row(v).norm(), 1.0, 1e-12);
  // Equal-angle map: edge lengths vary far less than on a normalised cube
  // (whose edges near the corners are ~2x shorter than at face centres).
  double lo = 1e9, hi = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 4; ++c) {
      const double len = (m.V.row(m.F(f, c)) - m.V.row(m.F(f, (c + 1) % 4))).norm();
      lo = std::min(lo, len);
      hi = std::max(hi, len);
    }
  EXPECT_LT(hi / lo, 1.45);
  // The unit sphere's area and volume are approached from below.
  const MeshStats s = mesh_stats(m);
  EXPECT_NEAR(s.area_mm2, 4 * M_PI, 0.05 * 4 * M_PI);
  EXPECT_LT(s.signed_volume_mm3, 4.0 / 3.0 * M_PI);
  EXPECT_GT(s.signed_volume_mm3, 0.95 * 4.0 / 3.0 * M_PI);
}

TEST(InitialFrame, RecoversAnEllipsoidsAxes) {
  QuadMesh m = quad_sphere(12);
  EllipsoidFrame truth;
  truth.center = Eigen::Vector3d(10, -5, 40);
  truth.axes = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  truth.radii = Eigen::Vector3d(22, 17, 14);
  const QuadMesh e = place_on_frame(m, truth);
  const EllipsoidFrame f = initial_frame(e.V);
  EXPECT_NEAR((f.center - truth.center).norm(), 0, 1e-6);
  EXPECT_NEAR(f.radii(0), 22, 0.3);
  EXPECT_NEAR(f.radii(1), 17, 0.3);
  EXPECT_NEAR(f.radii(2), 14, 0.3);
  EXPECT_NEAR(std::abs(f.axes.col(0).dot(truth.axes.col(0))), 1.0, 1e-6);
  EXPECT_NEAR(f.axes.determinant(), 1.0, 1e-12);
}

TEST(CatmullClark, RefinesTheTemplateLevelByLevel) {
  QuadMesh m = quad_sphere(8);
  const int expected[] = {1536, 6144};
  for (int level = 0; level < 2; ++level) {
    m = catmull_clark(m);
    EXPECT_EQ(m.F.rows(), expected[level]);
    const MeshStats s = mesh_stats(m);
    EXPECT_TRUE(s.watertight());
    EXPECT_EQ(s.euler, 2);
  }
}

TEST(CatmullClark, CubeConvergesTowardsItsLimitAndKeepsOrientation) {
  // Catmull–Clark of a cube shrinks it towards a rounded limit surface
  // strictly inside the cube: every vertex stays in [-1, 1]^3.
  QuadMesh cube = quad_sphere(1);
  for (Eigen::Index v = 0; v < cube.V.rows(); ++v) cube.V.row(v) = cube.V.row(v).array().sign();  // corners +-1
  const double v0 = mesh_stats(cube).signed_volume_mm3;
  EXPECT_NEAR(v0, 8.0, 1e-12);
  QuadMesh m = catmull_clark(catmull_clark(cube));
  const MeshStats s = mesh_stats(m);
  EXPECT_TRUE(s.watertight());
  EXPECT_LT(s.signed_volume_mm3, v0);
  EXPECT_GT(s.signed_volume_mm3, 0.3 * v0);
  EXPECT_LE(m.V.cwiseAbs().maxCoeff(), 1.0);
}

TEST(CatmullClark, RejectsAnOpenMesh) {
  QuadMesh m = quad_sphere(2);
  m.F.conservativeResize(m.F.rows() - 1, 4);
  EXPECT_THROW(catmull_clark(m), std::invalid_argument);
}
