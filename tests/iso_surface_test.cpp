// io/iso_surface: level sets of fields on voxel grids as triangle meshes. A
// ball label on a rotated, anisotropic grid gives a watertight surface of
// Euler characteristic 2, outward, at the ball's place in world mm, with the
// ball's volume; only the largest component is kept; bad input is refused;
// and the RBF baseline through circles of a sphere is a closed surface near it.
#include "io/iso_surface.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

using namespace trusmesh;

namespace {

VoxelGrid tilted_grid(const Eigen::Vector3d& centre, const std::array<int, 3>& size) {
  VoxelGrid g;
  g.direction = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, -2).normalized()).toRotationMatrix();
  g.spacing = Eigen::Vector3d(0.4, 0.5, 0.45);
  g.size = size;
  g.origin = centre - g.direction * g.spacing.cwiseProduct(Eigen::Vector3d(size[0] - 1, size[1] - 1, size[2] - 1) / 2.0);
  return g;
}

/// 1 inside the balls (world centre, radius), 0 outside.
std::vector<float> ball_labels(const VoxelGrid& g, const std::vector<std::pair<Eigen::Vector3d, double>>& balls) {
  std::vector<float> v(static_cast<size_t>(g.count()), 0.0f);
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i)
        for (const auto& [c, r] : balls)
          if ((g.world(i, j, k) - c).norm() <= r) v[static_cast<size_t>(g.index(i, j, k))] = 1.0f;
  return v;
}

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

}  // namespace

TEST(IsoSurface, ABallLabelIsWatertightWithEulerCharacteristicTwoWhereTheBallIs) {
  const Eigen::Vector3d c(-12, 30, 7);
  const double r = 8;
  const VoxelGrid g = tilted_grid(c, {50, 40, 44});
  const vspring::TriMesh m = io::iso_surface(g, ball_labels(g, {{c, r}}), 0.5);
  const vspring::MeshStats s = vspring::mesh_stats(m);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_TRUE(s.consistently_oriented);
  EXPECT_TRUE(s.outward);
  EXPECT_EQ(s.euler, 2);
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, ball(r), 0.04 * ball(r));
  // World mm: every vertex lies on the ball's surface to within a voxel.
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) EXPECT_NEAR((m.V.row(i).transpose() - c).norm(), r, 0.5) << i;
}

TEST(IsoSurface, ASignedDistanceFieldGivesTheSphereAtLevelZero) {
  const Eigen::Vector3d c(0, 0, 0);
  const double r = 6;
  const VoxelGrid g = tilted_grid(c, {40, 34, 36});
  std::vector<float> d(static_cast<size_t>(g.count()));
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) d[static_cast<size_t>(g.index(i, j, k))] = static_cast<float>((g.world(i, j, k) - c).norm() - r);
  const vspring::TriMesh m = io::iso_surface(g, d, 0.0);
  EXPECT_TRUE(vspring::mesh_stats(m).watertight());
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) EXPECT_NEAR(m.V.row(i).norm(), r, 0.05) << i;  // linear interpolation of a smooth field
  EXPECT_NEAR(vspring::mesh_stats(m).signed_volume_mm3, ball(r), 0.02 * ball(r));
}

TEST(IsoSurface, KeepsTheLargestComponentOnly) {
  const Eigen::Vector3d c(10, 0, -5);
  const VoxelGrid g = tilted_grid(c, {60, 40, 40});
  const Eigen::Vector3d along = g.direction.col(0);
  const vspring::TriMesh m = io::iso_surface(g, ball_labels(g, {{c - 5 * along, 5.0}, {c + 7 * along, 2.5}}), 0.5);
  const vspring::MeshStats s = vspring::mesh_stats(m);
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, ball(5.0), 0.05 * ball(5.0));
}

TEST(IsoSurface, RefusesAMismatchedGridAndALevelWithoutASurface) {
  const VoxelGrid g = tilted_grid({0, 0, 0}, {10, 10, 10});
  EXPECT_THROW(io::iso_surface(g, std::vector<float>(999, 0.0f), 0.5), std::invalid_argument);
  EXPECT_THROW(io::iso_surface(g, std::vector<float>(1000, 0.0f), 0.5), std::invalid_argument);
  VoxelGrid flat = g;
  flat.size = {10, 10, 1};
  EXPECT_THROW(io::iso_surface(flat, std::vector<float>(100, 1.0f), 0.5), std::invalid_argument);
}

TEST(IsoSurface, TheRbfBaselineThroughCirclesOfASphereIsAClosedSurfaceNearIt) {
  const Eigen::Vector3d c(4, -6, 15);
  const double r = 10;
  std::vector<Contour> contours;
  int id = 1;
  for (const auto& [normal, offset] : std::vector<std::pair<Eigen::Vector3d, double>>{
           {{0, 0, 1}, 0.0}, {{0, 0, 1}, 5.0}, {{1, 0, 0}, 0.0}, {{0, 1, 0}, -3.0}, {{1, 1, 0}, 2.0}}) {
    const Eigen::Vector3d n = normal.normalized(), u = n.unitOrthogonal(), v = n.cross(u), o = c + offset * n;
    const double rr = std::sqrt(r * r - offset * offset);
    Contour k;
    k.id = id++;
    k.closed = true;
    for (int i = 0; i < 40; ++i) {
      const double t = 2 * M_PI * i / 40;
      k.points.push_back(o + rr * (std::cos(t) * u + std::sin(t) * v));
    }
    k.plane = Plane{o, n};
    contours.push_back(k);
  }
  RbfOptions o;
  o.grid_mm = 0.8;
  const vspring::TriMesh m = io::rbf_surface(contours, o);
  const vspring::MeshStats s = vspring::mesh_stats(m);
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, ball(r), 0.1 * ball(r));
  contours[2].closed = false;
  EXPECT_THROW(io::rbf_surface(contours, o), std::invalid_argument);
}
