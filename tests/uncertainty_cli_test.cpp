// `trusmesh fit` and contour uncertainty (issue 10): --uncertainty MM
// overrides the session's default sigma (a contour's own still wins) and is
// reported in the --report's options; a bad value exits 2; the summary line
// ends with ", no conflicts" or ", N conflicts (largest X mm, contours A and
// B)"; the report's "conflicts" name contours by their session ids.
//
// The sessions here are closed loops cut from an ellipsoid (world mm) on
// planes z, x and y = const, with session ids 11, 12, ... (neither 0- nor
// 1-based positions, so that a message using positions shows).
#include "support/cli_run.h"

#include "core/session/session.h"
#include "io/session_json.h"
#include "vspring/deform.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

using namespace trusmesh;
using namespace trusmesh::testing;  // tests/support

namespace {

const std::string kDemo = repo_file("data/synthetic/demo-session.json");

const Eigen::Vector3d kCentre(5, -3, 40);  // world mm
const Eigen::Vector3d kRadii(20, 15, 12);  // semi-axes, mm
constexpr int kFirstId = 11;
constexpr int kLoopPoints = 48;
constexpr int kDisplacedIndex = 2;  // the z = 0 loop
constexpr int kDisplacedId = kFirstId + kDisplacedIndex;
constexpr double kDisplacementMm = 12;

/// How the z = 0 loop is displaced at parameter angle `a` (radians): by
/// kDisplacementMm along its outward in-plane normal for a in [45, 135]
/// degrees (the +y side, where the x = const loops cross it), ramping to 0
/// over the 10 degrees either side, 0 elsewhere.
double displacement(double a) {
  const double deg = a * 180 / M_PI;
  const double d = std::abs(deg - 90);
  if (d <= 45) return kDisplacementMm;
  if (d >= 55) return 0;
  const double t = (55 - d) / 10;  // 0 -> 1
  return kDisplacementMm * t * t * (3 - 2 * t);
}

/// The ellipsoid's loops on z = -8, -4, 0, 4, 8, x = -12, -6, 0, 6, 12 and
/// y = -8, 0, 8 (13 closed contours, 48 points each, world mm), ids 11-23.
/// `displaced`: the z = 0 loop is moved outward over part of its length
/// (displacement()). `noise_mm` > 0: every point moves along its loop's
/// in-plane normal by Gaussian noise of that sigma (fixed seed).
Session ellipsoid_session(bool displaced, double noise_mm = 0) {
  Session s;
  std::mt19937 rng(20240610);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int index = 0;
  const auto loop = [&](int axis, double t) {
    Contour c;
    c.id = kFirstId + index;
    c.closed = true;
    const double scale = std::sqrt(1 - (t / kRadii[axis]) * (t / kRadii[axis]));
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int i = 0; i < kLoopPoints; ++i) {
      const double a = 2 * M_PI * i / kLoopPoints;
      Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
      p[axis] = t;
      p[u] = kRadii[u] * scale * std::cos(a);
      p[v] = kRadii[v] * scale * std::sin(a);
      n[u] = std::cos(a) / kRadii[u];  // the in-plane outward normal
      n[v] = std::sin(a) / kRadii[v];
      n.normalize();
      double off = noise_mm > 0 ? noise_mm * gauss(rng) : 0;
      if (displaced && index == kDisplacedIndex) off += displacement(a);
      c.points.push_back(kCentre + p + off * n);
    }
    Plane plane;
    plane.origin = kCentre + Eigen::Vector3d::Unit(axis) * t;
    plane.normal = Eigen::Vector3d::Unit(axis);
    c.plane = plane;
    s.contours.push_back(c);
    ++index;
  };
  for (double z : {-8.0, -4.0, 0.0, 4.0, 8.0}) loop(2, z);
  for (double x : {-12.0, -6.0, 0.0, 6.0, 12.0}) loop(0, x);
  for (double y : {-8.0, 0.0, 8.0}) loop(1, y);
  s.has_fit = true;
  s.fit.resolution = 8;
  s.fit.levels = 0;
  return s;
}

