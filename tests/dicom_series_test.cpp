// Tests of io/dicom_series.h: DICOM series written here with ITK's
// GDCMImageIO (one file per slice, in an order unrelated to their
// positions) from a volume with an oblique direction, read back with their
// geometry and values; a folder of two series; and what is not one 3D volume
// (a missing slice, a single frame, a localiser, two slices at one position,
// an empty folder), each refused with its reason.
#include "core/geometry/volume.h"
#include "io/dicom_series.h"
#include "io/image_io.h"
#include "support/cli_run.h"

#include <gtest/gtest.h>
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaDataObject.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using trusmesh::Volume;
using trusmesh::io::FileError;

namespace {

struct Geometry {
  int nx = 24, ny = 20, nz = 12;
  Eigen::Vector3d spacing{0.4, 0.5, 1.25};
  Eigen::Vector3d origin{-12.5, 30.25, 7.0};
  Eigen::Matrix3d direction = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
};

short value_at(int i, int j, int k) { return static_cast<short>((i * 37 + j * 11 + k * 101) % 3000 - 1000); }

struct SeriesOptions {
  std::string description = "TRUS 3D";
  std::string prefix = "slice";
  std::vector<int> skip;           ///< slices not written (a missing slice)
  std::string image_type;          ///< (0008,0008), e.g. "ORIGINAL\\PRIMARY\\LOCALIZER"
  int duplicate = -1;              ///< write this slice twice (two files at one position)
};

/// Writes slices k = 0..nz-1 of `g` as one DICOM file each (one series: the
/// same GDCMImageIO keeps its Series Instance UID), file names in a shuffled
/// order so that only the positions can sort them.
void write_series(const fs::path& dir, const Geometry& g, const SeriesOptions& o = {}) {
  fs::create_directories(dir);
  using Image = itk::Image<short, 3>;
  auto gio = itk::GDCMImageIO::New();
  std::vector<int> order(g.nz);
  for (int k = 0; k < g.nz; ++k) order[k] = k;
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  std::vector<int> ks;
  for (int k = 0; k < g.nz; ++k)
    if (std::find(o.skip.begin(), o.skip.end(), k) == o.skip.end()) ks.push_back(k);
  if (o.duplicate >= 0) ks.push_back(o.duplicate);
  for (size_t n = 0; n < ks.size(); ++n) {
    const int k = ks[n];
    auto image = Image::New();
    Image::RegionType region;
    region.SetSize({static_cast<itk::SizeValueType>(g.nx), static_cast<itk::SizeValueType>(g.ny), 1});
    image->SetRegions(region);
    Image::PointType origin;
    Image::SpacingType spacing;
    Image::DirectionType direction;
    const Eigen::Vector3d o3 = g.origin + g.direction.col(2) * (g.spacing(2) * k);
    for (int d = 0; d < 3; ++d) {
      origin[d] = o3(d);
      spacing[d] = g.spacing(d);
      for (int c = 0; c < 3; ++c) direction[d][c] = g.direction(d, c);
    }
    image->SetOrigin(origin);
    image->SetSpacing(spacing);
    image->SetDirection(direction);
    image->Allocate();
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) image->SetPixel({i, j, 0}, value_at(i, j, k));
    itk::MetaDataDictionary& dict = image->GetMetaDataDictionary();
    itk::EncapsulateMetaData<std::string>(dict, "0008|103e", o.description);
    itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "MR");  // MR Image Storage has the Image Plane module (US has none)
    itk::EncapsulateMetaData<std::string>(dict, "0020|0013", std::to_string(n + 1));
    if (!o.image_type.empty()) itk::EncapsulateMetaData<std::string>(dict, "0008|0008", o.image_type);
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetImageIO(gio);
    writer->SetInput(image);
    char name[64];
    std::snprintf(name, sizeof name, "%s%03d.dcm", o.prefix.c_str(), order[n % order.size()] + (n >= order.size() ? 100 : 0));
    writer->SetFileName((dir / name).string());
    writer->Update();
  }
}

