// Tests of vspring::mesh_stats: topology counts and measures on meshes built
// in code (a cube of known side, and broken variants of it).
#include "vspring/mesh.h"
#include "vspring/validate.h"
#include "test_meshes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace {

using vspring::mesh_stats;
using vspring::MeshStats;
using vspring::QuadMesh;
using vspring::TriMesh;

// Axis-aligned cube [0, side]^3 + offset; vertex index = x + 2y + 4z;
// outward, counter-clockwise quads.
QuadMesh cube(double side, const Eigen::RowVector3d& offset = Eigen::RowVector3d::Zero()) {
  QuadMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) = Eigen::RowVector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1) * side + offset;
  m.F.resize(6, 4);
  m.F << 0, 2, 3, 1,  // z = 0, normal -z
      4, 5, 7, 6,     // z = 1, +z
      0, 1, 5, 4,     // y = 0, -y
      2, 6, 7, 3,     // y = 1, +y
      0, 4, 6, 2,     // x = 0, -x
      1, 3, 7, 5;     // x = 1, +x
  return m;
}

TriMesh split(const QuadMesh& q) { return trusmesh::testing::split02(q); }

// Every face normal checked against the centre: the cube fixture itself is right.
TEST(ValidateTest, CubeFixtureIsOutward) {
  const QuadMesh m = cube(1);
  const Eigen::Vector3d c(0.5, 0.5, 0.5);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), d = m.V.row(m.F(f, 2));
    EXPECT_GT((b - a).cross(d - a).dot(a - c), 0) << "face " << f;
  }
}

TEST(ValidateTest, QuadCube) {
  const double side = 3.5;
  const MeshStats s = mesh_stats(cube(side));
  EXPECT_EQ(s.vertices, 8);
  EXPECT_EQ(s.faces, 6);
  EXPECT_EQ(s.edges, 12);
  EXPECT_EQ(s.euler, 2);
  EXPECT_EQ(s.boundary_edges, 0);
  EXPECT_EQ(s.nonmanifold_edges, 0);
  EXPECT_EQ(s.misoriented_edges, 0);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_TRUE(s.consistently_oriented);
  EXPECT_TRUE(s.outward);
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, side * side * side, 1e-12);
  EXPECT_NEAR(s.area_mm2, 6 * side * side, 1e-12);
  EXPECT_NEAR(s.volume_ml(), side * side * side / 1000.0, 1e-15);
}

TEST(ValidateTest, TriangulatedCube) {
  const MeshStats s = mesh_stats(split(cube(2)));
  EXPECT_EQ(s.vertices, 8);
  EXPECT_EQ(s.faces, 12);
  EXPECT_EQ(s.edges, 18);
  EXPECT_EQ(s.euler, 2);
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, 8, 1e-12);
  EXPECT_NEAR(s.area_mm2, 24, 1e-12);
}

TEST(ValidateTest, VolumeDoesNotDependOnPosition) {
  // Far from the world origin, as scanner coordinates are.
  const MeshStats s = mesh_stats(cube(10, Eigen::RowVector3d(1e4, -2e4, 5e3)));
  EXPECT_TRUE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, 1000, 1e-6);
  EXPECT_NEAR(s.area_mm2, 600, 1e-6);
}

TEST(ValidateTest, RemovedFaceLeavesFourBoundaryEdges) {
  QuadMesh m = cube(1);
  m.F.conservativeResize(5, 4);  // drop the +x face
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.faces, 5);
  EXPECT_EQ(s.edges, 12);
  EXPECT_EQ(s.boundary_edges, 4);
  EXPECT_EQ(s.euler, 1);
  EXPECT_FALSE(s.closed_manifold);
  EXPECT_TRUE(s.consistently_oriented);
  EXPECT_FALSE(s.watertight());
  EXPECT_NEAR(s.area_mm2, 5, 1e-12);

  const MeshStats t = mesh_stats(split(m));
  EXPECT_EQ(t.boundary_edges, 4);
  EXPECT_FALSE(t.watertight());
}

TEST(ValidateTest, FlippedFaceIsMisoriented) {
  QuadMesh m = cube(1);
  m.F.row(3) = m.F.row(3).reverse().eval();
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.misoriented_edges, 4);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_FALSE(s.consistently_oriented);
  EXPECT_FALSE(s.watertight());
  EXPECT_EQ(s.euler, 2);

  // The same on triangles: one flipped triangle has three misoriented edges.
  TriMesh t = split(cube(1));
  std::swap(t.F(5, 1), t.F(5, 2));
  EXPECT_EQ(mesh_stats(t).misoriented_edges, 3);
  EXPECT_FALSE(mesh_stats(t).consistently_oriented);
}

