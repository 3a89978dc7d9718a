// `trusmesh phantom -o DIR`: the four files it writes read back with their
// geometry, the session points at the volume by relative path and SHA-256,
// a bad output folder exits 2 with one "error:" line, and --difficulty
// (an unknown one exits 2; the preset is recorded in the session's metadata,
// which alone says where the boundary is visible; explicit options win).
#include "core/synthetic/phantom_visibility.h"
#include "core/session/session.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"
#include "support/cli_run.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace trusmesh;

namespace {

using trusmesh::testing::slurp;
using Result = trusmesh::testing::CliResult;

std::string quoted(const std::string& s) { return trusmesh::testing::sh_quote(s); }

/// A fresh temporary folder per test and `run` (tests/support/cli_run.h).
class PhantomCli : public trusmesh::testing::CliTest {};

}  // namespace

TEST_F(PhantomCli, WritesVolumeTruthLabelAndSession) {
  const fs::path out = dir / "ph" / "nested";  // created
  const Result r = run("phantom -o " + quoted(out.string()) + " --seed 3 --spacing 0.8 --mesh-resolution 32");
  ASSERT_EQ(r.code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.out.rfind("phantom: seed 3, ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_NE(r.out.find(" mL, "), std::string::npos);
  EXPECT_NE(r.out.find(" s "), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;

  const Volume v = io::read_image((out / "volume.mha").string());
  EXPECT_EQ(v.file_type, PixelType::UInt8);
  EXPECT_GT((v.grid.direction - Eigen::Matrix3d::Identity()).norm(), 0.2);
  EXPECT_NEAR(v.grid.spacing(0), 0.8, 1e-9);
  const auto [lo, hi] = v.range();
  EXPECT_EQ(lo, 0.0f);
  EXPECT_EQ(hi, 255.0f);
  // compressed: far smaller than the raw voxels
  EXPECT_LT(fs::file_size(out / "volume.mha"), static_cast<std::uintmax_t>(v.grid.count()) * 3 / 4);

  const Volume label = io::read_image((out / "truth-label.nrrd").string());
  EXPECT_EQ(label.grid.size, v.grid.size);
  EXPECT_NEAR((label.grid.direction - v.grid.direction).norm(), 0.0, 1e-6);
  EXPECT_NEAR((label.grid.origin - v.grid.origin).norm(), 0.0, 1e-4);
  double inside = 0;
  for (float x : label.data) inside += x;

  const vspring::TriMesh truth = io::read_mesh((out / "truth.stl").string());
  const vspring::MeshStats st = vspring::mesh_stats(truth);
  EXPECT_TRUE(st.watertight());
  EXPECT_EQ(truth.F.rows(), 12 * 32 * 32);
  EXPECT_GE(st.volume_ml(), 20.0);
  EXPECT_LE(st.volume_ml(), 80.0);
  EXPECT_NEAR(inside * v.grid.spacing.prod() / 1000.0, st.volume_ml(), 0.06 * st.volume_ml());  // coarse voxels

  const Session s = io::read_session((out / "session.json").string());
  ASSERT_TRUE(s.image.has_value());
  EXPECT_EQ(s.image->path, "volume.mha");
  EXPECT_EQ(s.image->sha256, io::sha256_file((out / "volume.mha").string()));
  EXPECT_GE(s.contours.size(), 10u);
  ASSERT_TRUE(s.display.has_value());
  EXPECT_GT(s.display->window, 0.0);
  EXPECT_EQ(s.extra.count("phantom"), 1u);
  // every contour point lies inside the written volume's grid
  for (const Contour& c : s.contours)
    for (const Eigen::Vector3d& p : c.points) {
      const Eigen::Vector3d ijk = v.world_to_index(p);
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(ijk(a), 0.0);
        EXPECT_LE(ijk(a), v.grid.size[static_cast<size_t>(a)] - 1.0);
      }
    }
}

TEST_F(PhantomCli, BadOutputFolderExits2) {
  const fs::path file = dir / "a-file";
  std::ofstream(file) << "x";
  for (const fs::path& bad : {file, file / "sub"}) {
    const Result r = run("phantom -o " + quoted(bad.string()) + " --spacing 1.5");
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(slurp(file), "x");
}

TEST_F(PhantomCli, BadSpacingExits2) {
  const Result r = run("phantom -o " + quoted((dir / "x").string()) + " --spacing 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST_F(PhantomCli, UnknownDifficultyExits2) {
  const Result r = run("phantom -o " + quoted((dir / "x").string()) + " --difficulty bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--difficulty"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown difficulty 'bogus' (expected easy, clinical or hard)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST_F(PhantomCli, DifficultyIsRecordedAndExplicitOptionsOverrideIt) {
  const fs::path out = dir / "clinical";
  const Result r = run("phantom -o " + quoted(out.string()) + " --seed 2 --spacing 1.0 --mesh-resolution 16 --difficulty clinical");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("phantom: seed 2, clinical, ", 0), 0u) << r.out;
  const std::string session = (out / "session.json").string();
  const PhantomMetadata m = io::read_phantom_metadata(session);
  EXPECT_EQ(m.seed, 2u);
  EXPECT_EQ(m.difficulty, "clinical");
  ASSERT_TRUE(m.visibility.has_value());
  EXPECT_EQ(m.faded_sectors.size(), 3u);
  // the visibility block describes the written volume's grid
  const Volume v = io::read_image((out / "volume.mha").string());
  EXPECT_EQ(m.visibility->grid.size, v.grid.size);
  EXPECT_LT((m.visibility->grid.origin - v.grid.origin).norm(), 1e-4);
  EXPECT_LT((m.visibility->grid.direction - v.grid.direction).norm(), 1e-6);
  // every demo contour lies where the metadata alone says the boundary is visible
  const Session s = io::read_session(session);
  const PhantomVisibility vis(m);
  ASSERT_GE(s.contours.size(), 6u);
  for (const Contour& c : s.contours)
    for (const Eigen::Vector3d& p : c.points) EXPECT_TRUE(vis.visible(p)) << "contour " << c.id << ": " << vis.at(p).why();

  const fs::path easy = dir / "easy";
  const Result e = run("phantom -o " + quoted(easy.string()) +
                       " --spacing 1.5 --mesh-resolution 8 --difficulty easy --faded-sectors 3 --calcifications 0");
  ASSERT_EQ(e.code, 0) << e.err;
  const PhantomMetadata me = io::read_phantom_metadata((easy / "session.json").string());
  EXPECT_EQ(me.difficulty, "easy");
  EXPECT_EQ(me.faded_sectors.size(), 3u);  // the preset has 1
  EXPECT_EQ(me.calcifications.size(), 0u);

  // without a preset: the metadata as it always was
  const fs::path plain = dir / "plain";
  const Result p = run("phantom -o " + quoted(plain.string()) + " --spacing 1.5 --mesh-resolution 8");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.out.rfind("phantom: seed 1, ", 0), 0u) << p.out;
  const PhantomMetadata mp = io::read_phantom_metadata((plain / "session.json").string());
  EXPECT_TRUE(mp.difficulty.empty());
  EXPECT_FALSE(mp.visibility.has_value());
  EXPECT_EQ(slurp(plain / "session.json").find("visibility"), std::string::npos);
}

TEST_F(PhantomCli, WithoutAPresetRegeneratesTheCommittedPhantomByteForByte) {
  // data/synthetic/phantom/README.md: the command that made it
  const fs::path out = dir / "regen";
  const Result r = run("phantom -o " + quoted(out.string()) + " --seed 1 --spacing 0.4 --mesh-resolution 32");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path committed = trusmesh::testing::repo_file("data/synthetic/phantom");
  for (const char* f : {"volume.mha", "truth.stl", "truth-label.nrrd", "session.json"}) {
    const std::string a = slurp(out / f), b = slurp(committed / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs from data/synthetic/phantom/" << f;
  }
}
