// `trusmesh sample TRUTH --scheme {1,2,3} --count N`: each of the seed's
// sampling schemes produces what it says. Without noise every point lies on
// the truth (<= 0.05 mm) and on its contour's plane; scheme 1 cuts parallel
// yz planes (normal x) with full loops; scheme 2 full loops on oblique
// planes; scheme 3 one or two open arcs of 25-60 % of the plane's loop. The
// output is a version-1 session that loads. White noise stays in the plane
// and is the same stream as before hand noise existed; hand noise
// (--noise-kind hand) moves every point along its contour's in-plane normal
// only, by an offset of standard deviation --noise that is smooth along the
// arc over --noise-corr mm, and is deterministic for a seed.
#include "support/cli_run.h"

#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/geometry/surface_distance.h"
#include "io/mesh_io.h"
#include "io/session_image.h"
#include "io/session_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace trusmesh;
using namespace trusmesh::testing;  // tests/support

namespace {

const std::string kTruth = repo_file("data/synthetic/phantom/truth.stl");

class SampleCli : public trusmesh::testing::CliTest {
 protected:
  /// Runs `sample` and reads the session back (checking that it is v1 and loads).
  Session sample(int scheme, int count, const std::string& extra = "") {
    const std::string out = path("s" + std::to_string(scheme) + ".json");
    const CliResult r = run("sample " + sh_quote(kTruth) + " --scheme " + std::to_string(scheme) + " --count " +
                            std::to_string(count) + " " + extra + " -o " + sh_quote(out));
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("sample: scheme " + std::to_string(scheme)), std::string::npos) << r.out;
    const nlohmann::json j = nlohmann::json::parse(trusmesh::testing::slurp(out));
    EXPECT_EQ(j["format"], "trusmesh.session");
    EXPECT_EQ(j["version"], 1);
    EXPECT_EQ(j["units"], "mm");
    EXPECT_EQ(j["generated_by"]["scheme"], scheme);
    const io::LoadedSession loaded = io::load_session(out);
    EXPECT_EQ(loaded.image.status, io::ImageStatus::None);
    return loaded.session;
  }
};

double polyline_length(const std::vector<Eigen::Vector3d>& p, bool closed) {
  double l = 0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  if (closed && p.size() > 2) l += (p.front() - p.back()).norm();
  return l;
}

/// Per point of `noisy` (the same contours as `clean`, displaced): the offset
/// along the clean contour's in-plane normal (plane normal x tangent, central
/// difference, one-sided at open ends). Returns offsets per contour and the
/// largest part of any displacement that is not along that normal.
std::vector<std::vector<double>> normal_offsets(const Session& noisy, const Session& clean, double& off_normal) {
  std::vector<std::vector<double>> out;
  off_normal = 0;
  EXPECT_EQ(noisy.contours.size(), clean.contours.size());
  for (size_t k = 0; k < noisy.contours.size() && k < clean.contours.size(); ++k) {
    const Contour& a = noisy.contours[k];
    const Contour& b = clean.contours[k];
    EXPECT_EQ(a.points.size(), b.points.size()) << "contour " << a.id;
    if (a.points.size() != b.points.size() || !b.plane) continue;
    const size_t m = b.points.size();
    std::vector<double> o;
    for (size_t i = 0; i < m; ++i) {
      const size_t lo = i == 0 ? (b.closed ? m - 1 : 0) : i - 1, hi = i + 1 == m ? (b.closed ? 0 : m - 1) : i + 1;
      const Eigen::Vector3d nin = b.plane->normal.cross(b.points[hi] - b.points[lo]).normalized();
      const Eigen::Vector3d d = a.points[i] - b.points[i];
      o.push_back(d.dot(nin));
      off_normal = std::max(off_normal, (d - o.back() * nin).norm());
    }
    out.push_back(o);
  }
  return out;
}

double sd_of(const std::vector<double>& v, double* mean = nullptr) {
  double s = 0, q = 0;
  for (double x : v) s += x;
  const double m = s / static_cast<double>(v.size());
  for (double x : v) q += (x - m) * (x - m);
  if (mean) *mean = m;
  return std::sqrt(q / static_cast<double>(v.size() - 1));
}

double loop_length(const vspring::Points& loop) {
  double l = 0;
  for (Eigen::Index i = 0; i < loop.rows(); ++i) l += (loop.row((i + 1) % loop.rows()) - loop.row(i)).norm();
  return l;
}