class Dicom : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("trusmesh_dicom_test_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!std::getenv("TRUSMESH_KEEP_TEST_FILES")) fs::remove_all(dir);  // set it to look at the written series
  }

  /// The problem read_image reports for `path` (fails the test if it reads).
  std::string problem(const std::string& path) {
    try {
      trusmesh::io::read_image(path);
    } catch (const FileError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      return e.what();
    }
    ADD_FAILURE() << path << " was read";
    return "";
  }
};

}  // namespace

TEST_F(Dicom, ObliqueSeriesRoundTripsGeometryAndValues) {
  const Geometry g;
  write_series(dir / "ct", g);
  const Volume v = trusmesh::io::read_image((dir / "ct").string());
  ASSERT_EQ(v.grid.size[0], g.nx);
  ASSERT_EQ(v.grid.size[1], g.ny);
  ASSERT_EQ(v.grid.size[2], g.nz);
  EXPECT_LT((v.grid.spacing - g.spacing).norm(), 1e-6) << v.grid.spacing.transpose();
  EXPECT_LT((v.grid.origin - g.origin).norm(), 1e-5) << v.grid.origin.transpose();
  EXPECT_LT((v.grid.direction - g.direction).cwiseAbs().maxCoeff(), 1e-5) << v.grid.direction;
  EXPECT_EQ(v.file_type, trusmesh::PixelType::Int16);
  long wrong = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) wrong += v.at(i, j, k) != value_at(i, j, k);
  EXPECT_EQ(wrong, 0);
  ASSERT_FALSE(v.notes.empty());
  EXPECT_NE(v.notes[0].find("DICOM series"), std::string::npos) << v.notes[0];

  const auto list = trusmesh::io::list_dicom_series((dir / "ct").string());
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].files, g.nz);
  EXPECT_EQ(list[0].columns, g.nx);
  EXPECT_EQ(list[0].rows, g.ny);
  EXPECT_EQ(list[0].description, "TRUS 3D");
  EXPECT_EQ(list[0].modality, "MR");
  // Chosen by UID, the same volume.
  const Volume by_uid = trusmesh::io::read_image((dir / "ct").string() + "#" + list[0].uid);
  EXPECT_EQ(by_uid.data, v.data);
}

