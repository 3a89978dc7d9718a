// Every curated sample in data/synthetic/ loads, fits to a valid surface,
// and (where its true surface is beside it) lands close to the truth.
#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "core/geometry/surface_distance.h"
#include "io/mesh_io.h"
#include "io/session_json.h"
#include "vspring/deform.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using namespace trusmesh;

TEST(SyntheticData, EverySessionFitsToAValidSurface) {
  const fs::path dir = fs::path(TRUSMESH_SOURCE_DIR) / "data" / "synthetic";
  int sessions = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const Session s = io::read_session(e.path().string());
    ASSERT_GE(s.contours.size(), 2u) << e.path();
    vspring::FitOptions o = s.has_fit ? s.fit : vspring::FitOptions{};
    const vspring::FitResult r = vspring::fit_contours(to_fit_input(s), o);
    const vspring::TriMesh tri = vspring::triangulate(r.mesh);
    const MeshCheck c = check_mesh(tri);
    EXPECT_TRUE(c.ok()) << e.path();
    EXPECT_EQ(c.stats.euler, 2) << e.path();
    // demo-session.json <-> demo-truth.stl
    std::string stem = e.path().stem().string();
    const auto dash = stem.find('-');
    const fs::path truth = dir / (stem.substr(0, dash) + "-truth.stl");
    if (fs::exists(truth)) {
      const DistanceStats d = symmetric_distance(io::read_mesh(truth.string()), tri, 4.0);
      std::printf("%s: mean %.3f mm, Hausdorff %.3f mm against %s\n", e.path().filename().c_str(), d.mean, d.max,
                  truth.filename().c_str());
      EXPECT_LE(d.mean, 0.2) << e.path();
      EXPECT_LE(d.max, 1.5) << e.path();
    }
    ++sessions;
  }
  EXPECT_GE(sessions, 1) << "no sessions in " << dir;
}
