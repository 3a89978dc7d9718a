// Tests of io/image_io.h: round trips in every format and pixel type with an
// oblique (also left-handed) direction, hand-written headers for what the
// writer never produces (detached data, RGB, 2D, 4D, lying headers), every
// way a file can be wrong, atomic writes, and the real volumes in
// ../shared/data where present.
#include "io/image_io.h"
#include "support/files.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using trusmesh::PixelType;
using trusmesh::Volume;
using trusmesh::VoxelGrid;
using trusmesh::io::FileError;
using trusmesh::io::read_image;
using trusmesh::io::write_image;
using trusmesh::io::write_label;

// A fresh folder per test.
class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    dir_ = fs::temp_directory_path() / ("trusmesh_image_io_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(++counter));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  /// Files in the folder (to check that no temporary is left behind).
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

std::string bytes_of(const std::string& path) { return trusmesh::testing::slurp(path); }
using trusmesh::testing::put_bytes;

template <typename T>
std::string raw_of(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

/// A rotation by 0.7 rad about the skew axis (1, 2, 3); with the third column
/// negated for a left-handed frame (determinant -1).
Eigen::Matrix3d oblique(bool left_handed) {
  Eigen::Matrix3d d = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  if (left_handed) d.col(2) *= -1.0;
  return d;
}

VoxelGrid oblique_grid(bool left_handed, std::array<int, 3> size = {7, 5, 4}) {
  VoxelGrid g;
  g.size = size;
  g.direction = oblique(left_handed);
  g.origin = Eigen::Vector3d(-12.345678901234, 40.1, 7.3);
  g.spacing = Eigen::Vector3d(0.3, 0.45, 1.7);
  return g;
}

/// Samples exactly representable in `t` (and in float), covering the type's
/// range including both ends.
Volume test_volume(PixelType t, const VoxelGrid& g) {
  Volume v;
  v.grid = g;
  v.data.resize(static_cast<size_t>(g.count()));
  double lo = 0, hi = 0;
  switch (t) {
    case PixelType::UInt8: lo = 0, hi = 255; break;
    case PixelType::Int8: lo = -128, hi = 127; break;
    case PixelType::UInt16: lo = 0, hi = 65535; break;
    case PixelType::Int16: lo = -32768, hi = 32767; break;
    case PixelType::UInt32: lo = 0, hi = 16777216; break;
    case PixelType::Int32: lo = -16777216, hi = 16777216; break;
    case PixelType::Float32:
    case PixelType::Float64: lo = -1e6, hi = 1e6; break;
  }
  const bool integer = t != PixelType::Float32 && t != PixelType::Float64;
  for (size_t n = 0; n < v.data.size(); ++n) {
    const double f = 0.5 + 0.5 * std::sin(1.7 * static_cast<double>(n) + 0.3);
    double x = lo + (hi - lo) * f;
    if (integer) x = std::round(x);
    v.data[n] = static_cast<float>(x);
  }
  v.data[0] = static_cast<float>(lo);
  v.data[1] = static_cast<float>(hi);
  return v;
}

std::string format_tag(const std::string& ext) {
  std::string s = ext.substr(1);
  for (char& c : s)
    if (c == '.') c = '_';
  return s;
}

/// What the formats achieve for the geometry: MetaImage and NRRD write 17
/// significant digits (exact up to the last bit of a double); NIfTI stores
/// float32 (quaternion + offset in qform, float32 sform rows), so about 1e-7
/// relative. The NIfTI tolerances below are the measured error times ~5.
struct GeometryTolerance {
  double direction, origin_mm, spacing_mm;
};
GeometryTolerance tolerance_for(const std::string& ext) {
  if (ext == ".nii" || ext == ".nii.gz") return {1e-6, 2e-5, 1e-6};
  return {1e-9, 1e-9, 1e-9};
}

void expect_geometry(const VoxelGrid& got, const VoxelGrid& want, const GeometryTolerance& tol,
                     const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(got.size, want.size);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(got.spacing(d), want.spacing(d), tol.spacing_mm) << "spacing " << d;
    EXPECT_NEAR(got.origin(d), want.origin(d), tol.origin_mm) << "origin " << d;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.direction(d, c), want.direction(d, c), tol.direction) << d << "," << c;
  }
}