TEST_F(Dicom, LeftHandedAndAxisAlignedDirections) {
  Geometry g;
  g.direction = Eigen::Matrix3d::Identity();
  g.direction.col(2) *= -1;  // k towards the feet: slices still sorted along the normal i x j
  write_series(dir / "s", g);
  const Volume v = trusmesh::io::read_image((dir / "s").string());
  // DICOM has no handedness: k is the normal i x j, so the stack comes back
  // reversed, the origin at the other end, the same voxels in world space.
  EXPECT_LT((v.grid.direction.col(2) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-6);
  const Eigen::Vector3d last = g.origin + g.direction.col(2) * g.spacing(2) * (g.nz - 1);
  EXPECT_LT((v.grid.origin - last).norm(), 1e-5);
  EXPECT_EQ(v.at(3, 4, 0), value_at(3, 4, g.nz - 1));
  EXPECT_EQ(v.at(3, 4, g.nz - 1), value_at(3, 4, 0));
}

TEST_F(Dicom, TwoSeriesAreListedAndOneIsChosen) {
  Geometry a, b;
  b.nx = 16;
  b.ny = 16;
  b.nz = 5;
  write_series(dir, a, {"first", "a", {}, "", -1});
  write_series(dir, b, {"second", "b", {}, "", -1});
  const auto list = trusmesh::io::list_dicom_series(dir.string());
  ASSERT_EQ(list.size(), 2u);
  const std::string msg = problem(dir.string());
  EXPECT_NE(msg.find("holds 2 DICOM series"), std::string::npos) << msg;
  EXPECT_NE(msg.find("#SERIES_UID"), std::string::npos) << msg;
  for (const auto& s : list) EXPECT_NE(msg.find(s.uid), std::string::npos) << msg;
  for (const auto& s : list) {
    const Volume v = trusmesh::io::read_image(dir.string() + "#" + s.uid);
    EXPECT_EQ(v.grid.size[2], s.description == "first" ? a.nz : b.nz);
    EXPECT_EQ(v.grid.size[0], s.columns);
  }
  const std::string unknown = problem(dir.string() + "#1.2.3.4");
  EXPECT_NE(unknown.find("no DICOM series with UID 1.2.3.4"), std::string::npos) << unknown;
}

TEST_F(Dicom, MissingSliceIsInconsistentSpacing) {
  write_series(dir, Geometry{}, {"gap", "s", {5}, "", -1});
  const std::string msg = problem(dir.string());
  EXPECT_NE(msg.find("inconsistent slice spacing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.25 to 2.5 mm"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing slice"), std::string::npos) << msg;
}

TEST_F(Dicom, WhatIsNotOneVolumeIsRefused) {
  Geometry one;
  one.nz = 1;
  write_series(dir / "single", one);
  EXPECT_NE(problem((dir / "single").string()).find("single 2D frame"), std::string::npos);

  write_series(dir / "scout", Geometry{}, {"scout", "s", {}, "ORIGINAL\\PRIMARY\\LOCALIZER"});
  const std::string scout = problem((dir / "scout").string());
  EXPECT_NE(scout.find("localiser"), std::string::npos) << scout;

  write_series(dir / "twice", Geometry{}, {"twice", "s", {}, "", 4});
  const std::string twice = problem((dir / "twice").string());
  EXPECT_NE(twice.find("same position"), std::string::npos) << twice;

  const std::string file = problem((dir / "single" / "slice000.dcm").string());
  EXPECT_NE(file.find("a single DICOM file; a DICOM series is read from its folder"), std::string::npos) << file;

  fs::create_directories(dir / "empty");
  std::ofstream(dir / "empty" / "notes.txt") << std::string(500, 'x');
  const std::string empty = problem((dir / "empty").string());
  EXPECT_NE(empty.find("is a folder without DICOM images"), std::string::npos) << empty;
}

TEST_F(Dicom, ProgressAndCancellation) {
  write_series(dir, Geometry{});
  std::vector<double> seen;
  trusmesh::io::read_image(dir.string(), [&](double f) {
    seen.push_back(f);
    return true;
  });
  ASSERT_GE(seen.size(), 12u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
  int calls = 0;
  const std::string msg = [&] {
    try {
      trusmesh::io::read_image(dir.string(), [&](double) { return ++calls < 5; });
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  }();
  EXPECT_EQ(msg, dir.string() + ": cancelled");
}

// `trusmesh info DIR`: the series of a folder; DIR#UID: that volume; a bad
// series: exit 2, one line naming the folder.
TEST_F(Dicom, InfoListsTheSeries) {
  auto run = [&](const std::string& args, std::string* out, std::string* err) {
    const trusmesh::testing::CliResult r = trusmesh::testing::run_trusmesh(args, dir);  // tests/support/cli_run.h
    *out = r.out;
    *err = r.err;
    return r.code;
  };
  Geometry a, b;
  b.nz = 4;
  write_series(dir / "two", a, {"first", "a", {}, "", -1});
  write_series(dir / "two", b, {"second", "b", {}, "", -1});
  const auto list = trusmesh::io::list_dicom_series((dir / "two").string());
  std::string out, err;
  ASSERT_EQ(run("info " + (dir / "two").string(), &out, &err), 0) << err;
  EXPECT_NE(out.find("2 series"), std::string::npos) << out;
  for (const auto& s : list) EXPECT_NE(out.find("series:     " + s.uid), std::string::npos) << out;
  EXPECT_NE(out.find("\"first\""), std::string::npos) << out;
  ASSERT_EQ(run("info --json " + (dir / "two").string() + "#" + list[0].uid, &out, &err), 0) << err;
  EXPECT_NE(out.find("\"format\": \"DICOM\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"dims\": [\n    24,\n    20,\n    " + std::to_string(list[0].slices)), std::string::npos) << out;
  write_series(dir / "gap", a, {"gap", "s", {3}, "", -1});
  EXPECT_EQ(run("info " + (dir / "gap").string(), &out, &err), 2);
  EXPECT_EQ(err.rfind("error: " + (dir / "gap").string() + ": ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(out, "");
}
