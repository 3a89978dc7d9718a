// app/studio/model/export_jobs: the studio's exports, headless (no Qt). The
// refusal rules of `trusmesh check`, the LPS -> RAS conversion and the header
// that states it, the checks before fitting, when the live fit's surface may
// stand in, and the jobs: a passing surface is written (read back equal, in
// its space), a refused, failed or cancelled one writes nothing, a label map
// holds the surface's volume on the image's grid.
#include "app/studio/model/export_jobs.h"
#include "core/synthetic/shapes.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "test_meshes.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace trusmesh;
using namespace trusmesh::studio;
namespace fs = std::filesystem;
using trusmesh::testing::cube_sphere;

namespace {

class ExportJobs : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("trusmesh_export_jobs_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

std::string bytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The FileError problem of `f` ("" if none) and its path.
template <typename F>
std::pair<std::string, std::string> file_error(F f) {
  try {
    f();
  } catch (const io::FileError& e) {
    return {e.path(), e.problem()};
  }
  return {};
}

}  // namespace

TEST(ExportRules, AClosedSurfacePassesAndAnOpenOrSelfIntersectingOneIsRefusedWithTheReason) {
  const vspring::QuadMesh closed = cube_sphere(6, 10.0);
  EXPECT_EQ(export_refusal(check_mesh(closed)), "");

  vspring::QuadMesh open = closed;  // one quad less: a hole
  open.F.conservativeResize(open.F.rows() - 1, 4);
  const std::string why = export_refusal(check_mesh(open));
  EXPECT_NE(why.find("not watertight"), std::string::npos) << why;
  EXPECT_NE(why.find("4 boundary edges"), std::string::npos) << why;

  vspring::QuadMesh inward = closed;  // faces reversed
  for (Eigen::Index f = 0; f < inward.F.rows(); ++f) inward.F.row(f) = inward.F.row(f).reverse().eval();
  EXPECT_NE(export_refusal(check_mesh(inward)).find("inward"), std::string::npos);

  // Two spheres overlapping in one mesh: closed and outward, but intersecting itself.
  const vspring::QuadMesh b = cube_sphere(6, 10.0, Eigen::RowVector3d(8, 0, 0));
  vspring::QuadMesh both;
  both.V.resize(closed.V.rows() + b.V.rows(), 3);
  both.V << closed.V, b.V;
  both.F.resize(closed.F.rows() + b.F.rows(), 4);
  both.F << closed.F, (b.F.array() + static_cast<int>(closed.V.rows())).matrix();
  const MeshCheck c = check_mesh(both);
  ASSERT_GT(c.self_intersections, 0);
  EXPECT_NE(export_refusal(c).find("intersects itself (" + std::to_string(c.self_intersections) + " pairs"), std::string::npos)
      << export_refusal(c);
  EXPECT_NE(export_refusal(c).find("Euler characteristic 4"), std::string::npos) << export_refusal(c);  // two spheres
}

TEST(ExportRules, RasNegatesXAndYAndTheHeaderSaysSo) {
  const vspring::QuadMesh closed = cube_sphere(6, 10.0, Eigen::RowVector3d(3, -4, 5));
  const vspring::QuadMesh ras = mesh_in_space(closed, io::Space::RAS);
  EXPECT_EQ(ras.V.col(0), -closed.V.col(0));
  EXPECT_EQ(ras.V.col(1), -closed.V.col(1));
  EXPECT_EQ(ras.V.col(2), closed.V.col(2));
  EXPECT_EQ(ras.F, closed.F);
  EXPECT_TRUE(check_mesh(ras).ok());  // a rotation: still outward and watertight
  EXPECT_EQ(mesh_in_space(ras, io::Space::RAS).V, closed.V);  // the same flip both ways
  EXPECT_EQ(mesh_in_space(closed, io::Space::LPS).V, closed.V);
  EXPECT_EQ(export_header(io::Space::RAS, "1.2.3"), "trusmesh studio 1.2.3, world RAS mm, SPACE=RAS");
  EXPECT_EQ(export_header(io::Space::LPS), "trusmesh studio, world LPS mm, SPACE=LPS");
}

TEST_F(ExportJobs, TargetsAreCheckedBeforeFittingAndTheErrorNamesTheFile) {
  EXPECT_EQ(file_error([&] { check_mesh_target(path("surface.stl"), {}); }).second, "");
  EXPECT_EQ(file_error([&] { check_mesh_target(path("surface.xyz"), {}); }).first, path("surface.xyz"));
  EXPECT_EQ(file_error([&] { check_mesh_target(path("no/folder/surface.stl"), {}); }).first, path("no/folder/surface.stl"));
  MeshExportOptions four;
  four.levels = 4;
  EXPECT_EQ(file_error([&] { check_mesh_target(path("surface.obj"), four); }),
            std::make_pair(path("surface.obj"), std::string("refinement levels must be 0 to 3")));
  for (const char* ok : {"label.nrrd", "LABEL.NII.GZ", "label.nii"})
    EXPECT_EQ(file_error([&] { check_label_target(path(ok)); }).second, "") << ok;
  EXPECT_EQ(file_error([&] { check_label_target(path("label.stl")); }).second,
            "a label map is written as NRRD (.nrrd) or NIfTI (.nii, .nii.gz)");
  EXPECT_FALSE(fs::exists(path("surface.stl")));  // checking writes nothing
}

TEST(ExportRules, TheLiveFitsSurfaceStandsInOnlyForTheSameFit) {
  const Session s = demo_session();
  FittedSurface live{s.contours, s.fit, s.uncertainty_mm, cube_sphere(4, 10.0)};
  ASSERT_TRUE(reusable_surface(s, s.fit.levels, live));
  EXPECT_EQ(reusable_surface(s, s.fit.levels, live)->V, live.mesh.V);
  EXPECT_FALSE(reusable_surface(s, s.fit.levels + 1, live));  // another level
  FittedSurface moved = live;
  moved.contours[0].points[0].x() += 0.5;
  EXPECT_FALSE(reusable_surface(s, s.fit.levels, moved));
  FittedSurface stiffer = live;
  stiffer.options.resolution += 1;
  EXPECT_FALSE(reusable_surface(s, s.fit.levels, stiffer));
  FittedSurface sigma = live;
  sigma.uncertainty_mm = s.uncertainty_mm.value_or(1.0) + 0.5;
  EXPECT_FALSE(reusable_surface(s, s.fit.levels, sigma));
}

TEST_F(ExportJobs, AGivenSurfaceIsWrittenInItsSpaceAndReadsBackEqual) {
  const vspring::QuadMesh sphere = cube_sphere(8, 12.0, Eigen::RowVector3d(10, -20, 35));
  for (io::Space space : {io::Space::LPS, io::Space::RAS}) {
    const std::string out = path(std::string("surface-") + io::space_name(space) + ".obj");
    MeshExportOptions o;
    o.space = space;
    const ExportJobResult r = export_mesh_job(Session{}, o, out, {}, sphere);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_FALSE(r.refused || r.cancelled);
    EXPECT_EQ(r.message.rfind("Exported " + out + " (", 0), 0u) << r.message;
    EXPECT_NE(r.message.find("the live fit's surface"), std::string::npos) << r.message;
    EXPECT_EQ(io::read_mesh_space(out), space);
    const vspring::TriMesh back = io::read_mesh(out);
    ASSERT_EQ(back.V.rows(), sphere.V.rows());
    EXPECT_LT((back.V - mesh_in_space(sphere, space).V).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_TRUE(vspring::mesh_stats(back).watertight());
  }
}

TEST_F(ExportJobs, ARefusedSurfaceWritesNothingAndLeavesAnExistingFile) {
  vspring::QuadMesh open = cube_sphere(6, 10.0);
  open.F.conservativeResize(open.F.rows() - 1, 4);
  const std::string out = path("existing.stl");
  std::ofstream(out) << "previous";
  const ExportJobResult r = export_mesh_job(Session{}, {}, out, {}, open);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(r.message.rfind(out + ": export refused: not watertight", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("; nothing written"), std::string::npos);
  EXPECT_EQ(bytes(out), "previous");
  const ExportJobResult bad = export_mesh_job(Session{}, {}, path("surface.xyz"), {}, cube_sphere(6, 10.0));
  EXPECT_FALSE(bad.ok || bad.refused);
  EXPECT_EQ(bad.message.rfind(path("surface.xyz") + ": ", 0), 0u) << bad.message;
}

TEST_F(ExportJobs, TheSessionIsFittedReportingProgressAndACancelWritesNothing) {
  const Session s = demo_session();
  MeshExportOptions o;
  o.levels = 0;
  std::vector<double> seen;
  const ExportJobResult r = export_mesh_job(s, o, path("fitted.ply"), [&](double f) {
    seen.push_back(f);
    return true;
  });
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NE(r.message.find("fitted for the export"), std::string::npos) << r.message;
  EXPECT_TRUE(r.check.ok());
  EXPECT_EQ(r.check.stats.faces, 6 * s.fit.resolution * s.fit.resolution);  // levels 0: the template's quads
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_GE(seen.front(), 0.0);
  EXPECT_LE(seen.back(), 1.0);
  EXPECT_TRUE(fs::exists(path("fitted.ply")));

  const ExportJobResult c = export_mesh_job(s, o, path("cancelled.ply"), [](double) { return false; });
  EXPECT_TRUE(c.cancelled);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.message, path("cancelled.ply") + ": export cancelled; nothing written");
  EXPECT_FALSE(fs::exists(path("cancelled.ply")));

  Session one = s;
  one.contours.resize(1);
  const ExportJobResult f = export_mesh_job(one, o, path("one.stl"));
  EXPECT_TRUE(f.refused);
  EXPECT_NE(f.message.find(": cannot fit a surface to the contours: "), std::string::npos) << f.message;
  EXPECT_FALSE(fs::exists(path("one.stl")));
}

TEST_F(ExportJobs, ALabelMapHoldsTheSurfacesVolumeOnTheImagesGrid) {
  const Eigen::Vector3d c(-5, 8, 30);
  const vspring::QuadMesh sphere = cube_sphere(16, 9.0, c.transpose());
  VoxelGrid g;
  g.direction = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  g.spacing = Eigen::Vector3d(0.5, 0.6, 0.7);
  g.size = {48, 40, 34};
  g.origin = c - g.direction * g.spacing.cwiseProduct(Eigen::Vector3d(47, 39, 33) / 2.0);
  const std::string out = path("label.nrrd");
  const ExportJobResult r = export_label_job(Session{}, g, out, {}, sphere);
  ASSERT_TRUE(r.ok) << r.message;
  const double surface_mm3 = r.check.stats.signed_volume_mm3;
  EXPECT_NEAR(r.labelled_voxels * g.spacing.prod(), surface_mm3, 0.03 * surface_mm3);
  const Volume back = io::read_image(out);
  EXPECT_EQ(back.grid.size, g.size);
  EXPECT_LT((back.grid.origin - g.origin).norm(), 1e-4);
  EXPECT_LT((back.grid.direction - g.direction).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((back.grid.spacing - g.spacing).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(std::count(back.data.begin(), back.data.end(), 1.0f), r.labelled_voxels);
  EXPECT_EQ(std::count(back.data.begin(), back.data.end(), 0.0f), g.count() - r.labelled_voxels);

  vspring::QuadMesh open = sphere;
  open.F.conservativeResize(open.F.rows() - 1, 4);
  const ExportJobResult refused = export_label_job(Session{}, g, path("refused.nrrd"), {}, open);
  EXPECT_TRUE(refused.refused);
  EXPECT_FALSE(fs::exists(path("refused.nrrd")));
}