/// sample() at index_to_world(i, j, k) is the voxel itself, and halfway
/// between two voxels along i it is their mean.
void expect_sampling_consistent(const Volume& v) {
  double scale = 1;
  for (float x : v.data) scale = std::max(scale, static_cast<double>(std::abs(x)));
  const double tol = 1e-6 * scale;
  for (int k = 0; k < v.grid.size[2]; ++k)
    for (int j = 0; j < v.grid.size[1]; ++j)
      for (int i = 0; i < v.grid.size[0]; ++i) {
        const Eigen::Vector3d w = v.index_to_world(Eigen::Vector3d(i, j, k));
        EXPECT_NEAR(v.grid.world(i, j, k).x(), w.x(), 1e-12);
        ASSERT_NEAR(v.sample(w, -999.0f), v.at(i, j, k), tol) << i << " " << j << " " << k;
        ASSERT_LT((v.world_to_index(w) - Eigen::Vector3d(i, j, k)).norm(), 1e-9);
        if (i + 1 < v.grid.size[0]) {
          const double mid = 0.5 * (static_cast<double>(v.at(i, j, k)) + v.at(i + 1, j, k));
          ASSERT_NEAR(v.sample(v.index_to_world(Eigen::Vector3d(i + 0.5, j, k))), mid, tol);
        }
      }
  // Outside the grid: the `outside` value.
  EXPECT_EQ(v.sample(v.index_to_world(Eigen::Vector3d(-0.5, 0, 0)), -7.0f), -7.0f);
  EXPECT_EQ(v.sample(v.index_to_world(Eigen::Vector3d(0, 0, v.grid.size[2] - 0.5)), -7.0f), -7.0f);
}

// --- round trips -------------------------------------------------------------

using RoundTripParam = std::tuple<std::string, PixelType, bool>;
class ImageRoundTrip : public ImageIo, public ::testing::WithParamInterface<RoundTripParam> {};

TEST_P(ImageRoundTrip, GeometryAndSamplesSurvive) {
  const auto [ext, type, left] = GetParam();
  const Volume v = test_volume(type, oblique_grid(left));
  ASSERT_NEAR(v.grid.direction.determinant(), left ? -1.0 : 1.0, 1e-12);
  const std::string file = path(std::string("image") + ext);
  write_image(file, v, type);
  EXPECT_EQ(listing(), std::vector<std::string>{fs::path(file).filename().string()}) << "a temporary was left";
  const Volume r = read_image(file);
  expect_geometry(r.grid, v.grid, tolerance_for(ext), file);
  EXPECT_EQ(r.file_type, type);
  EXPECT_EQ(r.file_components, 1);
  ASSERT_EQ(r.data.size(), v.data.size());
  for (size_t n = 0; n < v.data.size(); ++n) ASSERT_EQ(r.data[n], v.data[n]) << "sample " << n;
  for (const std::string& note : r.notes) EXPECT_EQ(note.find("luminance"), std::string::npos) << note;
  expect_sampling_consistent(r);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormatsAndTypes, ImageRoundTrip,
    ::testing::Combine(::testing::Values(".mha", ".nrrd", ".nii", ".nii.gz"),
                       ::testing::Values(PixelType::UInt8, PixelType::Int8, PixelType::UInt16, PixelType::Int16,
                                         PixelType::UInt32, PixelType::Int32, PixelType::Float32,
                                         PixelType::Float64),
                       ::testing::Bool()),
    [](const ::testing::TestParamInfo<RoundTripParam>& info) {
      return format_tag(std::get<0>(info.param)) + "_" + trusmesh::pixel_type_name(std::get<1>(info.param)) +
             (std::get<2>(info.param) ? "_left" : "_right");
    });

/// The NIfTI error actually achieved (printed, for docs/formats.md), and that
/// a left-handed direction keeps its handedness.
TEST_F(ImageIo, NiftiGeometryPrecisionIsFloat32) {
  for (bool left : {false, true}) {
    const Volume v = test_volume(PixelType::Int16, oblique_grid(left));
    const std::string file = path("p.nii.gz");
    write_image(file, v, PixelType::Int16);
    const Volume r = read_image(file);
    const double ed = (r.grid.direction - v.grid.direction).cwiseAbs().maxCoeff();
    const double eo = (r.grid.origin - v.grid.origin).cwiseAbs().maxCoeff();
    const double es = (r.grid.spacing - v.grid.spacing).cwiseAbs().maxCoeff();
    std::printf("NIfTI %s-handed: direction error %.2e, origin error %.2e mm, spacing error %.2e mm\n",
                left ? "left" : "right", ed, eo, es);
    EXPECT_GT(r.grid.direction.determinant() * v.grid.direction.determinant(), 0.0);
    EXPECT_LT(ed, 1e-6);
    EXPECT_LT(eo, 2e-5);
    EXPECT_LT(es, 1e-6);
  }
}

TEST_F(ImageIo, IntegerTypesRoundAndClamp) {
  Volume v;
  v.grid.size = {8, 1, 1};
  v.data = {300.6f, -5.0f, 2.5f, -2.5f, 1.49f, std::numeric_limits<float>::quiet_NaN(), 1e10f, -1e10f};
  const std::string f8 = path("u8.mha"), s8 = path("s8.nrrd"), s32 = path("s32.nii");
  write_image(f8, v, PixelType::UInt8);
  write_image(s8, v, PixelType::Int8);
  write_image(s32, v, PixelType::Int32);
  EXPECT_EQ(read_image(f8).data, (std::vector<float>{255, 0, 3, 0, 1, 0, 255, 0}));
  EXPECT_EQ(read_image(s8).data, (std::vector<float>{127, -5, 3, -3, 1, 0, 127, -128}));
  EXPECT_EQ(read_image(s32).data,
            (std::vector<float>{301, -5, 3, -3, 1, 0, 2147483647.0f, -2147483648.0f}));
}

