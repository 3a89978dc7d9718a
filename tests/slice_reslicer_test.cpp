// The studio's reslicer (app/studio/views/slice_reslicer.h), both engines (its own
// row sampler on VTK's thread pool, and vtkImageReslice fed in index space):
// every output pixel equals Volume::sample at the world point of that pixel,
// on random oblique planes of a volume whose direction matrix is not the
// identity, with anisotropic spacing and a non-zero origin; and the two
// engines agree with each other. VTK only: runs headless.
#include "app/studio/views/slice_reslicer.h"

#include <gtest/gtest.h>
#include <vtkImageData.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

using namespace trusmesh;
using trusmesh::studio::SliceReslicer;
using Engine = trusmesh::studio::SliceReslicer::Engine;

namespace {

std::shared_ptr<Volume> test_volume(int nx, int ny, int nz, unsigned seed) {
  auto v = std::make_shared<Volume>();
  v->grid.origin = Eigen::Vector3d(-14.25, 7.5, 31.0);
  v->grid.direction = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix();
  v->grid.spacing = Eigen::Vector3d(0.45, 0.6, 0.8);
  v->grid.size = {nx, ny, nz};
  v->data.resize(static_cast<size_t>(v->grid.count()));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-30, 30);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        v->data[static_cast<size_t>(v->grid.index(i, j, k))] =
            100 + 60 * std::sin(0.3f * i) * std::cos(0.2f * j) + 2.0f * k + noise(rng);
  return v;
}

SlicePlane random_plane(const Volume& v, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  const Eigen::Vector3d c = grid_center(v.grid);
  return SlicePlane(c + Eigen::Vector3d(n01(rng), n01(rng), n01(rng)), Eigen::Vector3d(n01(rng), n01(rng), n01(rng)),
                    Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
}

// Index coordinates closer than this to the voxel-centre box's faces are
// skipped: there inside/outside is decided by rounding.
bool near_border(const Volume& v, const Eigen::Vector3d& world, double band = 1e-6) {
  const Eigen::Vector3d c = v.world_to_index(world);
  for (int a = 0; a < 3; ++a)
    if (std::abs(c[a]) < band || std::abs(c[a] - (v.grid.size[a] - 1)) < band) return true;
  return false;
}

struct Compared {
  int inside = 0, outside = 0;
  double max_error = 0;
};

Compared compare(const Volume& v, const SlicePlane& plane, const SliceGrid& grid, const float* values) {
  Compared r;
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      const Eigen::Vector3d w = plane.to_world(grid.point(i, j));
      if (near_border(v, w)) continue;
      const float expected = v.sample(w, std::numeric_limits<float>::quiet_NaN());
      const float got = values[static_cast<size_t>(j) * grid.width + i];
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(got)) << "pixel (" << i << ", " << j << ") outside the volume shows " << got;
        ++r.outside;
      } else {
        EXPECT_FALSE(std::isnan(got)) << "pixel (" << i << ", " << j << ") inside the volume is NaN";
        r.max_error = std::max(r.max_error, static_cast<double>(std::abs(got - expected)));
        ++r.inside;
      }
    }
  return r;
}

class SliceReslicerEngines : public ::testing::TestWithParam<Engine> {};

}  // namespace

TEST_P(SliceReslicerEngines, MatchesVolumeSampleOnRandomObliquePlanes) {
  auto v = test_volume(41, 37, 29, 1);
  SliceReslicer r(GetParam());
  r.set_volume(v);
  std::mt19937 rng(5);
  for (int t = 0; t < 12; ++t) {
    const SlicePlane plane = random_plane(*v, rng);
    SliceGrid grid;
    grid.width = 83;
    grid.height = 61;
    grid.spacing = 0.37;
    grid.origin = Eigen::Vector2d(-15.2, -11.1);
    vtkImageData* out = r.reslice(plane, grid);
    ASSERT_NE(out, nullptr);
    const Compared c = compare(*v, plane, grid, r.values());
    EXPECT_GT(c.inside, 1000) << "plane " << t << " should cut the volume";
    EXPECT_LT(c.max_error, 1e-3) << "plane " << t;  // samples are ~100: float rounding only
  }
}