/// Every contour has a unit-normal plane, every point lies on it and (with
/// `on_truth`) on the truth surface within 0.05 mm. Returns the largest
/// distance to the truth.
double check_points(const Session& s, const SurfaceDistance& truth, bool on_truth) {
  double worst = 0;
  for (const Contour& c : s.contours) {
    EXPECT_TRUE(c.plane.has_value()) << "contour " << c.id;
    if (!c.plane) continue;
    EXPECT_NEAR(c.plane->normal.norm(), 1.0, 1e-9);
    EXPECT_GE(c.points.size(), 4u);
    for (const Eigen::Vector3d& p : c.points) {
      EXPECT_LE(std::abs(c.plane->normal.dot(p - c.plane->origin)), 1e-6) << "contour " << c.id << " leaves its plane";
      const double d = truth.distance(p);
      worst = std::max(worst, d);
      if (on_truth) {
        EXPECT_LE(d, 0.05) << "contour " << c.id;
      }
    }
  }
  return worst;
}

}  // namespace

TEST_F(SampleCli, Scheme1FullLoopsOnParallelYzPlanes) {
  const vspring::TriMesh truth = io::read_mesh(kTruth);
  const SurfaceDistance dist(truth);
  const Session s = sample(1, 12);
  ASSERT_EQ(s.contours.size(), 12u);
  check_points(s, dist, true);
  std::vector<double> xs;
  for (const Contour& c : s.contours) {
    EXPECT_TRUE(c.closed);
    ASSERT_TRUE(c.plane);
    // normal +-x: the plane is parallel to yz
    EXPECT_NEAR(std::abs(c.plane->normal.x()), 1.0, 1e-12);
    for (const Eigen::Vector3d& p : c.points) EXPECT_NEAR(p.x(), c.plane->origin.x(), 1e-6);
    xs.push_back(c.plane->origin.x());
  }
  // distinct, evenly spaced planes
  std::sort(xs.begin(), xs.end());
  const double step = (xs.back() - xs.front()) / (xs.size() - 1);
  EXPECT_GT(step, 0.5);
  for (size_t i = 1; i < xs.size(); ++i) EXPECT_NEAR(xs[i] - xs[i - 1], step, 1e-6);
  // The planes span the central 70 % of the truth's x extent.
  const double extent = truth.V.col(0).maxCoeff() - truth.V.col(0).minCoeff();
  EXPECT_NEAR(xs.back() - xs.front(), 0.7 * extent, 0.01 * extent);
}

TEST_F(SampleCli, Scheme2FullLoopsOnObliquePlanes) {
  const vspring::TriMesh truth = io::read_mesh(kTruth);
  const SurfaceDistance dist(truth);
  const MeshSlicer slicer(truth);
  const Session s = sample(2, 10, "--seed 3");
  ASSERT_EQ(s.contours.size(), 10u);
  check_points(s, dist, true);
  std::vector<Eigen::Vector3d> normals;
  for (const Contour& c : s.contours) {
    EXPECT_TRUE(c.closed);
    ASSERT_TRUE(c.plane);
    // A full loop: as long as the plane's whole cut.
    const double full = loop_length(slicer.loop(*c.plane));
    EXPECT_NEAR(polyline_length(c.points, true), full, 0.02 * full) << "contour " << c.id;
    normals.push_back(c.plane->normal);
  }
  // Oblique: not one direction, and not the axes.
  int oblique = 0, parallel_pairs = 0;
  for (size_t a = 0; a < normals.size(); ++a) {
    oblique += normals[a].cwiseAbs().maxCoeff() < 0.99;
    for (size_t b = a + 1; b < normals.size(); ++b) parallel_pairs += std::abs(normals[a].dot(normals[b])) > 0.999;
  }
  EXPECT_GE(oblique, 8);
  EXPECT_LE(parallel_pairs, 1);
}