TEST_F(ImageIo, LabelRoundTrip) {
  const VoxelGrid g = oblique_grid(true, {6, 5, 3});
  std::vector<std::uint8_t> labels(static_cast<size_t>(g.count()));
  for (size_t n = 0; n < labels.size(); ++n) labels[n] = (n * 7) % 3 == 0;
  for (const char* ext : {".mha", ".nrrd", ".nii.gz"}) {
    const std::string file = path(std::string("label") + ext);
    write_label(file, g, labels);
    const Volume r = read_image(file);
    expect_geometry(r.grid, g, tolerance_for(ext), file);
    EXPECT_EQ(r.file_type, PixelType::UInt8);
    for (size_t n = 0; n < labels.size(); ++n) ASSERT_EQ(r.data[n], labels[n]);
  }
  EXPECT_THROW(write_label(path("short.mha"), g, std::vector<std::uint8_t>(5)), FileError);
}

TEST_F(ImageIo, WritersCompress) {
  // A smooth 64^3 uint16 volume compresses well below its raw 512 KiB.
  Volume v;
  v.grid.size = {64, 64, 64};
  v.data.resize(static_cast<size_t>(v.grid.count()));
  for (int k = 0, n = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i, ++n) v.data[static_cast<size_t>(n)] = static_cast<float>((i + j + k) / 4);
  const double raw = 64.0 * 64 * 64 * 2;
  for (const char* ext : {".mha", ".nrrd", ".nii.gz"}) {
    const std::string file = path(std::string("c") + ext);
    write_image(file, v, PixelType::UInt16);
    EXPECT_LT(static_cast<double>(fs::file_size(file)), 0.25 * raw) << file;
    EXPECT_EQ(read_image(file).data, v.data) << file;
  }
  EXPECT_NE(bytes_of(path("c.mha")).find("CompressedData = True"), std::string::npos);
  EXPECT_NE(bytes_of(path("c.nrrd")).find("encoding: gzip"), std::string::npos);
  EXPECT_EQ(bytes_of(path("c.nii.gz")).substr(0, 2), std::string("\x1f\x8b"));
  // .nii is not compressed: header + raw data.
  write_image(path("c.nii"), v, PixelType::UInt16);
  EXPECT_GE(static_cast<double>(fs::file_size(path("c.nii"))), raw + 348);
}

// --- hand-written headers ------------------------------------------------------

std::string vec3(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buf;
}

/// A MetaImage header (uncompressed, little-endian) with the given geometry;
/// `data_file` LOCAL for .mha.
std::string mha_header(const VoxelGrid& g, const std::string& element_type, const std::string& data_file = "LOCAL",
                       const std::string& extra = "", const std::string& ndims = "3",
                       const std::string& dimsize = "") {
  std::string tm;
  for (int c = 0; c < 3; ++c)  // MetaImage TransformMatrix: the direction's columns, one after another
    for (int r = 0; r < 3; ++r) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g ", g.direction(r, c));
      tm += buf;
    }
  std::string s = "ObjectType = Image\nNDims = " + ndims + "\nBinaryData = True\nBinaryDataByteOrderMSB = False\n" +
                  "CompressedData = False\nTransformMatrix = " + tm + "\nOffset = " + vec3(g.origin) +
                  "\nElementSpacing = " + vec3(g.spacing) + "\nDimSize = " +
                  (dimsize.empty() ? std::to_string(g.size[0]) + " " + std::to_string(g.size[1]) + " " +
                                         std::to_string(g.size[2])
                                   : dimsize) +
                  "\n" + extra + "ElementType = " + element_type + "\nElementDataFile = " + data_file + "\n";
  return s;
}

std::string nrrd_header(const VoxelGrid& g, const std::string& type, const std::string& data_file = "") {
  std::string dirs;
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d a = g.direction.col(c) * g.spacing(c);
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.17g,%.17g,%.17g) ", a.x(), a.y(), a.z());
    dirs += buf;
  }
  std::string s = "NRRD0004\ntype: " + type + "\ndimension: 3\nspace: left-posterior-superior\nsizes: " +
                  std::to_string(g.size[0]) + " " + std::to_string(g.size[1]) + " " + std::to_string(g.size[2]) +
                  "\nspace directions: " + dirs + "\nkinds: domain domain domain\nendian: little\nencoding: raw\n";
  char buf[128];
  std::snprintf(buf, sizeof buf, "space origin: (%.17g,%.17g,%.17g)\n", g.origin.x(), g.origin.y(), g.origin.z());
  s += buf;
  if (!data_file.empty()) s += "data file: " + data_file + "\n";
  return s + "\n";
}

