// `trusmesh info IMAGE [--json]` on images written with an oblique direction:
// the JSON reports dims, spacing, origin, the direction (row-major, columns
// the index axes as in ITK), pixel type, components, intensity range and the
// reader's notes exactly as io::read_image sees them; bad input exits 2 with
// one line naming the file.
#include "support/cli_run.h"

#include "core/geometry/volume.h"
#include "io/image_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace trusmesh;
using trusmesh::testing::CliResult;
using trusmesh::testing::expect_bad_input;
using trusmesh::testing::sh_quote;

namespace {

class InfoCli : public trusmesh::testing::CliTest {};

/// 7 x 5 x 3 voxels, anisotropic spacing, non-zero origin, an oblique
/// rotation whose columns are the i, j, k axes in world; samples 3 + the
/// linear index, so the range is [3, 3 + 104].
Volume oblique_volume(bool left_handed = false) {
  Volume v;
  v.grid.size = {7, 5, 3};
  v.grid.spacing = Eigen::Vector3d(0.35, 0.5, 1.25);
  v.grid.origin = Eigen::Vector3d(-12.5, 40.25, 7.0);
  Eigen::Matrix3d d = (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()) *
                       Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 0)))
                          .toRotationMatrix();
  if (left_handed) d.col(2) *= -1;
  v.grid.direction = d;
  v.data.resize(static_cast<size_t>(v.grid.count()));
  for (size_t i = 0; i < v.data.size(); ++i) v.data[i] = static_cast<float>(3 + i);
  return v;
}

void expect_info_matches(const nlohmann::json& j, const Volume& written, const Volume& read, double tol) {
  ASSERT_EQ(j["dims"].size(), 3u);
  ASSERT_EQ(j["spacing"].size(), 3u);
  ASSERT_EQ(j["origin"].size(), 3u);
  ASSERT_EQ(j["direction"].size(), 9u);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(j["dims"][d].get<int>(), written.grid.size[d]);
    EXPECT_NEAR(j["spacing"][d].get<double>(), written.grid.spacing(d), tol);
    EXPECT_NEAR(j["origin"][d].get<double>(), written.grid.origin(d), tol);
    // what the reader says, exactly
    EXPECT_EQ(j["spacing"][d].get<double>(), read.grid.spacing(d));
    EXPECT_EQ(j["origin"][d].get<double>(), read.grid.origin(d));
  }
  // Row-major: element 3 r + c is direction(r, c); column c is index axis c.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(j["direction"][3 * r + c].get<double>(), written.grid.direction(r, c), tol) << r << "," << c;
      EXPECT_EQ(j["direction"][3 * r + c].get<double>(), read.grid.direction(r, c)) << r << "," << c;
    }
  // The column convention, said differently: voxel (1, 0, 0) is one spacing
  // along column 0 from the origin.
  Eigen::Vector3d col0;
  for (int r = 0; r < 3; ++r) col0(r) = j["direction"][3 * r + 0].get<double>();
  const Eigen::Vector3d step = written.grid.world(1, 0, 0) - written.grid.origin;
  EXPECT_NEAR((col0 * written.grid.spacing(0) - step).norm(), 0.0, 1e-5);
  EXPECT_EQ(j["components"].get<int>(), 1);
  ASSERT_TRUE(j["intensity_range"].is_array());
  EXPECT_EQ(j["intensity_range"][0].get<double>(), 3.0);
  EXPECT_EQ(j["intensity_range"][1].get<double>(), 3.0 + static_cast<double>(written.grid.count() - 1));
  EXPECT_EQ(j["voxels"].get<long>(), written.grid.count());
  ASSERT_TRUE(j["notes"].is_array());
  EXPECT_EQ(j["notes"].size(), read.notes.size());
}

}  // namespace

