// Slice plane geometry, the 2D camera and the navigation tool (core/geometry/slice_plane.h,
// core/tools/slice_view.h, core/tools/navigation_tool.h): exact mappings screen <-> plane
// <-> world <-> index, standard planes of a tilted image, voxel steps.
#include "core/tools/navigation_tool.h"
#include "core/geometry/slice_plane.h"
#include "core/tools/slice_view.h"
#include "core/geometry/volume.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

using namespace trusmesh;

namespace {

VoxelGrid tilted_grid() {
  VoxelGrid g;
  g.origin = Eigen::Vector3d(-12.5, 30.25, 7.0);
  g.direction = (Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  g.spacing = Eigen::Vector3d(0.4, 0.5, 0.8);
  g.size = {40, 30, 20};
  return g;
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  EXPECT_LE((a - b).norm(), tol) << "a = " << a.transpose() << "\nb = " << b.transpose();
}

}  // namespace

TEST(SlicePlane, FrameIsOrthonormalAndRightHanded) {
  SlicePlane p(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(1, 3, 0));
  EXPECT_NEAR(p.e1().norm(), 1, 1e-15);
  EXPECT_NEAR(p.e2().norm(), 1, 1e-15);
  EXPECT_NEAR(p.e1().dot(p.e2()), 0, 1e-15);
  expect_near(p.normal(), Eigen::Vector3d::UnitZ(), 1e-15);
  EXPECT_THROW(SlicePlane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()), std::invalid_argument);
}

TEST(SlicePlane, WorldPlaneRoundTrip) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int t = 0; t < 100; ++t) {
    SlicePlane p(Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) * 20, Eigen::Vector3d(n01(rng), n01(rng), n01(rng)),
                 Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    const Eigen::Vector2d uv(n01(rng) * 30, n01(rng) * 30);
    const Eigen::Vector3d w = p.to_world(uv);
    EXPECT_NEAR(p.distance(w), 0, 1e-12);
    EXPECT_LT((p.to_plane(w) - uv).norm(), 1e-12);
    const Eigen::Vector4d h = p.plane_to_world() * Eigen::Vector4d(uv.x(), uv.y(), 2.5, 1);
    expect_near(h.head<3>(), w + 2.5 * p.normal(), 1e-12);
  }
}

TEST(SlicePlane, TiltRotatesAboutTheViewAxes) {
  SlicePlane p(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  p.tilt(M_PI / 2, 0);  // about e2 (= y): right half goes away from the viewer
  expect_near(p.e1(), -Eigen::Vector3d::UnitZ(), 1e-12);
  expect_near(p.e2(), Eigen::Vector3d::UnitY(), 1e-12);
  expect_near(p.origin(), Eigen::Vector3d(5, 5, 5), 0);
  SlicePlane q;
  q.tilt(0, M_PI / 2);  // about e1 (= x): upper half comes towards the viewer
  expect_near(q.e2(), Eigen::Vector3d::UnitZ(), 1e-12);
  // Many small tilts keep the frame orthonormal.
  SlicePlane r;
  for (int i = 0; i < 10000; ++i) r.tilt(0.001 * std::sin(i), 0.0013 * std::cos(i * 0.7));
  EXPECT_NEAR(r.e1().norm(), 1, 1e-12);
  EXPECT_NEAR(r.e2().norm(), 1, 1e-12);
  EXPECT_NEAR(r.e1().dot(r.e2()), 0, 1e-12);
}

TEST(SlicePlane, InPlaneRotation) {
  SlicePlane p;
  EXPECT_NEAR(p.in_plane_rotation(), 0, 1e-15);
  p.rotate_in_plane(0.4);
  EXPECT_NEAR(p.in_plane_rotation(), 0.4, 1e-12);
  expect_near(p.normal(), Eigen::Vector3d::UnitZ(), 1e-12);
}

TEST(SlicePlane, FromSessionPlaneKeepsPreferredAxis) {
  Plane pl{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 2)};
  SlicePlane p = SlicePlane::from_plane(pl, Eigen::Vector3d(1, 1, 5));
  expect_near(p.e1(), Eigen::Vector3d(1, 1, 0).normalized(), 1e-12);
  expect_near(p.normal(), Eigen::Vector3d::UnitZ(), 1e-12);
  expect_near(p.origin(), pl.origin, 0);
  // A preferred axis along the normal falls back to the canonical one.
  SlicePlane q = SlicePlane::from_plane(pl, Eigen::Vector3d::UnitZ());
  expect_near(q.e1(), Eigen::Vector3d::UnitX(), 1e-12);
}

