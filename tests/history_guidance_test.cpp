// Undo history (core/session/history.h) and drawing guidance (core/assist/guidance.h).
#include "core/assist/guidance.h"
#include "core/session/history.h"
#include "core/session/session.h"
#include "vspring/template.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

using namespace trusmesh;

TEST(History, UndoRedoAndTheRedoBranchIsDroppedOnANewChange) {
  History<int> h(10);
  int cur = 0;
  EXPECT_FALSE(h.can_undo());
  EXPECT_FALSE(h.can_redo());
  h.push(cur);  // 0 -> 1
  cur = 1;
  h.push(cur);  // 1 -> 2
  cur = 2;
  cur = h.undo(cur);
  EXPECT_EQ(cur, 1);
  cur = h.undo(cur);
  EXPECT_EQ(cur, 0);
  EXPECT_FALSE(h.can_undo());
  EXPECT_THROW(h.undo(cur), std::logic_error);
  ASSERT_TRUE(h.can_redo());
  cur = h.redo(cur);
  EXPECT_EQ(cur, 1);
  h.push(cur);  // 1 -> 5: drops the redo of 2
  cur = 5;
  EXPECT_FALSE(h.can_redo());
  EXPECT_THROW(h.redo(cur), std::logic_error);
  cur = h.undo(cur);
  EXPECT_EQ(cur, 1);
  cur = h.redo(cur);
  EXPECT_EQ(cur, 5);
  cur = h.undo(cur);
  cur = h.undo(cur);
  EXPECT_EQ(cur, 0);
  EXPECT_EQ(h.redo_size(), 2u);
}

TEST(History, KeepsAtMostItsCapacityAndClearForgetsEverything) {
  History<int> h(5);
  int cur = 0;
  for (int i = 1; i <= 20; ++i) {
    h.push(cur);
    cur = i;
  }
  EXPECT_EQ(h.undo_size(), 5u);
  int undos = 0;
  while (h.can_undo()) {
    cur = h.undo(cur);
    ++undos;
  }
  EXPECT_EQ(undos, 5);
  EXPECT_EQ(cur, 15);  // the oldest kept state
  EXPECT_EQ(h.redo_size(), 5u);
  while (h.can_redo()) cur = h.redo(cur);
  EXPECT_EQ(cur, 20);
  h.clear();
  EXPECT_FALSE(h.can_undo());
  EXPECT_FALSE(h.can_redo());
}

// The studio's use (app/studio/session_model.h): session snapshots.
TEST(History, SessionSnapshotsUndoRedoCapped) {
  History<Session> h(3);
  Session s;
  for (int i = 1; i <= 5; ++i) {
    h.push(s);
    Contour c;
    c.id = i;
    c.points = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};
    s.contours.push_back(c);
  }
  int undone = 0;
  while (h.can_undo()) {
    s = h.undo(s);
    ++undone;
  }
  EXPECT_EQ(undone, 3);
  EXPECT_EQ(s.contours.size(), 2u);
  ASSERT_TRUE(h.can_redo());
  s = h.redo(s);
  EXPECT_EQ(s.contours.size(), 3u);
  EXPECT_EQ(s.contours.back().id, 3);
  h.push(s);
  EXPECT_FALSE(h.can_redo());
}

namespace {
const double R = 20;
vspring::QuadMesh sphere() {
  vspring::QuadMesh m = vspring::quad_sphere(12);
  m.V *= R;
  return m;
}
Contour loop(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& n, double from = 0, double to = 2 * M_PI, int id = 1) {
  Contour k;
  k.id = id;
  k.closed = to - from >= 2 * M_PI - 1e-9;
  k.plane = Plane{c, n.normalized()};
  const Eigen::Vector3d u = n.normalized().unitOrthogonal(), v = n.normalized().cross(u);
  for (int i = 0; i <= 100; ++i) {
    const double t = from + (to - from) * i / 100.0;
    k.points.push_back(c + r * (std::cos(t) * u + std::sin(t) * v));
  }
  return k;
}
}  // namespace

TEST(Guidance, SupportMapIsTheDistanceToTheNearestContourPoint) {
  const vspring::QuadMesh s = sphere();
  const std::vector<Contour> cs = {loop({0, 0, 0}, R, {0, 0, 1})};  // the equator
  const std::vector<double> sup = support_map(s, cs, 0.5);
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    // distance from a point at polar angle phi to the equator circle: 2R sin(|90-phi|/2)
    const double z = s.V(v, 2) / R;
    const double expected = 2 * R * std::sin(std::asin(std::min(1.0, std::abs(z))) / 2);
    EXPECT_NEAR(sup[static_cast<size_t>(v)], expected, 0.3) << v;  // samples 0.5 mm apart on 1.25 mm chords
  }
  // Half of the sphere is within ~R*60deg of the equator.
  const double all = unsupported_area(s, sup, -1.0), far = unsupported_area(s, sup, 15.0);
  EXPECT_NEAR(all, 4 * M_PI * R * R, 0.02 * 4 * M_PI * R * R);
  EXPECT_LT(far, 0.35 * all);
  EXPECT_GT(far, 0.15 * all);
}

