// End-to-end tests of the `trusmesh` command line (the binary at
// TRUSMESH_CLI): exit codes, the one-line "error: FILE: ..." contract, the
// fit report, and that failures never touch an existing output.
#include "core/session/session.h"
#include "io/session_json.h"
#include "support/cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using trusmesh::testing::CliResult;
using trusmesh::testing::slurp;
using Result = CliResult;

std::string quoted(const std::string& s) { return trusmesh::testing::sh_quote(s); }

/// A fresh temporary folder per test, removed afterwards (tests/support/cli_run.h).
class Cli : public trusmesh::testing::CliTest {
 protected:
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
    return path(name);
  }

  /// A session of closed loops cut from an ellipsoid (semi-axes 20, 15, 12
  /// mm): five planes z = const and three x = const.
  std::string good_session(const std::string& name = "session.json") const {
    trusmesh::Session s;
    const Eigen::Vector3d r(20, 15, 12);
    int id = 1;
    const auto loop = [&](int axis, double t) {
      trusmesh::Contour c;
      c.id = id++;
      c.closed = true;
      const double scale = std::sqrt(1 - (t / r[axis]) * (t / r[axis]));
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < 48; ++i) {
        const double a = 2 * M_PI * i / 48;
        Eigen::Vector3d p;
        p[axis] = t;
        p[u] = r[u] * scale * std::cos(a);
        p[v] = r[v] * scale * std::sin(a);
        c.points.push_back(p + Eigen::Vector3d(5, -3, 40));
      }
      trusmesh::Plane plane;
      plane.origin = c.points[0];
      plane.normal = Eigen::Vector3d::Unit(axis);
      c.plane = plane;
      s.contours.push_back(c);
    };
    for (double z : {-8.0, -4.0, 0.0, 4.0, 8.0}) loop(2, z);
    for (double x : {-12.0, 0.0, 12.0}) loop(0, x);
    s.has_fit = true;
    s.fit.resolution = 6;
    s.fit.levels = 0;
    trusmesh::io::write_session(path(name), s);
    return path(name);
  }
};

std::string session_text(const std::string& contours, int version = 1) {
  return R"({"format": "trusmesh.session", "version": )" + std::to_string(version) + R"(, "contours": )" + contours + "}";
}

using trusmesh::testing::expect_bad_input;

}  // namespace

// ------------------------------------------------------------ fit