TEST(SlicePlane, StandardPlanesOfAnIdentityImage) {
  VoxelGrid g;
  g.size = {10, 10, 10};
  const Eigen::Vector3d at(1, 2, 3);
  SlicePlane ax = image_plane(g, Orientation::Axial, at);
  expect_near(ax.e1(), Eigen::Vector3d(1, 0, 0), 0);
  expect_near(ax.e2(), Eigen::Vector3d(0, -1, 0), 0);
  expect_near(ax.normal(), Eigen::Vector3d(0, 0, -1), 0);
  expect_near(ax.origin(), at, 0);
  SlicePlane co = image_plane(g, Orientation::Coronal, at);
  expect_near(co.e1(), Eigen::Vector3d(1, 0, 0), 0);
  expect_near(co.e2(), Eigen::Vector3d(0, 0, 1), 0);
  SlicePlane sa = image_plane(g, Orientation::Sagittal, at);
  expect_near(sa.e1(), Eigen::Vector3d(0, 1, 0), 0);
  expect_near(sa.e2(), Eigen::Vector3d(0, 0, 1), 0);
  expect_near(sa.normal(), Eigen::Vector3d(1, 0, 0), 0);
}

TEST(SlicePlane, StandardPlanesOfATiltedImageAreSpannedByItsAxes) {
  const VoxelGrid g = tilted_grid();
  for (Orientation o : {Orientation::Axial, Orientation::Sagittal, Orientation::Coronal}) {
    const SlicePlane p = image_plane(g, o, grid_center(g));
    // The normal is one of the direction matrix's columns (up to sign).
    double best = 0;
    for (int c = 0; c < 3; ++c) best = std::max(best, std::abs(g.direction.col(c).dot(p.normal())));
    EXPECT_NEAR(best, 1, 1e-12) << orientation_name(o);
  }
  // The three normals are different axes.
  const auto a = image_plane(g, Orientation::Axial, Eigen::Vector3d::Zero()).normal();
  const auto s = image_plane(g, Orientation::Sagittal, Eigen::Vector3d::Zero()).normal();
  const auto c = image_plane(g, Orientation::Coronal, Eigen::Vector3d::Zero()).normal();
  EXPECT_NEAR(a.dot(s), 0, 1e-12);
  EXPECT_NEAR(a.dot(c), 0, 1e-12);
  EXPECT_NEAR(s.dot(c), 0, 1e-12);
}

TEST(SlicePlane, VoxelStep) {
  const VoxelGrid g = tilted_grid();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(voxel_step(g, g.direction.col(c)), g.spacing[c], 1e-12);
  // An oblique normal: one step moves the fastest index by exactly 1.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double d = voxel_step(g, n);
  const Eigen::Vector3d di = (g.direction * g.spacing.asDiagonal()).inverse() * (d * n);
  EXPECT_NEAR(di.cwiseAbs().maxCoeff(), 1, 1e-12);
}

TEST(SlicePlane, PlaneToIndexMatchesVolumeGeometry) {
  Volume v;
  v.grid = tilted_grid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int t = 0; t < 50; ++t) {
    SlicePlane p(grid_center(v.grid) + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.2,
                 Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Matrix4d m = plane_to_index(v.grid, p);
    const Eigen::Vector2d uv(u(rng), u(rng));
    const Eigen::Vector4d idx = m * Eigen::Vector4d(uv.x(), uv.y(), 0, 1);
    expect_near(idx.head<3>(), v.world_to_index(p.to_world(uv)), 1e-10);
    expect_near(v.index_to_world(idx.head<3>()), p.to_world(uv), 1e-10);
  }
}

