// The committed demo phantom (data/synthetic/phantom/): the session names
// volume.mha with its SHA-256, its contours lie near truth.stl (they were
// drawn on the true boundary) and inside the volume, and `trusmesh fit` on
// the session followed by `trusmesh eval` against truth.stl lands close to
// the truth. The measured error is printed (docs/validation.md quotes it).
#include "support/cli_run.h"

#include "core/session/session.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/volume.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/session_image.h"
#include "io/session_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

using namespace trusmesh;
using trusmesh::testing::CliResult;
using trusmesh::testing::repo_file;
using trusmesh::testing::sh_quote;

namespace {

const std::string kDir = repo_file("data/synthetic/phantom");
class PhantomData : public trusmesh::testing::CliTest {};

}  // namespace

TEST_F(PhantomData, SessionChecksumMatchesVolume) {
  const Session s = io::read_session(kDir + "/session.json");
  ASSERT_TRUE(s.image.has_value());
  EXPECT_EQ(s.image->path, "volume.mha");
  EXPECT_EQ(s.image->sha256.size(), 64u);
  EXPECT_EQ(s.image->sha256, io::sha256_file(kDir + "/volume.mha"));
  const io::LoadedSession loaded = io::load_session(kDir + "/session.json", true);
  EXPECT_EQ(loaded.image.status, io::ImageStatus::Ok) << loaded.image.message;
  EXPECT_TRUE(loaded.image.verified);
}

TEST_F(PhantomData, ContoursLieNearTheTruthAndInsideTheVolume) {
  const Session s = io::read_session(kDir + "/session.json");
  const vspring::TriMesh truth = io::read_mesh(kDir + "/truth.stl");
  const Volume vol = io::read_image(kDir + "/volume.mha");
  const SurfaceDistance dist(truth);
  ASSERT_GE(s.contours.size(), 10u);
  std::vector<double> d;
  for (const Contour& c : s.contours) {
    ASSERT_TRUE(c.plane.has_value()) << "contour " << c.id;
    for (const Eigen::Vector3d& p : c.points) {
      d.push_back(dist.distance(p));
      EXPECT_LE(std::abs(c.plane->normal.dot(p - c.plane->origin)), 1e-6) << "contour " << c.id;
      const Eigen::Vector3d ijk = vol.world_to_index(p);
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(ijk(a), 0.0) << "contour " << c.id << " leaves the volume";
        EXPECT_LE(ijk(a), vol.grid.size[a] - 1.0) << "contour " << c.id << " leaves the volume";
      }
    }
  }
  const DistanceStats st = distance_stats(d);
  std::printf("phantom session: %zu contours, %ld points, distance to truth.stl mean %.4f mm, max %.4f mm\n",
              s.contours.size(), st.samples, st.mean, st.max);
  EXPECT_LE(st.max, 0.1);
}

TEST_F(PhantomData, FitThenEvalAgainstTruth) {
  const std::string out = path("fit.stl");
  const CliResult fit = run("fit " + sh_quote(kDir + "/session.json") + " -o " + sh_quote(out));
  ASSERT_EQ(fit.code, 0) << fit.err;
  const CliResult ev = run("eval --json " + sh_quote(kDir + "/truth.stl") + " " + sh_quote(out));
  ASSERT_EQ(ev.code, 0) << ev.err;
  const nlohmann::json j = nlohmann::json::parse(ev.out);
  std::printf("phantom: %s\nphantom: fit vs truth.stl: mean %.3f mm, p50 %.3f, p95 %.3f, Hausdorff %.3f mm, Dice %.4f, "
              "volume %.2f vs %.2f mL (%+.2f %%)\n",
              fit.out.c_str(), j["mean_mm"].get<double>(), j["p50_mm"].get<double>(), j["p95_mm"].get<double>(),
              j["hausdorff_mm"].get<double>(), j["dice"].get<double>(), j["volume_mesh_ml"].get<double>(),
              j["volume_truth_ml"].get<double>(), j["volume_diff_pct"].get<double>());
  // The seed's bar for 20-30 partial contours is 1 mm mean / 2 mm max; 15
  // contours drawn where the boundary is visible should meet the mean.
  EXPECT_LT(j["mean_mm"].get<double>(), 1.0);
  EXPECT_LT(j["hausdorff_mm"].get<double>(), 4.0);
  EXPECT_GT(j["dice"].get<double>(), 0.9);
}
