// Tests of trusmesh::count_self_intersections / check_mesh (CGAL exact
// predicates) on spheres, overlapping boxes and folded surfaces.
#include "core/geometry/mesh_check.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <tuple>

namespace {

using trusmesh::check_mesh;
using trusmesh::count_self_intersections;
using vspring::QuadMesh;
using vspring::TriMesh;

using trusmesh::testing::cube_sphere;
TriMesh split(const QuadMesh& q) { return trusmesh::testing::split02(q); }

// Closed box [lo, hi] as 12 outward triangles.
TriMesh box(const Eigen::RowVector3d& lo, const Eigen::RowVector3d& hi) {
  QuadMesh q;
  q.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    q.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  q.F.resize(6, 4);
  q.F << 0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5;
  return split(q);
}

TriMesh join(const TriMesh& a, const TriMesh& b) {
  TriMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

TEST(MeshCheckTest, SphereHasNoSelfIntersections) {
  const QuadMesh q = cube_sphere(8, 20.0);
  EXPECT_EQ(count_self_intersections(split(q)), 0);
  const trusmesh::MeshCheck c = check_mesh(q);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.stats.faces, 384);
  EXPECT_TRUE(c.stats.watertight());
  EXPECT_TRUE(c.ok());
}

TEST(MeshCheckTest, SixThousandQuadSphereIsFast) {
  const QuadMesh q = cube_sphere(32, 25.0, Eigen::RowVector3d(-12, 40, 300));  // 6,144 quads
  ASSERT_EQ(q.F.rows(), 6144);
  const TriMesh t = split(q);  // 12,288 triangles
  const auto t0 = std::chrono::steady_clock::now();
  const long n = count_self_intersections(t);
  const auto t1 = std::chrono::steady_clock::now();
  const trusmesh::MeshCheck c = check_mesh(q);
  const auto t2 = std::chrono::steady_clock::now();
  const double si_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double check_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::printf("[ timing   ] self-intersections on %ld triangles: %.1f ms; check_mesh (6,144 quads): %.1f ms\n",
              static_cast<long>(t.F.rows()), si_ms, check_ms);
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(c.ok());
  EXPECT_LT(si_ms, 1000.0);
  EXPECT_LT(check_ms, 1000.0);
}

TEST(MeshCheckTest, InterpenetratingBoxesIntersect) {
  const TriMesh m = join(box({0, 0, 0}, {2, 2, 2}), box({1, 1, 1}, {3, 3, 3}));
  const long n = count_self_intersections(m);
  EXPECT_GT(n, 0);
  const trusmesh::MeshCheck c = check_mesh(m);
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.self_intersections, n);
}

TEST(MeshCheckTest, SeparateBoxesDoNotIntersect) {
  const TriMesh m = join(box({0, 0, 0}, {1, 1, 1}), box({2, 0, 0}, {3, 1, 1}));
  EXPECT_EQ(count_self_intersections(m), 0);
  // Touching but not shared (distinct vertices at the same place) counts:
  // the boxes' faces meet along x = 1.
  const TriMesh touching = join(box({0, 0, 0}, {1, 1, 1}), box({1, 0, 0}, {2, 1, 1}));
  EXPECT_GT(count_self_intersections(touching), 0);
}

TEST(MeshCheckTest, FoldedSphereIntersects) {
  // Push one face's worth of surface through to the far side: the cap's
  // triangles then cross the opposite part of the sphere.
  QuadMesh q = cube_sphere(8, 10.0);
  int top = 0;
  for (Eigen::Index i = 0; i < q.V.rows(); ++i)
    if (q.V(i, 2) > q.V(top, 2)) top = static_cast<int>(i);
  q.V.row(top) << 0, 0, -15;  // through the bottom
  const TriMesh t = split(q);
  const long n = count_self_intersections(t);
  EXPECT_GT(n, 0);
  const trusmesh::MeshCheck c = check_mesh(q);
  EXPECT_TRUE(c.stats.closed_manifold);  // the topology is still fine ...
  EXPECT_GT(c.self_intersections, 0);    // ... the geometry is not
  EXPECT_FALSE(c.ok());
}