TEST(SlicePlane, BoxIntersection) {
  VoxelGrid g;
  g.size = {11, 21, 31};  // voxel-centre box [0,10] x [0,20] x [0,30]
  SlicePlane p(Eigen::Vector3d(5, 10, 15), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  auto poly = plane_box_intersection(g, p);
  ASSERT_EQ(poly.size(), 4u);
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(0.5 * area, 200, 1e-9);  // counter-clockwise, 10 x 20
  SlicePlane miss(Eigen::Vector3d(5, 10, 40), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  EXPECT_TRUE(plane_box_intersection(g, miss).empty());
  // A tilted plane through the centre of a tilted grid cuts a polygon whose
  // vertices lie on the box's faces.
  const VoxelGrid t = tilted_grid();
  SlicePlane o(grid_center(t), Eigen::Vector3d(1, 0.3, 0.2), Eigen::Vector3d(-0.2, 1, 0.5));
  auto poly2 = plane_box_intersection(t, o);
  ASSERT_GE(poly2.size(), 3u);
  Volume v;
  v.grid = t;
  for (const auto& q : poly2) {
    const Eigen::Vector3d idx = v.world_to_index(o.to_world(q));
    const Eigen::Vector3d hi(t.size[0] - 1, t.size[1] - 1, t.size[2] - 1);
    const double face = std::min(idx.cwiseAbs().minCoeff(), (hi - idx).cwiseAbs().minCoeff());
    EXPECT_LT(face, 1e-9);
  }
}

TEST(SliceView, ScreenPlaneRoundTripAndPixelGrid) {
  SliceView v;
  v.resize(640, 480);
  v.center = Eigen::Vector2d(3, -4);
  v.mm_per_px = 0.25;
  const Eigen::Vector2d s(100.25, 37.5);
  EXPECT_LT((v.plane_to_screen(v.screen_to_plane(s)) - s).norm(), 1e-12);
  // Viewport centre maps to `center`; y is down on screen and up on the plane.
  EXPECT_LT((v.screen_to_plane(Eigen::Vector2d(320, 240)) - v.center).norm(), 1e-12);
  EXPECT_GT(v.screen_to_plane(Eigen::Vector2d(320, 0)).y(), v.center.y());
  const SliceGrid g = v.pixel_grid();
  EXPECT_EQ(g.width, 640);
  EXPECT_EQ(g.height, 480);
  for (int px : {0, 17, 639})
    for (int py : {0, 200, 479}) {
      const Eigen::Vector2d centre = v.screen_to_plane(Eigen::Vector2d(px + 0.5, py + 0.5));
      EXPECT_LT((g.point(px, 479 - py) - centre).norm(), 1e-12);
    }
}

TEST(SliceView, ZoomKeepsThePointUnderTheCursor) {
  SliceView v;
  v.resize(300, 200);
  const Eigen::Vector2d about(40, 170);
  const Eigen::Vector2d before = v.screen_to_plane(about);
  v.zoom(0.5, about);
  EXPECT_DOUBLE_EQ(v.mm_per_px, 0.5);
  EXPECT_LT((v.screen_to_plane(about) - before).norm(), 1e-12);
  v.fit(Eigen::Vector2d(-10, -5), Eigen::Vector2d(50, 5), 0);
  EXPECT_DOUBLE_EQ(v.mm_per_px, 60.0 / 300);
  EXPECT_LT((v.center - Eigen::Vector2d(20, 0)).norm(), 1e-12);
}

TEST(SliceView, PanMakesTheContentFollowTheMouse) {
  SliceView v;
  v.resize(300, 200);
  v.mm_per_px = 0.3;
  const Eigen::Vector2d s(100, 50);
  const Eigen::Vector2d p = v.screen_to_plane(s);
  v.pan(Eigen::Vector2d(12, -7));
  EXPECT_LT((v.plane_to_screen(p) - (s + Eigen::Vector2d(12, -7))).norm(), 1e-12);
}

TEST(NavigationTool, WheelMovesOneVoxelStepShiftFive) {
  const VoxelGrid g = tilted_grid();
  NavigationTool nav;
  SlicePlane p = image_plane(g, Orientation::Axial, grid_center(g));
  const Eigen::Vector3d o = p.origin();
  const double step = voxel_step(g, p.normal());
  nav.wheel(1, {}, g, p);
  expect_near(p.origin(), o + step * p.normal(), 1e-12);
  nav.wheel(-1, KeyModifiers{true, false}, g, p);
  expect_near(p.origin(), o - 4 * step * p.normal(), 1e-12);
}

TEST(NavigationTool, GesturesByButtonAndModifiers) {
  NavigationTool nav;
  SlicePlane plane;
  SliceView view;
  view.resize(400, 400);
  view.mm_per_px = 0.5;

  nav.push(MouseButton::Left, {}, Eigen::Vector2d(200, 200));
  EXPECT_EQ(nav.drag(Eigen::Vector2d(240, 200), plane, view), NavigationGesture::Tilt);
  nav.release();
  EXPECT_NEAR(std::acos(plane.normal().dot(Eigen::Vector3d::UnitZ())), 40 * 0.25 * M_PI / 180, 1e-12);
  EXPECT_NEAR(plane.e2().dot(Eigen::Vector3d::UnitY()), 1, 1e-12);  // about the vertical axis

  SlicePlane s;
  nav.push(MouseButton::Left, KeyModifiers{true, false}, Eigen::Vector2d(10, 10));
  EXPECT_EQ(nav.drag(Eigen::Vector2d(30, 0), s, view), NavigationGesture::Slide);
  nav.release();
  // The image follows the mouse: a world point moves by the mouse motion on screen.
  expect_near(s.origin(), Eigen::Vector3d(-20 * 0.5, -10 * 0.5, 0), 1e-12);

  const Eigen::Vector2d c0 = view.center;
  nav.push(MouseButton::Middle, {}, Eigen::Vector2d(10, 10));
  EXPECT_EQ(nav.drag(Eigen::Vector2d(20, 10), s, view), NavigationGesture::Pan);
  EXPECT_LT((view.center - (c0 + Eigen::Vector2d(-5, 0))).norm(), 1e-12);
  nav.release();

  nav.push(MouseButton::Right, {}, Eigen::Vector2d(200, 200));
  EXPECT_EQ(nav.drag(Eigen::Vector2d(200, 150), s, view), NavigationGesture::Zoom);  // up: zoom in
  EXPECT_LT(view.mm_per_px, 0.5);
  nav.release();
  EXPECT_EQ(nav.drag(Eigen::Vector2d(0, 0), s, view), NavigationGesture::None);
}

TEST(Describe, PlaneNames) {
  VoxelGrid g;
  g.size = {4, 4, 4};
  EXPECT_EQ(describe_plane(&g, Plane{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 1)}).rfind("axial", 0), 0u);
  EXPECT_EQ(describe_plane(&g, Plane{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 0, 0)}).rfind("sagittal", 0), 0u);
  EXPECT_EQ(describe_plane(&g, Plane{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, -1, 0)}).rfind("coronal", 0), 0u);
  EXPECT_EQ(describe_plane(&g, Plane{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0.2, 1)}).rfind("oblique", 0), 0u);
  EXPECT_EQ(describe_plane(nullptr, Plane{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 1)}).rfind("oblique", 0), 0u);
}

TEST(Describe, OrientationLabels) {
  EXPECT_EQ(orientation_label(Eigen::Vector3d(1, 0, 0)), "L");
  EXPECT_EQ(orientation_label(Eigen::Vector3d(0, -1, 0)), "A");
  EXPECT_EQ(orientation_label(Eigen::Vector3d(0, 0, -2)), "I");
  EXPECT_EQ(orientation_label(Eigen::Vector3d(-0.5, 0.1, 0.86)), "SR");
}

TEST(NavigationTool, ModeTakesTheLeftButtonNavigationTheRest) {
  EXPECT_EQ(tool_for_button(StudioTool::Draw, MouseButton::Left), StudioTool::Draw);
  EXPECT_EQ(tool_for_button(StudioTool::Draw, MouseButton::Right), StudioTool::Navigate);
  EXPECT_EQ(tool_for_button(StudioTool::WindowLevel, MouseButton::Left), StudioTool::WindowLevel);
  EXPECT_EQ(tool_for_button(StudioTool::WindowLevel, MouseButton::Middle), StudioTool::Navigate);
  EXPECT_EQ(tool_for_button(StudioTool::Navigate, MouseButton::Left), StudioTool::Navigate);
}