std::vector<std::uint16_t> ramp16(const VoxelGrid& g) {
  std::vector<std::uint16_t> v(static_cast<size_t>(g.count()));
  for (size_t n = 0; n < v.size(); ++n) v[n] = static_cast<std::uint16_t>(n * 611 % 65536);
  return v;
}

TEST_F(ImageIo, ReadsDetachedHeadersWithExactGeometry) {
  const VoxelGrid g = oblique_grid(true);
  const std::vector<std::uint16_t> data = ramp16(g);
  put_bytes(path("a.raw"), raw_of(data));
  put_bytes(path("a.mhd"), mha_header(g, "MET_USHORT", "a.raw"));
  put_bytes(path("b.nhdr"), nrrd_header(g, "uint16", "a.raw"));
  put_bytes(path("c.mha"), mha_header(g, "MET_USHORT") + raw_of(data));
  put_bytes(path("d.nrrd"), nrrd_header(g, "uint16") + raw_of(data));
  for (const char* name : {"a.mhd", "b.nhdr", "c.mha", "d.nrrd"}) {
    const Volume r = read_image(path(name));
    expect_geometry(r.grid, g, {1e-9, 1e-9, 1e-9}, name);
    EXPECT_EQ(r.file_type, PixelType::UInt16);
    ASSERT_EQ(r.data.size(), data.size());
    for (size_t n = 0; n < data.size(); ++n) ASSERT_EQ(r.data[n], data[n]) << name << " sample " << n;
    expect_sampling_consistent(r);
  }
}

TEST_F(ImageIo, MissingDataFileIsNamed) {
  const VoxelGrid g = oblique_grid(false);
  put_bytes(path("a.mhd"), mha_header(g, "MET_USHORT", "gone.raw"));
  put_bytes(path("b.nhdr"), nrrd_header(g, "uint16", "gone.raw"));
  for (const char* name : {"a.mhd", "b.nhdr"}) {
    try {
      read_image(path(name));
      ADD_FAILURE() << name << " was read";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), path(name));
      EXPECT_NE(e.problem().find("gone.raw"), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find("does not exist"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ImageIo, RgbBecomesLuminanceWithANote) {
  VoxelGrid g = oblique_grid(false, {3, 2, 2});
  std::vector<std::uint8_t> rgb;
  for (int n = 0; n < 12; ++n) {
    rgb.push_back(static_cast<std::uint8_t>(20 * n));
    rgb.push_back(static_cast<std::uint8_t>(255 - 10 * n));
    rgb.push_back(static_cast<std::uint8_t>(7 * n + 3));
  }
  put_bytes(path("rgb.mha"), mha_header(g, "MET_UCHAR", "LOCAL", "ElementNumberOfChannels = 3\n") + raw_of(rgb));
  const Volume r = read_image(path("rgb.mha"));
  EXPECT_EQ(r.file_components, 3);
  EXPECT_EQ(r.file_type, PixelType::UInt8);
  ASSERT_EQ(r.data.size(), 12u);
  for (int n = 0; n < 12; ++n)
    EXPECT_FLOAT_EQ(r.data[static_cast<size_t>(n)],
                    static_cast<float>(0.299 * rgb[3 * n] + 0.587 * rgb[3 * n + 1] + 0.114 * rgb[3 * n + 2]));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("luminance"), std::string::npos) << r.notes[0];
  expect_geometry(r.grid, g, {1e-9, 1e-9, 1e-9}, "rgb.mha");

  // RGBA in NRRD (the colour axis first), alpha ignored.
  std::vector<std::uint8_t> rgba;
  for (int n = 0; n < 12; ++n)
    for (int c = 0; c < 4; ++c) rgba.push_back(static_cast<std::uint8_t>((n * 13 + c * 71) % 256));
  const std::string h =
      "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 4 3 2 2\nkinds: RGBA-color domain domain domain\n"
      "endian: little\nencoding: raw\nspace: left-posterior-superior\n"
      "space directions: none (0.5,0,0) (0,0.5,0) (0,0,2)\nspace origin: (1,2,3)\n\n";
  put_bytes(path("rgba.nrrd"), h + raw_of(rgba));
  const Volume a = read_image(path("rgba.nrrd"));
  EXPECT_EQ(a.file_components, 4);
  EXPECT_EQ(a.grid.size, (std::array<int, 3>{3, 2, 2}));
  EXPECT_DOUBLE_EQ(a.grid.spacing(2), 2.0);
  for (int n = 0; n < 12; ++n)
    EXPECT_FLOAT_EQ(a.data[static_cast<size_t>(n)],
                    static_cast<float>(0.299 * rgba[4 * n] + 0.587 * rgba[4 * n + 1] + 0.114 * rgba[4 * n + 2]));
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_NE(a.notes[0].find("alpha ignored"), std::string::npos) << a.notes[0];

  // Two components: not a colour, refused.
  put_bytes(path("two.mha"),
            mha_header(g, "MET_UCHAR", "LOCAL", "ElementNumberOfChannels = 2\n") + std::string(24, '\x05'));
  EXPECT_THROW(read_image(path("two.mha")), FileError);
}

/// The problem read_image reports for `file` (fails the test if it reads).
std::string problem_of(const std::string& file) {
  try {
    read_image(file);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), file);
    EXPECT_EQ(std::string(e.what()).rfind(file + ": ", 0), 0u) << e.what();
    return e.problem();
  } catch (const std::exception& e) {
    ADD_FAILURE() << file << ": not a FileError: " << e.what();
    return "";
  }
  ADD_FAILURE() << file << " was read";
  return "";
}