TEST_F(SampleCli, Scheme3PartialArcsOfAQuarterToSixtyPercent) {
  const vspring::TriMesh truth = io::read_mesh(kTruth);
  const SurfaceDistance dist(truth);
  const MeshSlicer slicer(truth);
  for (unsigned seed : {1u, 2u}) {
    SCOPED_TRACE(seed);
    const Session s = sample(3, 24, "--seed " + std::to_string(seed));
    ASSERT_EQ(s.contours.size(), 24u);  // exactly --count contours
    check_points(s, dist, true);
    std::map<std::string, std::vector<const Contour*>> by_plane;
    double lo = 1, hi = 0;
    for (const Contour& c : s.contours) {
      EXPECT_FALSE(c.closed) << "contour " << c.id;
      ASSERT_TRUE(c.plane);
      const double full = loop_length(slicer.loop(*c.plane));
      ASSERT_GT(full, 0) << "contour " << c.id << ": its plane misses the truth";
      const double f = polyline_length(c.points, false) / full;
      lo = std::min(lo, f);
      hi = std::max(hi, f);
      EXPECT_GE(f, 0.25 - 0.01) << "contour " << c.id;
      EXPECT_LE(f, 0.60 + 0.01) << "contour " << c.id;
      char key[160];
      std::snprintf(key, sizeof key, "%.9f %.9f %.9f %.9f", c.plane->normal.x(), c.plane->normal.y(), c.plane->normal.z(),
                    c.plane->normal.dot(c.plane->origin));
      by_plane[key].push_back(&c);
    }
    std::printf("scheme 3, seed %u: 24 arcs on %zu planes, %.0f-%.0f %% of their loops\n", seed, by_plane.size(), 100 * lo,
                100 * hi);
    // One or two arcs per plane, so 12..24 planes; and both kinds occur.
    EXPECT_GE(by_plane.size(), 12u);
    EXPECT_LT(by_plane.size(), 24u);
    int one = 0, two = 0;
    for (const auto& [key, cs] : by_plane) {
      EXPECT_LE(cs.size(), 2u) << key;
      one += cs.size() == 1;
      two += cs.size() == 2;
      if (cs.size() == 2) {
        // disjoint: no point of one arc within a spacing of the other
        double closest = 1e9;
        for (const auto& p : cs[0]->points)
          for (const auto& q : cs[1]->points) closest = std::min(closest, (p - q).norm());
        EXPECT_GT(closest, 0.5) << key;
      }
    }
    EXPECT_GT(two, 0);
  }
}

TEST_F(SampleCli, NoiseStaysInThePlane) {
  const vspring::TriMesh truth = io::read_mesh(kTruth);
  const SurfaceDistance dist(truth);
  const Session s = sample(3, 20, "--noise 0.8 --seed 5");
  ASSERT_EQ(s.contours.size(), 20u);
  const double worst = check_points(s, dist, false);
  std::vector<double> d;
  for (const Contour& c : s.contours)
    for (const auto& p : c.points) d.push_back(dist.distance(p));
  const DistanceStats st = distance_stats(d);
  // In-plane Gaussian, sigma 0.8 mm per axis: typical distance ~0.5 mm, not 0, not 5.
  EXPECT_GT(st.mean, 0.2);
  EXPECT_LT(st.mean, 1.2);
  EXPECT_LT(worst, 5.0);
  // The planes and arcs do not depend on the noise: the same seed without noise gives the same planes.
  const Session clean = sample(3, 20, "--seed 5");
  ASSERT_EQ(clean.contours.size(), s.contours.size());
  for (size_t i = 0; i < s.contours.size(); ++i) {
    EXPECT_NEAR((s.contours[i].plane->normal - clean.contours[i].plane->normal).norm(), 0.0, 1e-12);
    EXPECT_EQ(s.contours[i].points.size(), clean.contours[i].points.size());
  }
}

TEST_F(SampleCli, SameSeedSameSessionOtherSeedOtherPlanes) {
  const Session a = sample(2, 6, "--seed 9");
  const Session b = sample(2, 6, "--seed 9");
  const Session c = sample(2, 6, "--seed 10");
  ASSERT_EQ(a.contours.size(), b.contours.size());
  for (size_t i = 0; i < a.contours.size(); ++i) EXPECT_EQ(a.contours[i].points, b.contours[i].points);
  EXPECT_GT((a.contours[0].plane->normal - c.contours[0].plane->normal).norm(), 1e-6);
}