TEST(MeshCheckTest, NonManifoldInputUsesTheSoupPathWithTheSameAnswer) {
  // A face flipped far from the fold makes the mesh unrepresentable as a
  // Surface_mesh; the count must not change.
  QuadMesh q = cube_sphere(8, 10.0);
  int top = 0, bottom = 0;
  for (Eigen::Index i = 0; i < q.V.rows(); ++i) {
    if (q.V(i, 2) > q.V(top, 2)) top = static_cast<int>(i);
    if (q.V(i, 0) > q.V(bottom, 0)) bottom = static_cast<int>(i);
  }
  q.V.row(top) << 0, 0, -15;
  TriMesh t = split(q);
  const long reference = count_self_intersections(t);
  ASSERT_GT(reference, 0);
  // Flip a triangle at the +x pole (far from the fold along z).
  for (Eigen::Index f = 0; f < t.F.rows(); ++f)
    if (t.F(f, 0) == bottom || t.F(f, 1) == bottom || t.F(f, 2) == bottom) {
      std::swap(t.F(f, 1), t.F(f, 2));
      break;
    }
  EXPECT_FALSE(vspring::mesh_stats(t).consistently_oriented);
  EXPECT_EQ(count_self_intersections(t), reference);

  // An intact sphere with a flipped face: neighbours share edges, no intersection.
  TriMesh s = split(cube_sphere(8, 10.0));
  std::swap(s.F(17, 1), s.F(17, 2));
  EXPECT_EQ(count_self_intersections(s), 0);
  // A duplicated face lies on top of the original.
  TriMesh d = split(cube_sphere(4, 10.0));
  d.F.conservativeResize(d.F.rows() + 1, 3);
  d.F.row(d.F.rows() - 1) = d.F.row(0);
  EXPECT_EQ(count_self_intersections(d), 1);
}

TEST(MeshCheckTest, SharedVertexAndSharedEdgeCases) {
  TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0,  //
      4, 0, 0,     //
      0, 4, 0,     //
      1, 1, -1,    // below the first triangle
      1, 1, 1,     // above it: the segment 3-4 pierces it
      -4, 0, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;  // share vertex 0, second crosses the first
  EXPECT_EQ(count_self_intersections(m), 1);

  m.F << 0, 1, 2, 0, 2, 5;  // share edge 0-2, coplanar, on opposite sides: fine
  EXPECT_EQ(count_self_intersections(m), 0);

  m.V.row(5) << 1, 3, 0;  // same edge, coplanar, folded onto the first
  EXPECT_EQ(count_self_intersections(m), 1);
}

TEST(MeshCheckTest, DegenerateTriangleCounts) {
  TriMesh m = split(cube_sphere(4, 10.0));
  const Eigen::Index n = m.V.rows();
  m.V.conservativeResize(n + 3, 3);
  m.V.row(n) << 50, 0, 0;
  m.V.row(n + 1) << 51, 0, 0;
  m.V.row(n + 2) << 52, 0, 0;  // collinear
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << static_cast<int>(n), static_cast<int>(n + 1), static_cast<int>(n + 2);
  EXPECT_EQ(count_self_intersections(m), 1);
  m.F.row(m.F.rows() - 1) << static_cast<int>(n), static_cast<int>(n), static_cast<int>(n + 2);  // repeated corner
  EXPECT_EQ(count_self_intersections(m), 1);
}

TEST(MeshCheckTest, EmptyAndBadInput) {
  EXPECT_EQ(count_self_intersections(TriMesh{}), 0);
  TriMesh m = box({0, 0, 0}, {1, 1, 1});
  m.F(3, 2) = 99;
  EXPECT_THROW(count_self_intersections(m), std::invalid_argument);
}

}  // namespace
