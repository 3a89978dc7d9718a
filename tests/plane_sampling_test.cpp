// core/geometry/plane_sampling.h: every pixel equals Volume::sample at its world point
// — on random oblique planes (interior and both ends of each row), on planes
// lying exactly on the volume's first and last slices (Volume::sample's
// 1e-6 voxel allowance), through a volume one voxel thick, and when the
// rows are computed in pieces.
#include "core/geometry/plane_sampling.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

using namespace trusmesh;

namespace {

Volume test_volume(int nx, int ny, int nz, unsigned seed) {
  Volume v;
  v.grid.origin = Eigen::Vector3d(3.5, -20.0, 11.25);
  v.grid.direction = Eigen::AngleAxisd(-0.7, Eigen::Vector3d(2, 1, -1).normalized()).toRotationMatrix();
  v.grid.spacing = Eigen::Vector3d(0.3, 0.55, 1.1);
  v.grid.size = {nx, ny, nz};
  v.data.resize(static_cast<size_t>(v.grid.count()));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0, 255);
  for (float& x : v.data) x = value(rng);
  return v;
}

// Bit-for-bit is not promised (the interior path rounds in another order);
// samples are 0-255, so float rounding stays far below this.
constexpr double kTolerance = 1e-3;

struct Result {
  int inside = 0, outside = 0, mismatched_inside = 0;
  double max_error = 0;
};

Result compare(const Volume& v, const SlicePlane& plane, const SliceGrid& grid, const std::vector<float>& got,
               bool skip_near_faces) {
  Result r;
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      const Eigen::Vector3d w = plane.to_world(grid.point(i, j));
      if (skip_near_faces) {
        const Eigen::Vector3d c = v.world_to_index(w);
        bool near = false;
        for (int a = 0; a < 3; ++a)
          near |= std::abs(c[a] + 1e-6) < 1e-7 || std::abs(c[a] - (v.grid.size[a] - 1 + 1e-6)) < 1e-7;
        if (near) continue;  // inside/outside decided by rounding in either
      }
      const float expected = v.sample(w, std::numeric_limits<float>::quiet_NaN());
      const float value = got[static_cast<size_t>(j) * grid.width + i];
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(value)) << "pixel (" << i << ", " << j << ") is outside but shows " << value;
        ++r.outside;
      } else if (std::isnan(value)) {
        ADD_FAILURE() << "pixel (" << i << ", " << j << ") is inside (" << expected << ") but NaN";
        ++r.mismatched_inside;
      } else {
        r.max_error = std::max(r.max_error, static_cast<double>(std::abs(value - expected)));
        ++r.inside;
      }
    }
  return r;
}

SliceGrid grid_around(const Volume& v, const SlicePlane& plane, int w, int h) {
  // Wider than the volume's cut so that every row starts and ends outside.
  const auto poly = plane_box_intersection(v.grid, plane);
  Eigen::Vector2d lo(-1, -1), hi(1, 1);
  if (!poly.empty()) {
    lo = hi = poly.front();
    for (const auto& p : poly) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  SliceGrid g;
  g.width = w;
  g.height = h;
  g.spacing = 1.2 * std::max((hi.x() - lo.x()) / w, (hi.y() - lo.y()) / h);
  g.origin = 0.5 * (lo + hi) - 0.5 * g.spacing * Eigen::Vector2d(w - 1, h - 1);
  return g;
}

}  // namespace

TEST(PlaneSampling, EqualsVolumeSampleOnRandomObliquePlanes) {
  const Volume v = test_volume(37, 29, 23, 7);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  for (int t = 0; t < 20; ++t) {
    const Eigen::Vector3d c = grid_center(v.grid) + 3.0 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const SlicePlane plane(c, Eigen::Vector3d(n01(rng), n01(rng), n01(rng)),
                           Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    const SliceGrid grid = grid_around(v, plane, 97, 71);
    std::vector<float> out(static_cast<size_t>(grid.width) * grid.height, -1.0f);
    sample_plane(v, plane, grid, out.data());
    const Result r = compare(v, plane, grid, out, true);
    EXPECT_GT(r.inside, 1000) << "plane " << t;
    EXPECT_GT(r.outside, 500) << "plane " << t << ": the grid should reach past the volume";
    EXPECT_LT(r.max_error, kTolerance) << "plane " << t;
  }
}

TEST(PlaneSampling, PlanesOnTheFirstAndLastSlicesAreInside) {
  const Volume v = test_volume(12, 9, 7, 3);
  for (int k : {0, 6}) {
    // The image plane k exactly: its points come back from world_to_index a
    // rounding error off the slice; Volume::sample allows 1e-6 voxel.
    const Eigen::Vector3d origin = v.index_to_world(Eigen::Vector3d(5.5, 4, k));
    const Eigen::Vector3d e1 = v.grid.direction.col(0), e2 = v.grid.direction.col(1);
    const SlicePlane plane(origin, e1, e2);
    SliceGrid grid;
    grid.width = 40;
    grid.height = 30;
    grid.spacing = 0.08;  // the grid (3.1 x 2.3 mm) stays within the slice (3.3 x 4.4 mm)
    grid.origin = Eigen::Vector2d(-0.5 * 39 * 0.08, -0.5 * 29 * 0.08);
    std::vector<float> out(static_cast<size_t>(grid.width) * grid.height);
    sample_plane(v, plane, grid, out.data());
    const Result r = compare(v, plane, grid, out, false);
    EXPECT_EQ(r.inside, grid.width * grid.height) << "slice " << k << ": every pixel lies on the slice";
    EXPECT_LT(r.max_error, kTolerance);
  }
}

TEST(PlaneSampling, OneVoxelThickVolume) {
  const Volume v = test_volume(20, 15, 1, 5);
  const Eigen::Vector3d e1 = v.grid.direction.col(0), e2 = v.grid.direction.col(1);
  const SlicePlane plane(v.index_to_world(Eigen::Vector3d(9.5, 7, 0)), (e1 + 0.3 * e2).normalized(), e2);
  const SliceGrid grid = grid_around(v, plane, 50, 40);
  std::vector<float> out(static_cast<size_t>(grid.width) * grid.height);
  sample_plane(v, plane, grid, out.data());
  const Result r = compare(v, plane, grid, out, false);
  EXPECT_GT(r.inside, 400);
  EXPECT_LT(r.max_error, kTolerance);
}

TEST(PlaneSampling, RowsInPiecesEqualTheWhole) {
  const Volume v = test_volume(25, 25, 25, 9);
  const SlicePlane plane(grid_center(v.grid), Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(1, 0.2, 0));
  const SliceGrid grid = grid_around(v, plane, 64, 48);
  std::vector<float> whole(static_cast<size_t>(grid.width) * grid.height), pieces(whole.size(), -7.0f);
  sample_plane(v, plane, grid, whole.data());
  for (int j = 0; j < grid.height; j += 5) sample_plane_rows(v, plane, grid, j, j + 5, pieces.data());
  for (size_t n = 0; n < whole.size(); ++n) {
    if (std::isnan(whole[n])) {
      EXPECT_TRUE(std::isnan(pieces[n])) << n;
    } else {
      EXPECT_EQ(whole[n], pieces[n]) << n;
    }
  }
  // Out-of-range rows are ignored, not written.
  std::vector<float> none(whole.size(), -7.0f);
  sample_plane_rows(v, plane, grid, -5, 0, none.data());
  sample_plane_rows(v, plane, grid, grid.height, grid.height + 3, none.data());
  for (float x : none) EXPECT_EQ(x, -7.0f);
}
