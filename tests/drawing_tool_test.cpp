// The contour drawing tool's state machine (core/tools/drawing_tool.h): freehand
// drags, clicked polylines, closing near the start, Backspace, Esc.
#include "core/tools/drawing_tool.h"
#include "core/session/contour_list.h"  // polyline_length

#include <gtest/gtest.h>

#include <cmath>

using namespace trusmesh;
using V2 = Eigen::Vector2d;

namespace {
constexpr double kMm = 0.5;  // mm per pixel
}

TEST(DrawingTool, FreehandDragFromNothingFinishesOnRelease) {
  DrawingTool t;
  t.push(V2(0, 0), kMm);
  EXPECT_TRUE(t.active());
  for (int i = 1; i <= 40; ++i) t.drag(V2(i * 0.5, 0.1 * i), kMm);
  auto s = t.release(V2(20.25, 4), kMm);
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->closed);
  EXPECT_EQ(s->points.front(), V2(0, 0));
  EXPECT_EQ(s->points.back(), V2(20.25, 4));
  // Points every freehand_spacing_px pixels (2 px = 1 mm here).
  for (size_t i = 1; i + 1 < s->points.size(); ++i) EXPECT_GT((s->points[i] - s->points[i - 1]).norm(), 1.0);
  EXPECT_FALSE(t.active());
}

TEST(DrawingTool, FreehandLoopEndingNearTheStartCloses) {
  DrawingTool t;
  const double r = 20;
  t.push(V2(r, 0), kMm);
  for (int i = 1; i <= 100; ++i) t.drag(V2(r * std::cos(i * 0.0625), r * std::sin(i * 0.0625)), kMm);  // 6.25 rad
  auto s = t.release(V2(r * std::cos(6.25), r * std::sin(6.25)), kMm);
  ASSERT_TRUE(s.has_value());
  EXPECT_TRUE(s->closed);
  for (const auto& p : s->points) EXPECT_NEAR(p.norm(), r, 1e-12);
}

TEST(DrawingTool, ClicksMakeAPolylineFinishedByEnterOrDoubleClick) {
  DrawingTool t;
  for (V2 p : {V2(0, 0), V2(10, 0), V2(10, 10)}) {
    t.push(p, kMm);
    EXPECT_FALSE(t.release(p, kMm).has_value());
  }
  EXPECT_EQ(t.points().size(), 3u);
  EXPECT_TRUE(t.can_finish());
  // A double-click repeats the last point's press/release: no duplicate.
  t.push(V2(10, 10), kMm);
  t.release(V2(10.1, 10), kMm);
  EXPECT_EQ(t.points().size(), 3u);
  auto s = t.finish(false, kMm);
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->closed);
  EXPECT_EQ(s->points.size(), 3u);
  EXPECT_FALSE(t.active());
}

TEST(DrawingTool, ShiftEnterClosesAndNearStartCloses) {
  DrawingTool t;
  for (V2 p : {V2(0, 0), V2(10, 0), V2(10, 10)}) {
    t.push(p, kMm);
    t.release(p, kMm);
  }
  auto s = t.finish(true, kMm);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->closed);
  EXPECT_EQ(s->points.size(), 3u);

  for (V2 p : {V2(0, 0), V2(10, 0), V2(10, 10), V2(1, 1)}) {  // last click 1.4 mm = 2.8 px from the start
    t.push(p, kMm);
    t.release(p, kMm);
  }
  s = t.finish(false, kMm);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->closed);
  EXPECT_EQ(s->points.size(), 3u);  // the end point that duplicated the start is dropped
}

TEST(DrawingTool, BackspaceAndEsc) {
  DrawingTool t;
  EXPECT_FALSE(t.can_drop_last());
  EXPECT_FALSE(t.finish(false, kMm).has_value());
  for (V2 p : {V2(0, 0), V2(10, 0)}) {
    t.push(p, kMm);
    t.release(p, kMm);
  }
  t.drop_last();
  EXPECT_EQ(t.points().size(), 1u);
  EXPECT_FALSE(t.can_finish());
  t.drop_last();
  EXPECT_FALSE(t.active());
  for (V2 p : {V2(0, 0), V2(10, 0)}) {
    t.push(p, kMm);
    t.release(p, kMm);
  }
  t.cancel();
  EXPECT_FALSE(t.active());
  EXPECT_TRUE(t.points().empty());
}

TEST(DrawingTool, DragDuringAPolylineAppendsWithoutFinishing) {
  DrawingTool t;
  t.push(V2(0, 0), kMm);
  t.release(V2(0, 0), kMm);
  t.push(V2(5, 0), kMm);
  for (int i = 1; i <= 10; ++i) t.drag(V2(5 + i, 0), kMm);
  EXPECT_FALSE(t.release(V2(15, 0), kMm).has_value());
  EXPECT_TRUE(t.active());
  EXPECT_EQ(t.points().front(), V2(0, 0));
  EXPECT_EQ(t.points().back(), V2(15, 0));
  auto s = t.finish(false, kMm);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->closed);
}

TEST(DrawingTool, SmallMotionIsAClick) {
  DrawingTool t;
  t.push(V2(0, 0), kMm);
  t.drag(V2(1, 0), kMm);  // 2 px < 3 px threshold
  EXPECT_FALSE(t.release(V2(1, 0), kMm).has_value());
  EXPECT_EQ(t.points().size(), 1u);
}

TEST(DrawingTool, StrokeToContourOnPlane) {
  SlicePlane plane(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(0, 0.3, 1));
  Stroke s;
  s.points = {V2(0, 0), V2(3, 4), V2(-2, 1)};
  s.closed = true;
  Contour c = stroke_to_contour(s, plane, 7);
  EXPECT_EQ(c.id, 7);
  EXPECT_TRUE(c.closed);
  ASSERT_TRUE(c.plane.has_value());
  ASSERT_EQ(c.points.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(plane.distance(c.points[i]), 0, 1e-12);
    EXPECT_LT((plane.to_plane(c.points[i]) - s.points[i]).norm(), 1e-12);
  }
  EXPECT_NEAR(polyline_length(c.points, true), 5 + std::sqrt(34.0) + std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(polyline_length(c.points, false), 5 + std::sqrt(34.0), 1e-12);
}