TEST_F(SampleCli, BadInputExitsTwoNamingTheFile) {
  expect_bad_input(run("sample " + sh_quote(path("missing.stl")) + " --scheme 1 --count 5 -o " + sh_quote(path("o.json"))),
                   path("missing.stl"));
  // An open surface: its cuts would not be loops.
  vspring::TriMesh open = io::read_mesh(kTruth);
  open.F.conservativeResize(open.F.rows() - 1, 3);
  io::write_mesh(path("open.stl"), open);
  expect_bad_input(run("sample " + sh_quote(path("open.stl")) + " --scheme 2 --count 5 -o " + sh_quote(path("o.json"))),
                   path("open.stl"));
  EXPECT_FALSE(std::filesystem::exists(path("o.json")));
  const CliResult r = run("sample " + sh_quote(kTruth) + " --scheme 4 --count 5 -o " + sh_quote(path("o.json")));
  EXPECT_EQ(r.code, 2);
}

TEST_F(SampleCli, HandNoiseIsASmoothOffsetAlongTheInPlaneNormal) {
  const vspring::TriMesh truth = io::read_mesh(kTruth);
  const SurfaceDistance dist(truth);
  const double sigma = 1.0;
  std::vector<double> offsets, steps, steps_short, to_truth;
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const std::string s = " --seed " + std::to_string(seed);
    const Session clean = sample(3, 40, s);
    const Session hand = sample(3, 40, s + " --noise 1 --noise-kind hand");
    const Session hand_short = sample(3, 40, s + " --noise 1 --noise-kind hand --noise-corr 1");
    check_points(hand, dist, false);  // every point stays on its contour's plane
    double off_normal = 0;
    for (const auto& o : normal_offsets(hand, clean, off_normal)) {
      offsets.insert(offsets.end(), o.begin(), o.end());
      for (size_t i = 1; i < o.size(); ++i) steps.push_back(o[i] - o[i - 1]);
    }
    EXPECT_LT(off_normal, 1e-9) << "a point moved along its contour or out of its plane";
    for (const auto& o : normal_offsets(hand_short, clean, off_normal))
      for (size_t i = 1; i < o.size(); ++i) steps_short.push_back(o[i] - o[i - 1]);
    EXPECT_LT(off_normal, 1e-9);
    for (const Contour& c : hand.contours)
      for (const auto& p : c.points) to_truth.push_back(dist.distance(p));
  }
  double mean = 0;
  const double sd = sd_of(offsets, &mean);
  // 120 arcs, ~11,000 points: the offset across the boundary has sd sigma, mean ~0.
  std::printf("hand noise sigma %.2f: offset mean %.3f, sd %.3f over %zu points; step sd %.3f (corr 5 mm), %.3f (corr 1 mm)\n",
              sigma, mean, sd, offsets.size(), sd_of(steps), sd_of(steps_short));
  EXPECT_NEAR(sd, sigma, 0.2 * sigma);
  EXPECT_LT(std::abs(mean), 0.25 * sigma);
  // Smooth along the arc: neighbouring points (0.5 mm apart) move nearly
  // together; with a shorter correlation length they move apart more
  // (Gaussian correlation: step sd = sigma sqrt(1 - exp(-ds^2 / 2 l^2)),
  // 0.07 sigma at l = 5 mm, 0.34 sigma at l = 1 mm).
  EXPECT_LT(sd_of(steps), 0.15 * sigma);
  EXPECT_GT(sd_of(steps_short), 2.5 * sd_of(steps));
  EXPECT_LT(sd_of(steps_short), 0.5 * sigma);
  // Distance to the truth: at most the offset (the in-plane normal is
  // oblique to the surface), of the order of sigma.
  double q = 0;
  for (double d : to_truth) q += d * d;
  const double rms = std::sqrt(q / static_cast<double>(to_truth.size()));
  std::printf("hand noise sigma %.2f: rms distance to the truth %.3f mm\n", sigma, rms);
  EXPECT_GT(rms, 0.5 * sigma);
  EXPECT_LT(rms, 1.2 * sigma);
}