TEST_P(SliceReslicerEngines, MatchesOnTheImagePlanesToo) {
  auto v = test_volume(30, 20, 10, 2);
  SliceReslicer r(GetParam());
  r.set_volume(v);
  for (Orientation o : {Orientation::Axial, Orientation::Sagittal, Orientation::Coronal}) {
    // Half a voxel off the centre so that no sample falls on a voxel face.
    SlicePlane plane = image_plane(v->grid, o, grid_center(v->grid));
    plane.translate_along_normal(0.37 * voxel_step(v->grid, plane.normal()));
    SliceGrid grid;
    grid.width = 50;
    grid.height = 40;
    grid.spacing = 0.31;
    grid.origin = Eigen::Vector2d(-7.7, -6.1);
    r.reslice(plane, grid);
    const Compared c = compare(*v, plane, grid, r.values());
    EXPECT_GT(c.inside, 100) << orientation_name(o);
    EXPECT_LT(c.max_error, 1e-3) << orientation_name(o);
  }
}

TEST_P(SliceReslicerEngines, OutputGeometryIsThePlaneGrid) {
  auto v = test_volume(10, 10, 10, 3);
  SliceReslicer r(GetParam());
  r.set_volume(v);
  SliceGrid grid;
  grid.width = 7;
  grid.height = 5;
  grid.spacing = 0.25;
  grid.origin = Eigen::Vector2d(1.5, -2.0);
  vtkImageData* out = r.reslice(SlicePlane(), grid);
  double origin[3], spacing[3];
  int ext[6];
  out->GetOrigin(origin);
  out->GetSpacing(spacing);
  out->GetExtent(ext);
  EXPECT_DOUBLE_EQ(origin[0], 1.5);
  EXPECT_DOUBLE_EQ(origin[1], -2.0);
  EXPECT_DOUBLE_EQ(spacing[0], 0.25);
  EXPECT_EQ(ext[1], 6);
  EXPECT_EQ(ext[3], 4);
  EXPECT_EQ(ext[5], 0);
  r.set_volume(nullptr);
  EXPECT_EQ(r.reslice(SlicePlane(), grid), nullptr);
}

INSTANTIATE_TEST_SUITE_P(Engines, SliceReslicerEngines, ::testing::Values(Engine::Rows, Engine::VtkImageReslice),
                         [](const ::testing::TestParamInfo<Engine>& i) {
                           return i.param == Engine::Rows ? std::string("Rows") : std::string("VtkImageReslice");
                         });

// The row sampler against vtkImageReslice itself, pixel by pixel, on a
// screen-sized grid that reaches past the volume (rows start and end outside),
// and after the grid changes size (the output is reallocated).
TEST(SliceReslicer, RowEngineEqualsVtkImageReslice) {
  auto v = test_volume(64, 48, 40, 4);
  SliceReslicer rows(Engine::Rows), vtk(Engine::VtkImageReslice);
  rows.set_volume(v);
  vtk.set_volume(v);
  std::mt19937 rng(17);
  for (int t = 0; t < 8; ++t) {
    const SlicePlane plane = random_plane(*v, rng);
    SliceGrid grid;
    grid.width = 300 + 37 * t;
    grid.height = 200 + 23 * t;
    grid.spacing = 0.15;
    grid.origin = -0.5 * grid.spacing * Eigen::Vector2d(grid.width, grid.height);
    rows.reslice(plane, grid);
    vtk.reslice(plane, grid);
    const float* a = rows.values();
    const float* b = vtk.values();
    int both = 0, differ = 0;
    double max_error = 0;
    for (int j = 0; j < grid.height; ++j)
      for (int i = 0; i < grid.width; ++i) {
        const size_t n = static_cast<size_t>(j) * grid.width + i;
        if (std::isnan(a[n]) != std::isnan(b[n])) {
          // Allowed only on the box's faces: Volume::sample (and so the row
          // engine) lets points 1e-6 voxel outside in, vtkImageReslice's
          // interpolator 2^-17 (7.6e-6) voxel.
          if (!near_border(*v, plane.to_world(grid.point(i, j)), 1e-5)) ++differ;
          continue;
        }
        if (std::isnan(a[n])) continue;
        ++both;
        max_error = std::max(max_error, static_cast<double>(std::abs(a[n] - b[n])));
      }
    EXPECT_GT(both, 5000) << "plane " << t;
    EXPECT_EQ(differ, 0) << "plane " << t << ": inside/outside differs off the faces";
    EXPECT_LT(max_error, 1e-3) << "plane " << t;
  }
}
