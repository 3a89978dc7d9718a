// tests/nearest_points_test.cpp — vspring/nearest_points.h: the k-d tree's
// distances are those of a brute-force search (clamped to the reach), bit
// for bit, for fresh queries and for queries answered from their memo after
// small and large moves; a subset of rows is the point set; empty sets and
// non-finite queries give the reach.
#include "vspring/nearest_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using vspring::Points;
using vspring::detail::NearestPoints;

double brute(const Points& P, const std::vector<Eigen::Index>& use, const Eigen::Vector3d& x, double reach) {
  double d2 = reach * reach;
  for (Eigen::Index q : use) d2 = std::min(d2, (P.row(q).transpose() - x).squaredNorm());
  return std::sqrt(d2);
}

/// Points on a few noisy circles in space (like contour samples), plus a
/// cluster of duplicates (ties), from a fixed seed.
Points contour_like(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  Points P(n, 3);
  for (int i = 0; i < n; ++i) {
    const int ring = i % 7;
    const double t = 2 * M_PI * (i / 7) / (n / 7.0);
    const Eigen::Vector3d c(3.0 * ring - 9, 0.5 * ring, -ring);
    P.row(i) = (c + Eigen::Vector3d(20 * std::cos(t), 15 * std::sin(t), 4.0 * ring - 12) +
                Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
                   .transpose();
  }
  for (int i = 0; i < 10 && i < n; ++i) P.row(n - 1 - i) = P.row(0);  // duplicates
  return P;
}

TEST(NearestPoints, FreshQueriesEqualBruteForceBitForBit) {
  const Points P = contour_like(700, 1);
  std::vector<Eigen::Index> use;
  for (Eigen::Index q = 0; q < P.rows(); ++q)
    if (q % 3 != 1) use.push_back(q);  // a subset: the rows not used must not count
  const double reach = 18.0;
  const NearestPoints tree(P, use, reach);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-40, 40);
  int beyond = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    NearestPoints::Memo memo;
    const double d = tree.distance(x, memo);
    ASSERT_EQ(d, brute(P, use, x, reach)) << "query " << k;
    beyond += d == reach;
  }
  EXPECT_GT(beyond, 50);  // some queries lie beyond the reach: clamped
  // The rows left out are not found: a query on one of them is not at distance 0.
  NearestPoints::Memo memo;
  const Eigen::Vector3d left_out = P.row(1).transpose();
  EXPECT_EQ(tree.distance(left_out, memo), brute(P, use, left_out, reach));
  EXPECT_GT(tree.distance(left_out, memo), 0.0);
}

TEST(NearestPoints, QueriesThatMoveAreAnsweredExactlyFromTheirMemo) {
  const Points P = contour_like(560, 2);
  std::vector<Eigen::Index> use(static_cast<size_t>(P.rows()));
  for (Eigen::Index q = 0; q < P.rows(); ++q) use[static_cast<size_t>(q)] = q;
  const double reach = 12.0;
  const NearestPoints tree(P, use, reach);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-30, 30);
  std::normal_distribution<double> step(0.0, 1.0);
  // Vertices moving as in a fit: many small steps, now and then a jump.
  for (int v = 0; v < 200; ++v) {
    Eigen::Vector3d x(u(rng), u(rng), u(rng));
    NearestPoints::Memo memo;
    for (int s = 0; s < 40; ++s) {
      const double scale = s % 13 == 12 ? 8.0 : 0.05;
      x += scale * Eigen::Vector3d(step(rng), step(rng), step(rng));
      ASSERT_EQ(tree.distance(x, memo), brute(P, use, x, reach)) << "vertex " << v << " step " << s;
    }
  }
}

TEST(NearestPoints, EmptySetAndNonFiniteQueriesGiveTheReach) {
  const Points P = contour_like(70, 3);
  const NearestPoints empty(P, {}, 5.0);
  NearestPoints::Memo memo;
  EXPECT_EQ(empty.distance(Eigen::Vector3d::Zero(), memo), 5.0);
  std::vector<Eigen::Index> all(static_cast<size_t>(P.rows()));
  for (Eigen::Index q = 0; q < P.rows(); ++q) all[static_cast<size_t>(q)] = q;
  const NearestPoints tree(P, all, 5.0);
  EXPECT_EQ(tree.distance(Eigen::Vector3d(std::nan(""), 0, 0), memo), 5.0);
  EXPECT_EQ(tree.distance(P.row(5).transpose(), memo), 0.0);
}

}  // namespace