TEST_F(Cli, FitWritesMeshAndReport) {
  const std::string session = good_session();
  const std::string mesh = path("out.stl"), report = path("report.json");
  const Result r = run("fit " + quoted(session) + " -o " + quoted(mesh) + " --resolution 5 --levels 1 --report " + quoted(report));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_GT(fs::file_size(mesh), 84u);
  EXPECT_EQ(r.out.rfind("fit: 8 contours (384 points) -> ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find(", watertight, 0 self-intersections"), std::string::npos) << r.out;
  std::istringstream err(r.err);
  for (std::string line; std::getline(err, line);) EXPECT_EQ(line.rfind("warning: ", 0), 0u) << line;

  const auto j = nlohmann::json::parse(slurp(report));
  for (const char* key : {"quads", "triangles", "vertices", "iterations", "fit_ms", "residual_rms_mm", "residual_max_mm",
                          "volume_ml", "area_mm2", "watertight", "self_intersections", "converged", "contours",
                          "contour_points", "contour_ids", "contour_uncertainty_mm", "contour_weights", "conflicts",
                          "warnings", "options", "session", "output", "trusmesh_version"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["options"].contains("uncertainty_mm"));
  EXPECT_EQ(j["contour_ids"], nlohmann::json({1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(j["quads"], 6 * 5 * 5 * 4);  // --resolution 5, --levels 1 override the session's 6 and 0
  EXPECT_EQ(j["triangles"], 2 * 6 * 5 * 5 * 4);
  EXPECT_EQ(j["options"]["resolution"], 5);
  EXPECT_EQ(j["options"]["levels"], 1);
  EXPECT_EQ(j["contours"], 8);
  EXPECT_EQ(j["contour_points"], 384);
  EXPECT_EQ(j["watertight"], true);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["session"], session);
  EXPECT_EQ(j["output"], mesh);
  // The ellipsoid's volume is 4/3 pi 20 15 12 mm^3 = 15.08 mL.
  EXPECT_NEAR(j["volume_ml"].get<double>(), 15.08, 1.5);
}

TEST_F(Cli, FitWritesEveryFormat) {
  const std::string session = good_session();
  for (const char* ext : {".obj", ".ply", ".vtp", ".STL"}) {
    const std::string mesh = path(std::string("out") + ext);
    const Result r = run("fit " + quoted(session) + " -o " + quoted(mesh));
    EXPECT_EQ(r.code, 0) << ext << ": " << r.err;
    EXPECT_TRUE(fs::exists(mesh)) << ext;
  }
}

TEST_F(Cli, FitBadInputsExitTwoNamingTheFile) {
  const std::string out = path("out.stl");
  const std::string missing = path("missing.json");
  expect_bad_input(run("fit " + quoted(missing) + " -o " + quoted(out)), missing);

  const std::string invalid = write("invalid.json", "{\"format\": \"trusmesh.session\",\n \"version\": 1,, }");
  expect_bad_input(run("fit " + quoted(invalid) + " -o " + quoted(out)), invalid);

  const std::string newer = write("newer.json", session_text("[]", 3));
  const Result rn = run("fit " + quoted(newer) + " -o " + quoted(out));
  expect_bad_input(rn, newer);
  EXPECT_NE(rn.err.find("newer than this program understands"), std::string::npos) << rn.err;

  const std::string one_point = write("one_point.json", session_text(R"([{"points": [[1, 2, 3]]}])"));
  const Result r1 = run("fit " + quoted(one_point) + " -o " + quoted(out));
  expect_bad_input(r1, one_point);
  EXPECT_NE(r1.err.find("contours[0].points"), std::string::npos) << r1.err;

  // Valid file, but the fitter refuses it (one contour): InputError -> "error: SESSION: ..."
  const std::string too_few = write("too_few.json", session_text(R"([{"points": [[0, 0, 0], [1, 0, 0], [0, 1, 1]]}])"));
  const Result rf = run("fit " + quoted(too_few) + " -o " + quoted(out));
  expect_bad_input(rf, too_few);
  EXPECT_EQ(rf.err.rfind("error: " + too_few + ": ", 0), 0u) << rf.err;

  const std::string session = good_session();
  const std::string bad_ext = path("out.xyz");
  expect_bad_input(run("fit " + quoted(session) + " -o " + quoted(bad_ext)), bad_ext);
  EXPECT_FALSE(fs::exists(bad_ext));

  const std::string no_folder = path("no/such/folder/out.stl");
  expect_bad_input(run("fit " + quoted(session) + " -o " + quoted(no_folder)), no_folder);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, FitFailureLeavesExistingOutputUntouched) {
  const std::string out = write("out.stl", "precious bytes\n");
  const std::string report = write("report.json", "{\"old\": true}\n");
  const std::string bad = write("bad.json", session_text(R"([{"points": [[1, 2, 3]]}])"));
  EXPECT_EQ(run("fit " + quoted(bad) + " -o " + quoted(out) + " --report " + quoted(report)).code, 2);
  // All points on one plane: the fitter refuses it after reading.
  const std::string flat = write("flat.json", session_text(R"([{"points": [[0, 0, 0], [10, 0, 0], [10, 10, 0]]},
                                                             {"points": [[0, 5, 0], [5, 10, 0], [0, 10, 0]]}])"));
  EXPECT_EQ(run("fit " + quoted(flat) + " -o " + quoted(out) + " --report " + quoted(report)).code, 2);
  EXPECT_EQ(slurp(out), "precious bytes\n");
  EXPECT_EQ(slurp(report), "{\"old\": true}\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 6);  // no temporaries left
}

TEST_F(Cli, FitOptionsAreRangeChecked) {
  const std::string session = good_session();
  const Result r = run("fit " + quoted(session) + " -o " + quoted(path("o.stl")) + " --resolution 100");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(path("o.stl")));
}

// ------------------------------------------------------------ check

TEST_F(Cli, CheckWrittenStlIsValid) {
  const std::string mesh = path("out.stl");
  ASSERT_EQ(run("fit " + quoted(good_session()) + " -o " + quoted(mesh)).code, 0);
  const Result r = run("check " + quoted(mesh));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("watertight: yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Euler characteristic: 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("self-intersections: 0"), std::string::npos) << r.out;

  const Result rj = run("check --json " + quoted(mesh));
  EXPECT_EQ(rj.code, 0);
  const auto j = nlohmann::json::parse(rj.out);
  EXPECT_EQ(j["watertight"], true);
  EXPECT_EQ(j["euler"], 2);
  EXPECT_GT(j["volume_ml"].get<double>(), 10.0);
}

TEST_F(Cli, CheckMeshWithHoleExitsOne) {
  // A unit cube, outward quads, without its top face.
  const std::string obj = write("open_cube.obj",
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                "f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  const Result r = run("check " + quoted(obj));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("watertight: no"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4 boundary edges"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(run("check --json " + quoted(obj)).out);
  EXPECT_EQ(j["watertight"], false);
  EXPECT_EQ(j["boundary_edges"], 4);
}

TEST_F(Cli, CheckClosedCubeExitsZero) {
  const std::string obj = write("cube.obj",
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                "f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n");
  const Result r = run("check " + quoted(obj));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("volume: 0.001 mL"), std::string::npos) << r.out;
}

TEST_F(Cli, CheckUnreadableExitsTwo) {
  std::mt19937 rng(7);
  std::string junk(1000, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  const std::string stl = write("junk.stl", junk);
  expect_bad_input(run("check " + quoted(stl)), stl);
  const std::string missing = path("missing.ply");
  expect_bad_input(run("check " + quoted(missing)), missing);
  const std::string ext = write("mesh.txt", "hello");
  expect_bad_input(run("check " + quoted(ext)), ext);
}

// ------------------------------------------------------------ the app itself

TEST_F(Cli, Version) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("trusmesh ", 0), 0u) << r.out;
}

TEST_F(Cli, ParseErrorsExitTwo) {
  for (const char* args : {"", "frobnicate", "fit", "fit a.json", "check", "fit a.json -o b.stl --levels x"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << args << ": " << r.err;
  }
}

TEST_F(Cli, HelpExitsZero) {
  const Result r = run("fit --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--resolution"), std::string::npos) << r.out;
}