/// The summary line's conflicts part: ", no conflicts" or
/// ", N conflict(s) (largest X.Y mm, contours A and B)", at the end.
const std::regex kConflictsTail(R"(, (no conflicts|(\d+) conflicts? \(largest (\d+\.\d) mm, contours (\d+) and (\d+)\))\n$)");

class UncertaintyCli : public trusmesh::testing::CliTest {
 protected:
  /// Runs `fit SESSION -o out.stl --report report.json EXTRA`; returns the
  /// result and, if it succeeded, the parsed report in `report`.
  CliResult fit(const std::string& session, const std::string& extra, nlohmann::json* report = nullptr) {
    const std::string out = path("out.stl"), rep = path("report.json");
    std::filesystem::remove(rep);
    const CliResult r = run("fit " + sh_quote(session) + " -o " + sh_quote(out) + " --report " + sh_quote(rep) + " " + extra);
    if (report && r.code == 0) *report = nlohmann::json::parse(slurp(rep));
    return r;
  }
  std::string save(const std::string& name, const Session& s) {
    io::write_session(path(name), s);
    return path(name);
  }
};

}  // namespace

// ------------------------------------------------------------ --uncertainty

TEST_F(UncertaintyCli, OptionIsAcceptedAndReported) {
  for (const double mm : {0.0, 1.5}) {
    nlohmann::json j;
    const std::string text = mm == 0 ? "0" : "1.5";
    const CliResult r = fit(kDemo, "--levels 0 --uncertainty " + text, &j);
    ASSERT_EQ(r.code, 0) << text << ": " << r.out << r.err;
    EXPECT_EQ(j["options"]["uncertainty_mm"], mm) << text;
    ASSERT_EQ(j["contour_uncertainty_mm"].size(), 15u);
    for (const auto& sigma : j["contour_uncertainty_mm"]) EXPECT_EQ(sigma, mm) << text;
  }
}