TEST_F(InfoCli, JsonReportsObliqueGeometryInEveryFormat) {
  struct Case {
    const char* name;
    PixelType type;
    const char* type_name;
    const char* format;
    double tol;
    bool left_handed;
  };
  // NIfTI stores its geometry as float32: compare to what was written within 1e-5.
  for (const Case& c : {Case{"oblique.mha", PixelType::UInt16, "uint16", "MetaImage", 1e-12, false},
                        Case{"oblique.nrrd", PixelType::Int16, "int16", "NRRD", 1e-12, true},
                        Case{"oblique.nii.gz", PixelType::Float32, "float32", "NIfTI", 1e-5, false},
                        Case{"oblique.nii", PixelType::UInt8, "uint8", "NIfTI", 1e-5, true}}) {
    SCOPED_TRACE(c.name);
    const Volume v = oblique_volume(c.left_handed);
    const std::string file = path(c.name);
    io::write_image(file, v, c.type);
    const Volume back = io::read_image(file);
    const CliResult r = run("info --json " + sh_quote(file));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["path"].get<std::string>(), file);
    EXPECT_EQ(j["format"].get<std::string>(), c.format);
    EXPECT_EQ(j["pixel_type"].get<std::string>(), c.type_name);
    expect_info_matches(j, v, back, c.tol);
    // a left-handed frame stays left-handed
    Eigen::Matrix3d d;
    for (int k = 0; k < 9; ++k) d(k / 3, k % 3) = j["direction"][k].get<double>();
    EXPECT_NEAR(d.determinant(), c.left_handed ? -1.0 : 1.0, 1e-5);
  }
}

TEST_F(InfoCli, TextReportNamesEveryField) {
  const Volume v = oblique_volume();
  const std::string file = path("oblique.nrrd");
  io::write_image(file, v, PixelType::UInt16);
  const CliResult r = run("info " + sh_quote(file));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* field : {"format:", "NRRD", "dimensions:", "7 x 5 x 3", "spacing:", "origin:", "direction:",
                            "pixel type:", "uint16, 1 component", "intensity:", "3 .. 107", "bounds:"})
    EXPECT_NE(r.out.find(field), std::string::npos) << field << "\n" << r.out;
  // The three direction rows, as printed with 9 decimals.
  for (int row = 0; row < 3; ++row) {
    char expect[128];
    std::snprintf(expect, sizeof expect, "%12.9f %12.9f %12.9f", v.grid.direction(row, 0), v.grid.direction(row, 1),
                  v.grid.direction(row, 2));
    EXPECT_NE(r.out.find(expect), std::string::npos) << expect << "\n" << r.out;
  }
}

TEST_F(InfoCli, ReaderNotesAreReported) {
  // A sheared (non-orthonormal) direction is read, with a note saying so.
  Volume v = oblique_volume();
  v.grid.direction(0, 1) += 0.2;
  const std::string file = path("sheared.mha");
  io::write_image(file, v, PixelType::Float32);
  const Volume back = io::read_image(file);
  ASSERT_FALSE(back.notes.empty());
  const CliResult j = run("info --json " + sh_quote(file));
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  ASSERT_EQ(doc["notes"].size(), back.notes.size());
  EXPECT_NE(doc["notes"][0].get<std::string>().find("not orthonormal"), std::string::npos) << doc["notes"];
  const CliResult t = run("info " + sh_quote(file));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("note:"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("not orthonormal"), std::string::npos) << t.out;
}

TEST_F(InfoCli, BadInputExitsTwoNamingTheFile) {
  expect_bad_input(run("info " + sh_quote(path("missing.mha"))), path("missing.mha"));
  expect_bad_input(run("info --json " + sh_quote(path("missing.nrrd"))), path("missing.nrrd"));
  std::ofstream(path("picture.png")) << "not an image";
  const CliResult png = run("info " + sh_quote(path("picture.png")));
  expect_bad_input(png, path("picture.png"));
  EXPECT_NE(png.err.find("unsupported image format"), std::string::npos) << png.err;
  std::ofstream(path("garbage.mha")) << "this is not a header\n";
  expect_bad_input(run("info " + sh_quote(path("garbage.mha"))), path("garbage.mha"));
  // An empty folder is no image (nor a DICOM series).
  fs::create_directories(path("a_folder"));
  expect_bad_input(run("info " + sh_quote(path("a_folder"))), path("a_folder"));
  // A file cut short.
  const std::string whole = path("whole.nrrd"), cut = path("cut.nrrd");
  Volume v = oblique_volume();
  io::write_image(whole, v, PixelType::Float32);
  const std::string bytes = trusmesh::testing::slurp(whole);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_bad_input(run("info " + sh_quote(cut)), cut);
}