TEST_F(SampleCli, HandNoiseIsDeterministicAndRecorded) {
  const std::string out = path("h.json");
  const CliResult r = run("sample " + sh_quote(kTruth) + " --scheme 2 --count 6 --seed 9 --noise 0.7 --noise-kind hand " +
                          "--noise-corr 3 -o " + sh_quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("hand noise 0.70 mm (correlation 3 mm)"), std::string::npos) << r.out;
  const nlohmann::json g = nlohmann::json::parse(trusmesh::testing::slurp(out))["generated_by"];
  EXPECT_EQ(g["noise_kind"], "hand");
  EXPECT_DOUBLE_EQ(g["noise_mm"].get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(g["noise_corr_mm"].get<double>(), 3.0);
  const Session a = io::load_session(out).session;
  const Session b = sample(2, 6, "--seed 9 --noise 0.7 --noise-kind hand --noise-corr 3");
  const Session c = sample(2, 6, "--seed 9 --noise 0.7 --noise-kind hand --noise-corr 6");
  const Session w = sample(2, 6, "--seed 9 --noise 0.7");
  ASSERT_EQ(a.contours.size(), b.contours.size());
  ASSERT_EQ(a.contours.size(), w.contours.size());
  for (size_t i = 0; i < a.contours.size(); ++i) {
    EXPECT_EQ(a.contours[i].points, b.contours[i].points) << "contour " << a.contours[i].id;
    EXPECT_NE(a.contours[i].points, c.contours[i].points) << "--noise-corr has no effect";
    EXPECT_NE(a.contours[i].points, w.contours[i].points) << "hand noise is white noise";
  }
}

// The white noise of a seed is what it was before the hand model existed:
// displacements recorded with the white-noise code of 02a2f41, which the
// hand model left as it was (libstdc++'s mt19937 and normal_distribution);
// --noise-kind white is the default and ignores --noise-corr.
TEST_F(SampleCli, WhiteNoiseIsUnchanged) {
  const Session clean = sample(3, 4, "--seed 5");
  const Session white = sample(3, 4, "--seed 5 --noise 0.8");
  const Session explicit_white = sample(3, 4, "--seed 5 --noise 0.8 --noise-kind white --noise-corr 2");
  ASSERT_EQ(white.contours.size(), 4u);
  ASSERT_EQ(clean.contours.size(), 4u);
  for (size_t i = 0; i < white.contours.size(); ++i)
    EXPECT_EQ(white.contours[i].points, explicit_white.contours[i].points) << "contour " << white.contours[i].id;
  double total = 0;
  for (size_t k = 0; k < white.contours.size(); ++k) {
    ASSERT_EQ(white.contours[k].points.size(), clean.contours[k].points.size());
    for (size_t i = 0; i < white.contours[k].points.size(); ++i)
      total += (white.contours[k].points[i] - clean.contours[k].points[i]).norm();
  }
  const auto& p = white.contours[0].points;
  const auto& q = clean.contours[0].points;
  const auto& p3 = white.contours[3].points;
  const auto& q3 = clean.contours[3].points;
  ASSERT_EQ(p3.size(), 68u);
  const double tol = 1e-9;
  EXPECT_NEAR((p[0] - q[0]).x(), -0.015177406478024125, tol);
  EXPECT_NEAR((p[0] - q[0]).y(), 0.3032935541187243, tol);
  EXPECT_NEAR((p[0] - q[0]).z(), 0.16710469972275632, tol);
  EXPECT_NEAR((p[1] - q[1]).x(), 0.18555543232097094, tol);
  EXPECT_NEAR((p[1] - q[1]).y(), 1.101818443776331, tol);
  EXPECT_NEAR((p[1] - q[1]).z(), 0.13490758878993603, tol);
  EXPECT_NEAR((p3.back() - q3.back()).x(), -0.04974741653662562, tol);
  EXPECT_NEAR((p3.back() - q3.back()).y(), 0.12850322661894253, tol);
  EXPECT_NEAR((p3.back() - q3.back()).z(), 0.21623548510079615, tol);
  EXPECT_NEAR(total, 390.8620947001591, 1e-7);
}

TEST_F(SampleCli, BadNoiseOptionsExitTwoNamingTheOption) {
  for (const std::string bad : {"--noise-corr 0 --noise-kind hand", "--noise-corr -1 --noise-kind hand",
                                 "--noise-corr abc --noise-kind hand", "--noise-kind pink"}) {
    SCOPED_TRACE(bad);
    const std::string option = bad.substr(0, bad.find(' '));
    const CliResult r = run("sample " + sh_quote(kTruth) + " --scheme 3 --count 5 --noise 1 " + bad +
                            " -o " + sh_quote(path("o.json")));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(path("o.json")));
  }
}
