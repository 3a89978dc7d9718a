// Tests of io/label_surface.h: label maps -> watertight world-space surfaces.
#include "io/label_surface.h"
#include "core/synthetic/shapes.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageRegionIteratorWithIndex.h>
#include <itkNiftiImageIO.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("trusmesh_label_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// Writes a ball label (1 inside |x - center| <= radius, world mm) on a grid
/// with the given geometry; returns the voxel count.
long write_ball(const std::string& file, const Eigen::Matrix3d& direction, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& spacing, const itk::Size<3>& size, const Eigen::Vector3d& center,
                double radius) {
  using Image = itk::Image<unsigned char, 3>;
  auto image = Image::New();
  Image::RegionType region;
  region.SetSize(size);
  image->SetRegions(region);
  Image::DirectionType d;
  Image::PointType o;
  Image::SpacingType s;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) d[r][c] = direction(r, c);
    o[r] = origin(r);
    s[r] = spacing(r);
  }
  image->SetDirection(d);
  image->SetOrigin(o);
  image->SetSpacing(s);
  image->Allocate();
  long count = 0;
  itk::ImageRegionIteratorWithIndex<Image> it(image, region);
  for (; !it.IsAtEnd(); ++it) {
    Image::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const Eigen::Vector3d x(p[0], p[1], p[2]);
    const bool in = (x - center).norm() <= radius;
    it.Set(in ? 2 : 0);  // a label value other than 1: label > 0 is what counts
    count += in;
  }
  auto writer = itk::ImageFileWriter<Image>::New();
  writer->SetImageIO(itk::NiftiImageIO::New());
  writer->SetFileName(file);
  writer->SetInput(image);
  writer->Update();
  return count;
}

Eigen::Vector3d volume_centroid(const vspring::TriMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), d = m.V.row(m.F(f, 2));
    const double t = a.dot(b.cross(d)) / 6.0;  // tetrahedron with the origin
    v += t;
    c += t * (a + b + d) / 4.0;
  }
  return c / v;
}

struct BallCase {
  const char* name;
  Eigen::Matrix3d direction;
};

TEST(LabelSurface, SyntheticBallIsWhereItIsInWorld) {
  TempDir tmp;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
  flip(0, 0) = -1;
  flip(1, 1) = -1;  // RAS-like storage (det +1) ...
  Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
  mirror(2, 2) = -1;  // ... and a left-handed grid (det -1)
  const BallCase cases[] = {{"rotated", R}, {"rotated+flipped", R * flip}, {"left-handed", R * mirror}};
  const Eigen::Vector3d spacing(0.8, 0.7, 2.5);
  itk::Size<3> size;
  size[0] = 48;
  size[1] = 50;
  size[2] = 18;
  const Eigen::Vector3d origin(-31.0, 17.5, 52.0);
  const double radius = 12.0;
  for (const BallCase& bc : cases) {
    SCOPED_TRACE(bc.name);
    // ball centre near the middle of the grid, off the voxel lattice
    const Eigen::Vector3d mid_index(23.6, 24.7, 8.8);
    const Eigen::Vector3d center = origin + bc.direction * spacing.cwiseProduct(mid_index);
    const std::string file = (tmp.path / (std::string("ball_") + std::to_string(&bc - cases) + ".nii.gz")).string();
    const long count = write_ball(file, bc.direction, origin, spacing, size, center, radius);
    ASSERT_GT(count, 1000);
    // NIfTI stores the spacing as float
    EXPECT_NEAR(trusmesh::io::label_volume_mm3(file), static_cast<double>(count) * spacing.prod(), 1e-6 * static_cast<double>(count));

    const vspring::TriMesh mesh = trusmesh::io::label_surface(file);
    const vspring::MeshStats s = vspring::mesh_stats(mesh);
    EXPECT_TRUE(s.watertight());
    EXPECT_EQ(s.euler, 2);
    const Eigen::Vector3d c = volume_centroid(mesh);
    double mean_r = 0;
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) mean_r += (mesh.V.row(i).transpose() - center).norm();
    mean_r /= static_cast<double>(mesh.V.rows());
    const double vol_r = std::cbrt(3.0 * s.signed_volume_mm3 / (4.0 * kPi));
    std::printf("%s: centre off by %.3f mm, mean radius %.3f mm, volume radius %.3f mm (true %.1f)\n", bc.name,
                (c - center).norm(), mean_r, vol_r, radius);
    EXPECT_LT((c - center).norm(), 0.5);
    EXPECT_NEAR(mean_r, radius, 0.5);
    EXPECT_NEAR(vol_r, radius, 0.5);
  }
}

