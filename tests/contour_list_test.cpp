// The contour list's logic (core/session/contour_list.h): rows, ids, planes of
// contours, crossings with the current plane. (The undo history:
// history_guidance_test.cpp.)
#include "core/session/contour_list.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace trusmesh;

namespace {

Contour circle(int id, const SlicePlane& p, double r, int n, bool closed) {
  Contour c;
  c.id = id;
  c.closed = closed;
  c.plane = p.plane();
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    c.points.push_back(p.to_world(Eigen::Vector2d(r * std::cos(a), r * std::sin(a))));
  }
  return c;
}

}  // namespace

TEST(ContourList, RowsAndIds) {
  Session s;
  EXPECT_EQ(next_contour_id(s), 1);
  SlicePlane p;
  s.contours.push_back(circle(3, p, 10, 400, true));
  s.contours.push_back(circle(8, p, 10, 400, false));
  EXPECT_EQ(next_contour_id(s), 9);
  EXPECT_EQ(find_contour(s, 8), 1);
  EXPECT_EQ(find_contour(s, 4), -1);
  VoxelGrid g;
  g.size = {2, 2, 2};
  auto rows = contour_rows(s, &g, {8});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, 3);
  EXPECT_TRUE(rows[0].closed);
  EXPECT_NEAR(rows[0].length_mm, 2 * M_PI * 10, 0.01);
  EXPECT_TRUE(rows[0].visible);
  EXPECT_FALSE(rows[1].visible);
  EXPECT_LT(rows[1].length_mm, rows[0].length_mm);
  EXPECT_EQ(rows[0].plane.rfind("axial", 0), 0u);
}

TEST(ContourList, OnPlaneAndCrossings) {
  SlicePlane p(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  Contour on = circle(1, p, 10, 64, true);
  EXPECT_TRUE(lies_on_plane(on, p, 1e-6));
  SlicePlane shifted = p;
  shifted.translate_along_normal(0.2);
  EXPECT_FALSE(lies_on_plane(on, shifted, 0.1));
  EXPECT_TRUE(lies_on_plane(on, shifted, 0.25));
  // A circle on the plane x = 0 crosses z = 0 twice, at y = +-10.
  SlicePlane sag(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1));
  Contour across = circle(2, sag, 10, 64, true);
  auto x = plane_crossings(across, p);
  ASSERT_EQ(x.size(), 2u);
  for (const auto& q : x) {
    EXPECT_NEAR(q.x(), 0, 1e-12);
    EXPECT_NEAR(std::abs(q.y()), 10, 0.05);
  }
  // Open: the missing closing segment does not count.
  Contour half = across;
  half.closed = false;
  half.points.resize(40);  // from angle 0 to past pi: crosses once (at angle pi, y = -10)
  EXPECT_EQ(plane_crossings(half, p).size(), 1u);
}

TEST(ContourList, PlaneOfAContour) {
  SlicePlane p(Eigen::Vector3d(5, 6, 7), Eigen::Vector3d(1, 0.2, 0), Eigen::Vector3d(0, 0.3, 1));
  Contour c = circle(1, p, 8, 50, false);
  c.plane.reset();
  const Plane fitted = contour_plane(c);
  EXPECT_NEAR(std::abs(fitted.normal.dot(p.normal())), 1, 1e-9);
  for (const auto& q : c.points) EXPECT_NEAR((q - fitted.origin).dot(fitted.normal), 0, 1e-9);
  Contour line;
  line.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
  EXPECT_THROW(contour_plane(line), std::invalid_argument);

  // Selecting a contour: its plane, centred on it, turned as little as possible.
  SlicePlane current;
  SlicePlane view = plane_for_contour(circle(1, p, 8, 50, true), current);
  EXPECT_NEAR(std::abs(view.normal().dot(p.normal())), 1, 1e-12);
  EXPECT_GT(view.normal().dot(current.normal()), 0);
  EXPECT_LT((view.origin() - p.origin()).norm(), 0.05);
  EXPECT_NEAR(view.e1().dot(current.e1()), (current.e1() - current.e1().dot(p.normal()) * p.normal()).norm(), 1e-12);
}