TEST_F(ImageIo, TwoDImagesAreRefused) {
  put_bytes(path("flat.mha"),
            "ObjectType = Image\nNDims = 2\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
            "CompressedData = False\nElementSpacing = 0.5 0.5\nDimSize = 6 5\nElementType = MET_UCHAR\n"
            "ElementDataFile = LOCAL\n" + std::string(30, '\x01'));
  EXPECT_NE(problem_of(path("flat.mha")).find("is a 2D image (6 x 5); a 3D volume is needed"), std::string::npos)
      << problem_of(path("flat.mha"));
  put_bytes(path("flat.nrrd"),
            "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 6 5\nencoding: raw\n\n" + std::string(30, '\x01'));
  EXPECT_NE(problem_of(path("flat.nrrd")).find("is a 2D image"), std::string::npos);
  // NIfTI: a 6 x 5 x 1 volume whose header is patched to dim[0] = 2.
  Volume v;
  v.grid.size = {6, 5, 1};
  v.data.assign(30, 1.0f);
  write_image(path("flat.nii"), v, PixelType::UInt8);
  std::string b = bytes_of(path("flat.nii"));
  const std::int16_t two = 2;
  std::memcpy(&b[40], &two, 2);
  put_bytes(path("flat.nii"), b);
  EXPECT_NE(problem_of(path("flat.nii")).find("is a 2D image (6 x 5); a 3D volume is needed"), std::string::npos)
      << problem_of(path("flat.nii"));
}

