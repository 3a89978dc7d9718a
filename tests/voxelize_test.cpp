// core/geometry/voxelize: the region a closed mesh encloses, on a voxel grid. A
// voxelised sphere holds 4/3 pi r^3 within 1.5 % (on an axis-aligned grid and
// on a rotated, anisotropic one), the orientation of the faces does not
// matter, Dice has its analytic values, and bounding_grid covers its meshes
// with two voxels to spare.
#include "core/geometry/voxelize.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

using namespace trusmesh;
using trusmesh::testing::cube_sphere;

namespace {
vspring::TriMesh sphere(double r, const Eigen::RowVector3d& c = Eigen::RowVector3d::Zero()) {
  return vspring::triangulate(cube_sphere(40, r, c));
}
long inside(const std::vector<std::uint8_t>& labels) { return static_cast<long>(std::count(labels.begin(), labels.end(), 1)); }
double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }
}  // namespace

TEST(Voxelize, ASphereHoldsItsVolumeOnAnAxisAlignedGrid) {
  const double r = 10;
  const vspring::TriMesh s = sphere(r, Eigen::RowVector3d(3, -2, 5));
  const VoxelGrid g = bounding_grid({&s}, 0.4);
  const std::vector<std::uint8_t> labels = voxelize(s, g);
  ASSERT_EQ(static_cast<long>(labels.size()), g.count());
  EXPECT_NEAR(inside(labels) * g.spacing.prod(), ball(r), 0.015 * ball(r));
  // Every labelled voxel centre is inside the sphere (to within a voxel), every unlabelled one outside.
  const Eigen::Vector3d c(3, -2, 5);
  for (int k = 0; k < g.size[2]; k += 3)
    for (int j = 0; j < g.size[1]; j += 3)
      for (int i = 0; i < g.size[0]; i += 3) {
        const double d = (g.world(i, j, k) - c).norm();
        const bool in = labels[static_cast<size_t>(g.index(i, j, k))] == 1;
        if (d < r - 0.4) {
          EXPECT_TRUE(in) << i << " " << j << " " << k;
        }
        if (d > r + 0.1) {
          EXPECT_FALSE(in) << i << " " << j << " " << k;
        }
      }
}

TEST(Voxelize, ARotatedAnisotropicGridGivesTheSameVolume) {
  const double r = 9;
  const Eigen::Vector3d c(-4, 7, 12);
  const vspring::TriMesh s = sphere(r, c.transpose());
  VoxelGrid g;
  g.direction = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  g.spacing = Eigen::Vector3d(0.35, 0.5, 0.6);
  g.size = {70, 50, 42};
  // Centre the grid on the sphere.
  g.origin = c - g.direction * g.spacing.cwiseProduct(Eigen::Vector3d(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1) / 2.0);
  EXPECT_NEAR(inside(voxelize(s, g)) * g.spacing.prod(), ball(r), 0.015 * ball(r));
}

TEST(Voxelize, TheOrientationOfTheFacesDoesNotMatter) {
  const vspring::TriMesh s = sphere(6);
  vspring::TriMesh reversed = s;
  reversed.F.col(1).swap(reversed.F.col(2));
  const VoxelGrid g = bounding_grid({&s}, 0.5);
  EXPECT_EQ(voxelize(s, g), voxelize(reversed, g));
}

TEST(Voxelize, NoFacesOrNoVoxelsGiveNothingInside) {
  const vspring::TriMesh s = sphere(5);
  const VoxelGrid g = bounding_grid({&s}, 1.0);
  EXPECT_EQ(inside(voxelize(vspring::TriMesh{}, g)), 0);
  EXPECT_TRUE(voxelize(s, VoxelGrid{}).empty());
}

TEST(Voxelize, DiceHasItsAnalyticValues) {
  const double r = 10, d = 5;
  const vspring::TriMesh a = sphere(r), b = sphere(r, Eigen::RowVector3d(0, d, 0));
  EXPECT_NEAR(dice(a, a, 0.5), 1.0, 1e-12);
  // Two spheres d apart overlap in a lens of volume pi (4r + d)(2r - d)^2 / 12.
  const double lens = M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
  EXPECT_NEAR(dice(a, b, 0.4), lens / ball(r), 0.015);
  // Disjoint spheres do not overlap.
  EXPECT_EQ(dice(a, sphere(r, Eigen::RowVector3d(25, 0, 0)), 0.5), 0.0);
}

TEST(Voxelize, TheBoundingGridCoversEveryMeshWithTwoVoxelsToSpare) {
  const vspring::TriMesh a = sphere(4, Eigen::RowVector3d(-10, 0, 0)), b = sphere(3, Eigen::RowVector3d(12, 5, -2));
  const double h = 0.7;
  const VoxelGrid g = bounding_grid({&a, &b}, h);
  EXPECT_TRUE(g.direction.isIdentity());
  EXPECT_EQ(g.spacing, Eigen::Vector3d::Constant(h));
  const Eigen::Vector3d lo = g.world(0, 0, 0), hi = g.world(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1);
  for (const vspring::TriMesh* m : {&a, &b}) {
    EXPECT_TRUE(((m->V.colwise().minCoeff().transpose() - lo).array() >= 2 * h - 1e-9).all());
    EXPECT_TRUE(((hi - m->V.colwise().maxCoeff().transpose()).array() >= 2 * h - 1e-9).all());
  }
  EXPECT_THROW(bounding_grid({&a}, 0.0), std::invalid_argument);
  const vspring::TriMesh empty;
  EXPECT_THROW(bounding_grid({&empty}, 1.0), std::invalid_argument);
}