// Issue 20: without --uncertainty or a session default, sigma comes from the
// contours' crossings (the demo's contours are exact cuts: about 0), is
// reported, and every contour without its own is fitted with it.
TEST_F(UncertaintyCli, WithoutOptionOrSessionDefaultSigmaIsEstimatedFromTheContours) {
  nlohmann::json j;
  const CliResult r = fit(kDemo, "--levels 0", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(j["options"]["uncertainty_mm"].is_null());
  EXPECT_EQ(j["uncertainty_source"], "estimated");
  ASSERT_TRUE(j["uncertainty_estimated_mm"].is_number());
  const double est = j["uncertainty_estimated_mm"].get<double>();
  EXPECT_LT(est, 0.1);
  EXPECT_GE(j["uncertainty_crossings"].get<int>(), 5);
  for (const auto& sigma : j["contour_uncertainty_mm"]) EXPECT_EQ(sigma.get<double>(), est);
  EXPECT_NE(r.out.find("sigma " + std::string(j["uncertainty_estimated_mm"].get<double>() < 0.005 ? "0.00" : "")), std::string::npos)
      << r.out;
  EXPECT_TRUE(j["set_aside"].is_array());
  EXPECT_TRUE(j["not_reached"].is_array());
  EXPECT_TRUE(j["set_aside"].empty());
  EXPECT_TRUE(j["not_reached"].empty());
}

TEST_F(UncertaintyCli, ReportHasIdsSigmasWeightsAndConflicts) {
  nlohmann::json j;
  const CliResult r = fit(kDemo, "--levels 0", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Session s = io::read_session(kDemo);
  ASSERT_EQ(j["contour_ids"].size(), s.contours.size());
  for (size_t i = 0; i < s.contours.size(); ++i) EXPECT_EQ(j["contour_ids"][i], s.contours[i].id) << i;
  EXPECT_EQ(j["contour_uncertainty_mm"].size(), s.contours.size());
  EXPECT_EQ(j["contour_weights"].size(), s.contours.size());
  ASSERT_TRUE(j.contains("conflicts"));
  EXPECT_TRUE(j["conflicts"].is_array());
  // The session's "fit" keys, plus the default sigma used.
  EXPECT_EQ(j["options"].size(), 12u) << j["options"].dump();
}

TEST_F(UncertaintyCli, ContourValueWinsOverOptionAndSessionDefault) {
  Session s = ellipsoid_session(false);
  s.uncertainty_mm = 1.0;
  s.contours[1].uncertainty_mm = 0.25;
  s.contours[4].uncertainty_mm = 0.0;
  const std::string file = save("defaults.json", s);
  const auto expect_sigmas = [&](const nlohmann::json& j, double others) {
    ASSERT_EQ(j["contour_uncertainty_mm"].size(), s.contours.size());
    for (size_t i = 0; i < s.contours.size(); ++i)
      EXPECT_EQ(j["contour_uncertainty_mm"][i], i == 1 ? 0.25 : i == 4 ? 0.0 : others) << i;
  };

  nlohmann::json j;
  ASSERT_EQ(fit(file, "", &j).code, 0);
  EXPECT_EQ(j["options"]["uncertainty_mm"], 1.0);  // the session's default
  expect_sigmas(j, 1.0);

  ASSERT_EQ(fit(file, "--uncertainty 2", &j).code, 0);
  EXPECT_EQ(j["options"]["uncertainty_mm"], 2.0);  // --uncertainty replaces the session's default
  expect_sigmas(j, 2.0);
  // The session file itself is not changed by a fit.
  EXPECT_EQ(*io::read_session(file).uncertainty_mm, 1.0);
}

TEST_F(UncertaintyCli, BadOptionExitsTwoWithAMessage) {
  const std::string out = path("out.stl");
  for (const char* bad : {"-1", "-0.5", "abc", "nan", "inf", "1mm"}) {
    const CliResult r = run("fit " + sh_quote(kDemo) + " -o " + sh_quote(out) + " --uncertainty " + sh_quote(bad));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out << r.err;
    EXPECT_EQ(r.out, "") << bad;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--uncertainty"), std::string::npos) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << bad;
  }
}

TEST_F(UncertaintyCli, BadSessionValueNamesTheFileAndThePath) {
  Session s = ellipsoid_session(false);
  std::string text = io::serialize_session(s);
  const std::string key = "\"closed\": true,";
  text.replace(text.find(key), key.size(), key + " \"uncertainty_mm\": -2,");
  const std::string file = path("negative.json");
  std::ofstream(file) << text;
  const CliResult r = fit(file, "");
  expect_bad_input(r, file);
  EXPECT_NE(r.err.find(file + ": contours[0].uncertainty_mm: must be >= 0, got -2"), std::string::npos) << r.err;
}

// ------------------------------------------------------------ conflicts in the summary and the report

TEST_F(UncertaintyCli, DemoSessionSummaryEndsWithNoConflicts) {
  nlohmann::json j;
  const CliResult r = fit(kDemo, "", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const std::string tail = ", no conflicts\n";
  ASSERT_GE(r.out.size(), tail.size());
  EXPECT_EQ(r.out.substr(r.out.size() - tail.size()), tail) << r.out;
  EXPECT_TRUE(j["conflicts"].empty()) << j["conflicts"].dump();
}

TEST_F(UncertaintyCli, CleanSessionHasNoConflicts) {
  nlohmann::json j;
  const CliResult r = fit(save("clean.json", ellipsoid_session(false)), "", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, kConflictsTail)) << r.out;
  EXPECT_EQ(m[1], "no conflicts") << r.out;
  EXPECT_TRUE(j["conflicts"].empty()) << j["conflicts"].dump();
}

// On this small ellipsoid the 12 mm displaced stretch, partly set aside,
// would fold the 384-quad surface (41 self-intersections before the fold
// guard of vspring/deform.cpp stiffened it).
TEST_F(UncertaintyCli, DisplacedContourStillGivesAValidSurface) {
  nlohmann::json j;
  const CliResult r = fit(save("displaced.json", ellipsoid_session(true)), "", &j);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
}

// Depends on the local robust weights of issue 10's solver (vspring/deform.cpp).
TEST_F(UncertaintyCli, CleanButNoisySessionHasNoConflicts) {
  Session s = ellipsoid_session(false, 0.5);  // noise at the stated sigma
  s.uncertainty_mm = 0.5;
  nlohmann::json j;
  const CliResult r = fit(save("noisy.json", s), "", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(j["conflicts"].empty()) << j["conflicts"].dump();
  EXPECT_NE(r.out.find(", no conflicts\n"), std::string::npos) << r.out;
}

// Depends on the conflicts of issue 10's solver (vspring/deform.cpp).
TEST_F(UncertaintyCli, DisplacedContourIsReportedUnderItsSessionId) {
  const Session s = ellipsoid_session(true);
  nlohmann::json j;
  const CliResult r = fit(save("displaced.json", s), "", &j);
  ASSERT_EQ(r.code, 0) << r.out << r.err;  // still a valid surface

  ASSERT_FALSE(j["conflicts"].empty()) << r.out;
  for (const auto& c : j["conflicts"]) {
    SCOPED_TRACE(c.dump());
    ASSERT_EQ(c["contours"].size(), 2u);
    const int a = c["contours"][0], b = c["contours"][1];
    EXPECT_LT(a, b);
    EXPECT_TRUE(a == kDisplacedId || b == kDisplacedId);  // session ids, not positions
    EXPECT_EQ(c["downweighted"], kDisplacedId);
    EXPECT_GT(c["gap_mm"].get<double>(), 3.0);
    EXPECT_LT(c["gap_mm"].get<double>(), 15.0);
    // Where: the displaced stretch is on the loop's +y side, in z = 0 (world).
    ASSERT_EQ(c["at"].size(), 3u);
    EXPECT_GT(c["at"][1].get<double>(), kCentre.y() + 5);
    EXPECT_LT(std::abs(c["at"][2].get<double>() - kCentre.z()), 6.0);
    // Only the stretch that disagrees: drawn points 6-18 are displaced in
    // full (45-135 degrees), 5 and 19 in part; the rest are on the surface.
    ASSERT_EQ(c["points"].size(), 2u);
    const int first = c["points"][0], last = c["points"][1];
    EXPECT_LE(first, last);
    EXPECT_GE(first, 3);
    EXPECT_LE(last, 21);
  }
  const auto& largest = j["conflicts"][0];
  EXPECT_GT(largest["gap_mm"].get<double>(), 6.0);
  // Down-weighted, but only in part.
  const double w = j["contour_weights"][kDisplacedIndex];
  EXPECT_LT(w, 0.9);
  EXPECT_GT(w, 0.3);

  // The summary names the same contours, by id.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, kConflictsTail)) << r.out;
  ASSERT_NE(m[1], "no conflicts") << r.out;
  EXPECT_EQ(std::stoul(m[2]), j["conflicts"].size());
  EXPECT_TRUE(std::stoi(m[4]) == kDisplacedId || std::stoi(m[5]) == kDisplacedId) << r.out;
  EXPECT_EQ(std::stoi(m[4]), largest["contours"][0].get<int>()) << r.out;
  EXPECT_EQ(std::stoi(m[5]), largest["contours"][1].get<int>()) << r.out;
  char gap[32];
  std::snprintf(gap, sizeof gap, "%.1f", largest["gap_mm"].get<double>());
  EXPECT_EQ(m[3], gap) << r.out;
}