TEST(LabelSurface, LabelTouchingTheBorderIsClosed) {
  TempDir tmp;
  itk::Size<3> size;
  size[0] = 30;
  size[1] = 30;
  size[2] = 8;
  const Eigen::Vector3d spacing(1.0, 1.0, 3.0);
  // the ball is cut by the first slice and by the x = 0 column
  const std::string file = (tmp.path / "edge.nii.gz").string();
  write_ball(file, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), spacing, size, Eigen::Vector3d(3, 15, 4), 9.0);
  const vspring::TriMesh mesh = trusmesh::io::label_surface(file);
  const vspring::MeshStats s = vspring::mesh_stats(mesh);
  EXPECT_TRUE(s.watertight());
  EXPECT_EQ(s.euler, 2);
}

TEST(LabelSurface, Errors) {
  TempDir tmp;
  const std::string missing = (tmp.path / "none.nii.gz").string();
  try {
    trusmesh::io::label_surface(missing);
    FAIL() << "no exception";
  } catch (const trusmesh::io::FileError& e) {
    EXPECT_EQ(e.path(), missing);
  }
  const std::string junk = (tmp.path / "junk.nii.gz").string();
  std::ofstream(junk) << "this is not an image";
  EXPECT_THROW(trusmesh::io::label_surface(junk), trusmesh::io::FileError);
  EXPECT_THROW(trusmesh::io::label_volume_mm3(junk), trusmesh::io::FileError);
  // an empty label
  itk::Size<3> size;
  size.Fill(10);
  const std::string empty = (tmp.path / "empty.nii.gz").string();
  write_ball(empty, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), size,
             Eigen::Vector3d(100, 100, 100), 1.0);
  EXPECT_THROW(trusmesh::io::label_surface(empty), trusmesh::io::FileError);
  EXPECT_THROW(trusmesh::io::label_surface(junk, -1.0), trusmesh::io::FileError);
}

TEST(LabelSurface, MsdProstateGlands) {
  const fs::path dir = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no shared data at " << dir.string() << " (the MSD prostate labels)";
  const char* names[] = {"prostate_00", "prostate_01", "prostate_02", "prostate_04",
                         "prostate_06", "prostate_13", "prostate_14", "prostate_17"};
  int found = 0;
  for (const char* name : names) {
    const std::string file = (dir / (std::string(name) + ".nii.gz")).string();
    if (!fs::exists(file)) {
      std::printf("%s: missing, skipped\n", file.c_str());
      continue;
    }
    ++found;
    SCOPED_TRACE(name);
    const auto t0 = std::chrono::steady_clock::now();
    const vspring::TriMesh mesh = trusmesh::io::label_surface(file);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const vspring::MeshStats s = vspring::mesh_stats(mesh);
    const double voxel_ml = trusmesh::io::label_volume_mm3(file) / 1000.0;
    const Eigen::RowVector3d ext = mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff();
    std::printf("%s: surface %.2f mL (voxels %.2f mL, %+.1f %%), %d vertices, %d triangles, "
                "extent %.0f x %.0f x %.0f mm, Euler %d, %s, %.0f ms\n",
                name, s.volume_ml(), voxel_ml, 100.0 * (s.volume_ml() / voxel_ml - 1.0), s.vertices, s.faces, ext(0),
                ext(1), ext(2), s.euler, s.watertight() ? "watertight" : "NOT watertight", ms);
    EXPECT_TRUE(s.watertight());
    EXPECT_EQ(s.euler, 2);
    EXPECT_EQ(s.boundary_edges, 0);
    EXPECT_EQ(s.nonmanifold_edges, 0);
    EXPECT_NEAR(s.volume_ml(), voxel_ml, 0.10 * voxel_ml);
  }
  if (found == 0) GTEST_SKIP() << "no prostate_NN.nii.gz in " << dir.string();
}

TEST(LabelSurface, GlandCanBeCutIntoContours) {
  const fs::path file = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels" / "prostate_13.nii.gz";
  if (!fs::exists(file)) GTEST_SKIP() << "no shared data: " << file.string();
  const vspring::TriMesh gland = trusmesh::io::label_surface(file.string());
  for (trusmesh::Scheme scheme :
       {trusmesh::Scheme::ParallelFull, trusmesh::Scheme::ObliqueFull, trusmesh::Scheme::ObliquePartial}) {
    trusmesh::SampleOptions o;
    o.scheme = scheme;
    o.count = 15;
    const auto contours = trusmesh::sample_contours(gland, o);
    EXPECT_GE(contours.size(), 15u);
    for (const auto& c : contours) {
      ASSERT_GE(c.points.size(), 3u);
      for (const auto& p : c.points) ASSERT_LT(std::abs((p - c.plane->origin).dot(c.plane->normal)), 1e-9);
    }
  }
}

}  // namespace