TEST(ValidateTest, InvertedCubeIsNotOutward) {
  QuadMesh m = cube(2);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) m.F.row(f) = m.F.row(f).reverse().eval();
  const MeshStats s = mesh_stats(m);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_TRUE(s.consistently_oriented);
  EXPECT_FALSE(s.outward);
  EXPECT_FALSE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, -8, 1e-12);
  EXPECT_NEAR(s.area_mm2, 24, 1e-12);
}

TEST(ValidateTest, NonManifoldEdge) {
  // A third face on the edge 0-1 (a fin sticking out of the cube).
  QuadMesh m = cube(1);
  m.V.conservativeResize(10, 3);
  m.V.row(8) << 1, -1, 0;
  m.V.row(9) << 0, -1, 0;
  m.F.conservativeResize(7, 4);
  m.F.row(6) << 0, 1, 8, 9;
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.nonmanifold_edges, 1);
  EXPECT_EQ(s.boundary_edges, 3);
  EXPECT_FALSE(s.closed_manifold);
  EXPECT_FALSE(s.watertight());
}

TEST(ValidateTest, UnreferencedVerticesAreNotCounted) {
  QuadMesh m = cube(1);
  m.V.conservativeResize(11, 3);
  m.V.bottomRows(3).setConstant(7.0);
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.vertices, 8);
  EXPECT_EQ(s.euler, 2);
  EXPECT_TRUE(s.watertight());
}

TEST(ValidateTest, TwoCubesHaveEulerFour) {
  QuadMesh a = cube(1), b = cube(1, Eigen::RowVector3d(5, 0, 0));
  QuadMesh m;
  m.V.resize(16, 3);
  m.V << a.V, b.V;
  m.F.resize(12, 4);
  m.F << a.F, (b.F.array() + 8).matrix();
  const MeshStats s = mesh_stats(m);
  EXPECT_EQ(s.euler, 4);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_FALSE(s.watertight());
  EXPECT_NEAR(s.signed_volume_mm3, 2, 1e-12);
}

TEST(ValidateTest, QuadMeasuresUseTheShorterDiagonal) {
  // A perturbed cube has skew quads: the two splits give different areas.
  QuadMesh m = cube(10);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-2.0, 2.0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int c = 0; c < 3; ++c) m.V(i, c) += jitter(rng);
  double area = 0, volume6 = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const int q[4] = {m.F(f, 0), m.F(f, 1), m.F(f, 2), m.F(f, 3)};
    const bool d02 = (m.V.row(q[0]) - m.V.row(q[2])).norm() <= (m.V.row(q[1]) - m.V.row(q[3])).norm();
    const int tris[2][3] = {{q[0], q[1], d02 ? q[2] : q[3]}, {d02 ? q[0] : q[1], q[2], q[3]}};
    for (const auto& t : tris) {
      const Eigen::Vector3d a = m.V.row(t[0]), b = m.V.row(t[1]), c = m.V.row(t[2]);
      area += 0.5 * (b - a).cross(c - a).norm();
      volume6 += a.dot(b.cross(c));
    }
  }
  const MeshStats s = mesh_stats(m);
  EXPECT_NEAR(s.area_mm2, area, 1e-9);
  EXPECT_NEAR(s.signed_volume_mm3, volume6 / 6, 1e-9);
  // The library's triangulation follows the same rule.
  const MeshStats t = mesh_stats(vspring::triangulate(m));
  EXPECT_NEAR(t.area_mm2, area, 1e-9);
  EXPECT_NEAR(t.signed_volume_mm3, volume6 / 6, 1e-9);
}

TEST(ValidateTest, EmptyMesh) {
  const MeshStats s = mesh_stats(TriMesh{});
  EXPECT_EQ(s.vertices, 0);
  EXPECT_EQ(s.faces, 0);
  EXPECT_FALSE(s.closed_manifold);
  EXPECT_FALSE(s.watertight());
  EXPECT_EQ(s.signed_volume_mm3, 0);
}

TEST(ValidateTest, BadIndexThrows) {
  QuadMesh m = cube(1);
  m.F(2, 1) = 8;
  EXPECT_THROW(mesh_stats(m), std::invalid_argument);
  TriMesh t = split(cube(1));
  t.F(0, 0) = -1;
  EXPECT_THROW(mesh_stats(t), std::invalid_argument);
}

}  // namespace