TEST_F(ImageIo, FourDSeriesAreRefusedASingleVolumeIsRead) {
  VoxelGrid g;
  g.size = {3, 2, 2};
  const std::string four = "ObjectType = Image\nNDims = 4\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                           "CompressedData = False\nElementSpacing = 1 1 1 1\nDimSize = 3 2 2 ";
  put_bytes(path("series.mha"), four + "2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(24, 'a'));
  const std::string p = problem_of(path("series.mha"));
  EXPECT_NE(p.find("is a 4D image (3 x 2 x 2 x 2)"), std::string::npos) << p;
  EXPECT_NE(p.find("a single 3D volume is needed"), std::string::npos) << p;
  put_bytes(path("one.mha"), four + "1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(12, 'a'));
  const Volume r = read_image(path("one.mha"));
  EXPECT_EQ(r.grid.size, (std::array<int, 3>{3, 2, 2}));
  EXPECT_EQ(r.data, std::vector<float>(12, 'a'));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("4D with a single volume"), std::string::npos);

  // NIfTI: a 3 x 2 x 4 volume patched into 3 x 2 x 2 x 2.
  Volume v;
  v.grid.size = {3, 2, 4};
  v.data.assign(24, 3.0f);
  write_image(path("series.nii"), v, PixelType::UInt8);
  std::string b = bytes_of(path("series.nii"));
  const std::int16_t dims[5] = {4, 3, 2, 2, 2};
  std::memcpy(&b[40], dims, sizeof dims);
  put_bytes(path("series.nii"), b);
  EXPECT_NE(problem_of(path("series.nii")).find("is a 4D image"), std::string::npos) << problem_of(path("series.nii"));
}

TEST_F(ImageIo, MissingEmptyAndUnsupportedFiles) {
  EXPECT_EQ(problem_of(path("nothing.mha")), "no such file");
  put_bytes(path("empty.nrrd"), "");
  EXPECT_EQ(problem_of(path("empty.nrrd")), "empty file");
  put_bytes(path("image.xyz"), "hello");
  EXPECT_EQ(problem_of(path("image.xyz")),
            "unsupported image format '.xyz' (use .mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz)");
  put_bytes(path("image.png"), "hello");
  EXPECT_EQ(problem_of(path("image.png")),
            "unsupported image format '.png' (use .mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz)");
  put_bytes(path("noext"), "hello");
  EXPECT_NE(problem_of(path("noext")).find("no file extension"), std::string::npos);
  fs::create_directories(path("folder.mha"));
  EXPECT_NE(problem_of(path("folder.mha")).find("folder"), std::string::npos);
}

TEST_F(ImageIo, RandomBytesAreRefused) {
  std::mt19937 rng(7);
  std::string junk(4096, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  for (const char* name : {"junk.mha", "junk.mhd", "junk.nrrd", "junk.nhdr", "junk.nii", "junk.nii.gz"}) {
    put_bytes(path(name), junk);
    const std::string p = problem_of(path(name));
    EXPECT_FALSE(p.empty()) << name;
    std::printf("%s: %s\n", name, p.c_str());
  }
  // Text that is not a header.
  put_bytes(path("text.mha"), "this is not an image\n");
  EXPECT_FALSE(problem_of(path("text.mha")).empty());
}

TEST_F(ImageIo, TruncatedAndLyingFilesAreRefused) {
  // A header lying about the size.
  VoxelGrid g;
  g.size = {256, 256, 100};
  put_bytes(path("liar.mha"), mha_header(g, "MET_USHORT") + std::string(1234, '\x02'));
  EXPECT_EQ(problem_of(path("liar.mha")),
            "truncated: header says 256 x 256 x 100 uint16 (13107200 bytes) but the data is 1234 bytes");
  put_bytes(path("liar.nrrd"), nrrd_header(g, "uint16") + std::string(1234, '\x02'));
  EXPECT_EQ(problem_of(path("liar.nrrd")),
            "truncated: header says 256 x 256 x 100 uint16 (13107200 bytes) but the data is 1234 bytes");
  put_bytes(path("liar.raw"), std::string(1234, '\x02'));
  put_bytes(path("liar.mhd"), mha_header(g, "MET_USHORT", "liar.raw"));
  EXPECT_NE(problem_of(path("liar.mhd")).find("but the data is 1234 bytes in "), std::string::npos);

  // Valid files written by write_image, then cut.
  const Volume v = test_volume(PixelType::UInt16, oblique_grid(false, {40, 30, 20}));
  for (const char* name : {"cut.mha", "cut.nrrd", "cut.nii", "cut.nii.gz"}) {
    write_image(path(name), v, PixelType::UInt16);
    std::string b = bytes_of(path(name));
    ASSERT_GT(b.size(), 1000u);
    put_bytes(path(name), b.substr(0, b.size() / 2));
    const std::string p = problem_of(path(name));
    EXPECT_NE(p.find("truncated"), std::string::npos) << name << ": " << p;
    std::printf("%s: %s\n", name, p.c_str());
  }
  // An uncompressed MetaImage cut by one byte: the exact numbers.
  const VoxelGrid small = oblique_grid(false);
  put_bytes(path("short.mha"), mha_header(small, "MET_USHORT") + raw_of(ramp16(small)).substr(1));
  EXPECT_EQ(problem_of(path("short.mha")),
            "truncated: header says 7 x 5 x 4 uint16 (280 bytes) but the data is 279 bytes");
}

TEST_F(ImageIo, BadGeometryIsRefused) {
  VoxelGrid g = oblique_grid(false, {3, 2, 2});
  const std::string data(24, '\x01');
  auto with = [&](const std::string& name, const std::string& header) {
    put_bytes(path(name), header + data);
    return problem_of(path(name));
  };
  const std::string zero = with("zero.mha", mha_header(g, "MET_USHORT", "LOCAL", "", "3", "3 0 2"));
  EXPECT_FALSE(zero.empty());
  std::printf("zero size: %s\n", zero.c_str());
  VoxelGrid s = g;
  s.spacing(1) = 0;
  EXPECT_NE(with("s0.mha", mha_header(s, "MET_USHORT")).find("spacing along axis 1 is zero"), std::string::npos);
  s.spacing(1) = -0.5;
  EXPECT_NE(with("sneg.mha", mha_header(s, "MET_USHORT")).find("spacing along axis 1 is negative"), std::string::npos);
  // MetaIO does not parse "inf" or "nan" (and then says "DimSize required
  // and not defined."): the field is named before MetaIO reads the header.
  s.spacing(1) = std::numeric_limits<double>::infinity();
  const std::string sinf = with("sinf.mha", mha_header(s, "MET_USHORT"));
  EXPECT_NE(sinf.find("invalid MetaImage header: ElementSpacing = "), std::string::npos) << sinf;
  EXPECT_NE(sinf.find("is not a list of finite numbers"), std::string::npos) << sinf;
  std::printf("inf spacing (MetaImage): %s\n", sinf.c_str());
  // NIfTI stores binary floats: patch a written header.
  Volume nv = test_volume(PixelType::UInt8, g);
  nv.grid.direction.setIdentity();
  write_image(path("ok.nii"), nv, PixelType::UInt8);
  const std::string good = bytes_of(path("ok.nii"));
  auto patched = [&](const std::string& name, std::initializer_list<std::pair<int, float>> fields) {
    std::string b = good;
    for (const auto& [offset, value] : fields) std::memcpy(&b[static_cast<size_t>(offset)], &value, 4);
    put_bytes(path(name), b);
    return problem_of(path(name));
  };
  const float inf = std::numeric_limits<float>::infinity(), nanf = std::numeric_limits<float>::quiet_NaN();
  // pixdim[2] (offset 84) and the sform's second column (srow_x/y/z[1] at 284, 300, 316)
  const std::string ninf = patched("sinf.nii", {{84, inf}, {284, inf}, {300, inf}, {316, inf}});
  std::printf("inf spacing (NIfTI): %s\n", ninf.c_str());
  EXPECT_FALSE(ninf.empty());
  // qoffset_z (276) and srow_z[3] (324)
  const std::string onan = patched("onan.nii", {{276, nanf}, {324, nanf}});
  std::printf("nan origin (NIfTI): %s\n", onan.c_str());
  EXPECT_FALSE(onan.empty());
  VoxelGrid d = g;
  d.direction.col(2) = d.direction.col(0);
  EXPECT_NE(with("singular.mha", mha_header(d, "MET_USHORT")).find("direction matrix is singular"), std::string::npos);
  // Non-finite numbers (NRRD parses "nan").
  std::string h = nrrd_header(g, "uint16");
  const size_t at = h.find("space origin: (");
  h.replace(at, h.find('\n', at) - at, "space origin: (nan,2,3)");
  const std::string nan = with("nan.nrrd", h);
  EXPECT_FALSE(nan.empty());
  std::printf("nan origin: %s\n", nan.c_str());
  // Unsupported pixel types.
  const std::string i64 = with("i64.nrrd", "NRRD0004\ntype: int64\ndimension: 3\nsizes: 1 1 3\nendian: little\nencoding: raw\n\n");
  EXPECT_NE(i64.find("unsupported pixel type int64"), std::string::npos) << i64;
}

TEST_F(ImageIo, ProgressAndCancellation) {
  const Volume v = test_volume(PixelType::Int16, oblique_grid(false, {64, 48, 40}));
  for (const char* name : {"p.mha", "p.nrrd", "p.nii.gz"}) {
    write_image(path(name), v, PixelType::Int16);
    std::vector<double> steps;
    const Volume r = read_image(path(name), [&](double f) {
      steps.push_back(f);
      return true;
    });
    EXPECT_EQ(r.data, v.data);
    ASSERT_GE(steps.size(), 4u) << name;
    EXPECT_EQ(steps.front(), 0.0);
    EXPECT_EQ(steps.back(), 1.0);
    for (size_t i = 1; i < steps.size(); ++i) EXPECT_GE(steps[i], steps[i - 1]);
    for (size_t stop = 1; stop < steps.size(); ++stop) {
      size_t calls = 0;
      try {
        read_image(path(name), [&](double) { return ++calls <= stop; });
        ADD_FAILURE() << "not cancelled at step " << stop;
      } catch (const FileError& e) {
        EXPECT_EQ(e.problem(), "cancelled");
        EXPECT_EQ(e.path(), path(name));
      }
    }
  }
  // An uncompressed MetaImage (hand-written) is read in slabs: progress
  // during the read, and the slabs fit together.
  VoxelGrid g = oblique_grid(false, {33, 17, 29});
  const std::vector<std::uint16_t> data = ramp16(g);
  put_bytes(path("u.mha"), mha_header(g, "MET_USHORT") + raw_of(data));
  std::vector<double> steps;
  const Volume r = read_image(path("u.mha"), [&](double f) {
    steps.push_back(f);
    return true;
  });
  EXPECT_GE(steps.size(), 10u);
  for (size_t n = 0; n < data.size(); ++n) ASSERT_EQ(r.data[n], data[n]) << n;
  // Cancelled in the middle of the slabs (each converted as it is read):
  // the read throws, and the next read is whole.
  for (size_t stop = 1; stop < steps.size(); ++stop) {
    size_t calls = 0;
    try {
      read_image(path("u.mha"), [&](double) { return ++calls <= stop; });
      ADD_FAILURE() << "not cancelled at step " << stop;
    } catch (const FileError& e) {
      EXPECT_EQ(std::string(e.what()), path("u.mha") + ": cancelled");
    }
  }
  EXPECT_EQ(read_image(path("u.mha")).data, r.data);
}

// --- writing ---------------------------------------------------------------------

TEST_F(ImageIo, WriteToAMissingFolderLeavesNothing) {
  const Volume v = test_volume(PixelType::UInt8, oblique_grid(false));
  const std::string file = path("no/such/folder/out.mha");
  try {
    write_image(file, v, PixelType::UInt8);
    ADD_FAILURE() << "written";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), file);
    EXPECT_NE(e.problem().find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path("no")));
  EXPECT_TRUE(listing().empty());
}

