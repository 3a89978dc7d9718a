// Window/level mapping, its automatic setting from percentiles and the drag
// tool (core/tools/window_level.h).
#include "core/tools/window_level.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace trusmesh;

TEST(WindowLevel, LinearRampClampedNanBlack) {
  WindowLevel wl{100, 50};  // 0..100 -> 0..255
  EXPECT_EQ(wl.grey(0), 0);
  EXPECT_EQ(wl.grey(-5), 0);
  EXPECT_EQ(wl.grey(100), 255);
  EXPECT_EQ(wl.grey(1000), 255);
  EXPECT_EQ(wl.grey(51), 130);  // 130.05 rounds to 130
  EXPECT_EQ(wl.grey(20), 51);
  EXPECT_EQ(wl.grey(std::numeric_limits<float>::quiet_NaN()), 0);
  std::vector<float> v{0, 20, 50, 100, std::numeric_limits<float>::quiet_NaN()};
  std::vector<std::uint8_t> g;
  wl.apply(v.data(), v.size(), g);
  ASSERT_EQ(g.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(g[i], wl.grey(v[i]));
}

TEST(WindowLevel, FromPercentilesSkipsOutside) {
  std::vector<float> v;
  for (int i = 0; i <= 1000; ++i) v.push_back(static_cast<float>(i));
  for (int i = 0; i < 500; ++i) v.push_back(std::numeric_limits<float>::quiet_NaN());
  WindowLevel wl = window_level_from_percentiles(v, 0.01, 0.99, WindowLevel{});
  EXPECT_NEAR(wl.window, 980, 1e-9);
  EXPECT_NEAR(wl.level, 500, 1e-9);
  std::vector<float> none(10, std::numeric_limits<float>::quiet_NaN());
  WindowLevel fb{7, 3};
  EXPECT_EQ(window_level_from_percentiles(none, 0.01, 0.99, fb).window, 7);
  std::vector<float> flat(10, 4.0f);
  EXPECT_GT(window_level_from_percentiles(flat, 0.01, 0.99, fb).window, 0);
}

TEST(WindowLevelTool, RightWidensDownRaisesLevel) {
  WindowLevelTool t;
  WindowLevel start{100, 50};
  t.push(Eigen::Vector2d(10, 10), start, 1000);
  WindowLevel a = t.drag(Eigen::Vector2d(60, 10));  // 50 px right = 100 units
  EXPECT_NEAR(a.window, 200, 1e-9);
  EXPECT_NEAR(a.level, 50, 1e-9);
  WindowLevel b = t.drag(Eigen::Vector2d(10, 35));  // 25 px down = 50 units
  EXPECT_NEAR(b.window, 100, 1e-9);
  EXPECT_NEAR(b.level, 100, 1e-9);
  WindowLevel c = t.drag(Eigen::Vector2d(-1000, 10));  // never below a minimum window
  EXPECT_GT(c.window, 0);
  t.release();
  EXPECT_FALSE(t.active());
}