TEST(Guidance, NextPlaneCrossesTheLeastSupportedRegionAndReducesIt) {
  const vspring::QuadMesh s = sphere();
  // Contours only on the lower half: the top is guessed.
  std::vector<Contour> cs = {loop({0, 0, -10}, std::sqrt(R * R - 100), {0, 0, 1}, 0, 2 * M_PI, 1),
                             loop({0, 0, 0}, R, {1, 0, 0}, M_PI, 2 * M_PI, 2), loop({0, 0, 0}, R, {0, 1, 0}, M_PI, 2 * M_PI, 3)};
  const NextPlane np = next_plane(s, cs);
  EXPECT_GT(np.target.z(), 0.8 * R) << np.target.transpose();  // near the top pole
  // The plane passes through the target and contains the surface normal there.
  EXPECT_NEAR((np.target - np.plane.origin).dot(np.plane.normal), 0.0, 1e-9);
  EXPECT_NEAR(np.plane.normal.dot(np.target.normalized()), 0.0, 0.05);
  // Its normal differs from the drawn planes' normals (x, y, z) by a lot.
  for (const Eigen::Vector3d d : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()})
    EXPECT_LT(std::abs(np.plane.normal.dot(d)), std::cos(40 * M_PI / 180)) << np.plane.normal.transpose();
  // A contour drawn on it reduces the unsupported area.
  const double before = unsupported_area(s, support_map(s, cs), 5.0);
  const double d = np.plane.origin.dot(np.plane.normal);
  cs.push_back(loop(d * np.plane.normal, std::sqrt(R * R - d * d), np.plane.normal, 0, 2 * M_PI, 4));
  const double after = unsupported_area(s, support_map(s, cs), 5.0);
  EXPECT_LT(after, 0.8 * before) << before << " -> " << after;
}

TEST(Guidance, WarnsAboutOneOrientationOrOneSide) {
  const vspring::QuadMesh s = sphere();
  const std::vector<Contour> parallel = {loop({0, 0, -5}, 19, {0, 0, 1}), loop({0, 0, 5}, 19, {0.05, 0, 1}),
                                         loop({0, 0, 12}, 15, {0, 0.1, 1})};
  auto w = drawing_warnings(s, parallel);
  ASSERT_FALSE(w.empty());
  EXPECT_NE(w[0].find("parallel"), std::string::npos) << w[0];
  const std::vector<Contour> one_side = {loop({0, 0, 0}, R, {0, 1, 0}, 0.1, M_PI - 0.1), loop({0, 0, 0}, R, {1, 0, 0}, 0.1, M_PI - 0.1)};
  w = drawing_warnings(s, one_side);
  bool side = false;
  for (const auto& m : w) side |= m.find("side of the gland") != std::string::npos;
  EXPECT_TRUE(side);
  const std::vector<Contour> good = {loop({0, 0, 0}, R, {0, 0, 1}), loop({0, 0, 0}, R, {1, 0, 0}), loop({0, 0, 0}, R, {0, 1, 0})};
  EXPECT_TRUE(drawing_warnings(s, good).empty());
}

// Before a surface: a plane across the contours drawn on one plane.
TEST(Guidance, PlaneAcrossContoursCutsThemInTheirMiddle) {
  EXPECT_FALSE(plane_across_contours({}).has_value());
  Contour c;
  c.plane = Plane{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, 1)};
  for (int i = 0; i < 40; ++i) {
    const double t = 2 * 3.14159265358979 * i / 40;
    c.points.emplace_back(20 * std::cos(t) + 3, 10 * std::sin(t) - 2, 5);  // an ellipse, long along x
  }
  const auto np = plane_across_contours({c});
  ASSERT_TRUE(np.has_value());
  EXPECT_NEAR(std::abs(np->plane.normal.x()), 1.0, 1e-9) << "normal along the contour's longest extent";
  EXPECT_NEAR(np->plane.normal.dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-12) << "contains the drawn plane's normal";
  EXPECT_LT((np->plane.origin - Eigen::Vector3d(3, -2, 5)).norm(), 1e-9);
  EXPECT_NEAR(std::abs(np->in_plane_up.z()), 1.0, 1e-12);
}