TEST_F(ImageIo, FailedWriteLeavesTheOldFileAlone) {
  const Volume v = test_volume(PixelType::UInt8, oblique_grid(false));
  for (const char* name : {"keep.mha", "keep.nrrd", "keep.nii", "keep.nii.gz"}) {
    const std::string file = path(name);
    write_image(file, v, PixelType::UInt8);
    const std::string before = bytes_of(file);
    Volume bad = v;
    bad.data.pop_back();  // fewer samples than the grid
    EXPECT_THROW(write_image(file, bad, PixelType::UInt8), FileError);
    Volume nan_spacing = v;
    nan_spacing.grid.spacing(0) = std::nan("");
    EXPECT_THROW(write_image(file, nan_spacing, PixelType::UInt8), FileError);
    // A failure inside the atomic write (after the temporary was started).
    EXPECT_THROW(write_image(file, v, static_cast<PixelType>(99)), FileError);
    EXPECT_EQ(bytes_of(file), before) << name;
    fs::remove(file);
    EXPECT_TRUE(listing().empty()) << "a temporary was left: " << (listing().empty() ? "" : listing()[0]);
  }
}

TEST_F(ImageIo, DetachedHeadersAndUnknownFormatsAreNotWritten) {
  const Volume v = test_volume(PixelType::UInt8, oblique_grid(false));
  for (const char* name : {"out.mhd", "out.nhdr"}) {
    try {
      write_image(path(name), v, PixelType::UInt8);
      ADD_FAILURE() << name << " written";
    } catch (const FileError& e) {
      EXPECT_NE(e.problem().find("atomically"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(write_image(path("out.png"), v), FileError);
  EXPECT_THROW(write_label(path("out.mhd"), v.grid, std::vector<std::uint8_t>(v.data.size())), FileError);
  EXPECT_TRUE(listing().empty());
}

TEST_F(ImageIo, OverwritesAnExistingFile) {
  const Volume a = test_volume(PixelType::UInt8, oblique_grid(false));
  Volume b = a;
  for (float& x : b.data) x = 255 - x;
  write_image(path("o.nii.gz"), a, PixelType::UInt8);
  write_image(path("o.nii.gz"), b, PixelType::UInt8);
  EXPECT_EQ(read_image(path("o.nii.gz")).data, b.data);
  EXPECT_EQ(listing(), std::vector<std::string>{"o.nii.gz"});
}

// --- real volumes -------------------------------------------------------------

const std::string kUltrasound = std::string(TRUSMESH_SHARED_DATA_DIR) + "/ultrasound/";

TEST(RealImages, SpinePhantomReconstruction) {
  const std::string file = kUltrasound + "SpinePhantomFreehandReconstructed.mha";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent (../shared/data not present)";
  const auto t0 = std::chrono::steady_clock::now();
  const Volume v = read_image(file);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(v.grid.size, (std::array<int, 3>{147, 106, 104}));
  EXPECT_EQ(v.file_type, PixelType::UInt8);
  EXPECT_EQ(v.file_components, 1);
  EXPECT_TRUE(v.grid.spacing.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5), 1e-12));
  EXPECT_TRUE(v.grid.direction.isIdentity(1e-12));
  EXPECT_NEAR(v.grid.origin.x(), -74.5217, 1e-9);
  EXPECT_NEAR(v.grid.origin.y(), 165.573, 1e-9);
  EXPECT_NEAR(v.grid.origin.z(), 29.072, 1e-9);
  const auto [lo, hi] = v.range();
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 255.0f);
  EXPECT_GT(hi, lo);
  EXPECT_TRUE(v.notes.empty()) << v.notes[0];  // a reconstructed volume, not a frame sequence
  std::printf("%s: %d x %d x %d uint8, range %g..%g, read in %.1f ms\n", file.c_str(), v.grid.size[0],
              v.grid.size[1], v.grid.size[2], lo, hi, ms);
  for (const std::string& n : v.notes) std::printf("  note: %s\n", n.c_str());
}

TEST(RealImages, ProstateVideoIsAStackOfTenFrames) {
  const std::string file = kUltrasound + "Prostate10_video.igs.mhd";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent (../shared/data not present)";
  const Volume v = read_image(file);
  // The file is a 3D MetaImage (NDims = 3) of ten 640 x 480 frames: it loads
  // as a 3D volume, with a note that k runs over frames.
  EXPECT_EQ(v.grid.size, (std::array<int, 3>{640, 480, 10}));
  EXPECT_EQ(v.file_type, PixelType::UInt8);
  EXPECT_TRUE(v.grid.spacing.isApprox(Eigen::Vector3d(0.3, 0.3, 1.0), 1e-12));
  bool frames_note = false;
  for (const std::string& n : v.notes) frames_note = frames_note || n.find("10 tracked 2D frames") != std::string::npos;
  EXPECT_TRUE(frames_note);
  const auto [lo, hi] = v.range();
  EXPECT_GT(hi, lo);
  std::printf("%s: %d x %d x %d uint8, range %g..%g\n", file.c_str(), v.grid.size[0], v.grid.size[1],
              v.grid.size[2], lo, hi);
  for (const std::string& n : v.notes) std::printf("  note: %s\n", n.c_str());
}

}  // namespace
