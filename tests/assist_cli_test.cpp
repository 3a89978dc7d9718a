// `trusmesh assist` (issue 12): on a coarse clinical phantom written by
// `trusmesh phantom` (the bad-input cases on the committed phantom,
// data/synthetic/phantom), from 2 of its demo session's contours, a run writes a
// session with proposed contours (source, per-point confidence, plane) that
// keeps the input's contours and its image reference, and a report (per
// plane: proposals, accepted length, fit; with --truth the scores). Bad
// input — a missing image, a session made on another image, a contour's
// plane outside the volume, bad option values, a session that cannot be
// fitted — exits 2 naming the file and leaves existing outputs untouched.
#include "support/cli_run.h"

#include "core/session/session.h"
#include "io/session_image.h"
#include "io/session_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace trusmesh;
using trusmesh::testing::CliResult;
using trusmesh::testing::expect_bad_input;
using trusmesh::testing::slurp;

namespace fs = std::filesystem;

namespace {

/// One phantom for the whole suite (`trusmesh phantom --difficulty clinical
/// --spacing 0.8`), and the 2-contour session made from its demo session.
class AssistCli : public trusmesh::testing::CliTest {
 protected:
  static fs::path ph;

  static void SetUpTestSuite() {
    ph = fs::temp_directory_path() / ("trusmesh_AssistCli_phantom_" + std::to_string(::getpid()));
    fs::remove_all(ph);
    fs::create_directories(ph);
    const CliResult r = trusmesh::testing::run_trusmesh(
        std::vector<std::string>{"phantom", "-o", ph.string(), "--difficulty", "clinical", "--spacing", "0.8",
                                 "--mesh-resolution", "24", "--seed", "2"},
        ph);
    ASSERT_EQ(r.code, 0) << r.err;
    Session s = io::read_session((ph / "session.json").string());
    const std::vector<Contour> all = s.contours;
    s.contours = {all.at(0)};
    for (size_t i = 1; i < all.size(); ++i)
      if (std::abs(all[i].plane->normal.dot(all[0].plane->normal)) < 0.7) {
        s.contours.push_back(all[i]);
        break;
      }
    ASSERT_EQ(s.contours.size(), 2u);
    io::write_session((ph / "in.json").string(), s);
  }
  static void TearDownTestSuite() { fs::remove_all(ph); }

  static std::string image() { return (ph / "volume.mha").string(); }
  static std::string in() { return (ph / "in.json").string(); }
  static std::string truth() { return (ph / "truth.stl").string(); }
};
fs::path AssistCli::ph;

}  // namespace

TEST_F(AssistCli, WritesProposedContoursAndAReport) {
  const std::string out = path("out.json"), rep = path("report.json");
  const CliResult r = run_args({"assist", image(), "--session", in(), "-o", out, "--planes", "2", "--report", rep,
                                "--truth", truth()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("assist: 2 planes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("within 1 mm of the truth"), std::string::npos) << r.out;

  const Session input = io::read_session(in());
  const Session s = io::read_session(out);
  ASSERT_GT(s.contours.size(), input.contours.size());
  for (size_t i = 0; i < input.contours.size(); ++i) {
    EXPECT_EQ(s.contours[i].points, input.contours[i].points);
    EXPECT_FALSE(s.contours[i].source);  // hand-drawn, still without the key
  }
  for (size_t i = input.contours.size(); i < s.contours.size(); ++i) {
    EXPECT_EQ(s.contours[i].source_of(), ContourSource::Proposed);
    EXPECT_EQ(s.contours[i].confidence.size(), s.contours[i].points.size());
    EXPECT_TRUE(s.contours[i].plane);
  }
  ASSERT_TRUE(s.image);
  EXPECT_EQ(s.image->sha256, input.image->sha256);
  EXPECT_TRUE(fs::equivalent(fs::path(out).parent_path() / s.image->path, image())) << s.image->path;
  EXPECT_TRUE(s.extra.count("phantom"));  // kept

  const auto j = nlohmann::json::parse(slurp(rep));
  ASSERT_EQ(j["planes"].size(), 2u);
  double accepted = 0;
  for (const auto& p : j["planes"]) {
    EXPECT_EQ(p["proposals"]["count"], p["proposals"]["length_mm"].size());
    EXPECT_EQ(p["accepted_ids"].size(), p["accepted_scores"].size());
    EXPECT_TRUE(p["fit"]["converged"].is_boolean());
    EXPECT_GE(p["fit"]["contours"].get<int>(), 2);
    for (const auto& rs : p["accepted_scores"]) {
      EXPECT_GE(rs["within_1mm"].get<double>(), 0.0);
      EXPECT_LE(rs["within_1mm"].get<double>(), 1.0);
      EXPECT_TRUE(rs.contains("invisible"));  // the session has the phantom's visibility block
    }
    accepted += p["accepted_mm"].get<double>();
  }
  EXPECT_GT(accepted, 0);
  EXPECT_NEAR(j["final"]["accepted_mm"].get<double>(), accepted, 1e-6);
  EXPECT_EQ(j["final"]["contours"].get<size_t>(), s.contours.size());
  EXPECT_GE(j["final"]["within_1mm"].get<double>(), 0.9);
  EXPECT_GT(j["final"]["dice"].get<double>(), 0.8);
  EXPECT_GT(j["final"]["hausdorff_mm"].get<double>(), j["final"]["mean_mm"].get<double>());
  EXPECT_FALSE(j["options"]["beam"].is_null());
  EXPECT_EQ(j["cancelled"], false);
}

/// Bad input needs no fresh phantom: the committed one (data/synthetic/phantom),
/// with 2 of its contours in a session beside the test's outputs.
class AssistCliBadInput : public trusmesh::testing::CliTest {
 protected:
  std::string img = trusmesh::testing::repo_file("data/synthetic/phantom/volume.mha");
  std::string session;
  std::string in() const { return session; }
  std::string image() const { return img; }
  void SetUp() override {
    CliTest::SetUp();
    const std::string committed = trusmesh::testing::repo_file("data/synthetic/phantom/session.json");
    Session s = io::read_session(committed);
    const std::vector<Contour> all = s.contours;
    s.contours = {all.at(0)};
    for (size_t i = 1; i < all.size(); ++i)
      if (std::abs(all[i].plane->normal.dot(all[0].plane->normal)) < 0.7) {
        s.contours.push_back(all[i]);  // two planes
        break;
      }
    ASSERT_EQ(s.contours.size(), 2u);
    session = path("in.json");
    io::rebase_image(s, committed, session);
    io::write_session(session, s);
  }
};

TEST_F(AssistCliBadInput, Exits2AndLeavesOutputsUntouched) {
  const std::string out = path("out.json"), rep = path("report.json");
  const std::string old_out = "previous session\n", old_rep = "previous report\n";
  const auto reset = [&] {
    std::ofstream(out, std::ios::binary) << old_out;
    std::ofstream(rep, std::ios::binary) << old_rep;
  };
  const auto untouched = [&](const char* what) {
    EXPECT_EQ(slurp(out), old_out) << what;
    EXPECT_EQ(slurp(rep), old_rep) << what;
  };
  const auto assist = [&](const std::string& img, const std::string& session, std::vector<std::string> more = {}) {
    std::vector<std::string> args = {"assist", img, "--session", session, "-o", out, "--report", rep};
    args.insert(args.end(), more.begin(), more.end());
    return run_args(args);
  };

  reset();
  expect_bad_input(assist(path("missing.mha"), in()), "missing.mha");
  untouched("missing image");

  reset();
  expect_bad_input(assist(image(), path("missing.json")), "missing.json");
  untouched("missing session");

  // A session made on another image: its checksum is not the image's.
  Session other = io::read_session(in());
  other.image->sha256 = std::string(64, 'b');
  const std::string other_path = path("other.json");
  io::write_session(other_path, other);
  reset();
  CliResult r = assist(image(), other_path);
  expect_bad_input(r, other_path);
  EXPECT_NE(r.err.find("another image"), std::string::npos) << r.err;
  untouched("other image");

  // A contour's plane outside the volume.
  Session far = io::read_session(in());
  far.contours[1].plane->origin += 500.0 * far.contours[1].plane->normal;
  const std::string far_path = path("far.json");
  io::write_session(far_path, far);
  reset();
  r = assist(image(), far_path);
  expect_bad_input(r, far_path);
  EXPECT_NE(r.err.find("contours[1].plane: does not cut the volume"), std::string::npos) << r.err;
  untouched("plane outside");

  // A session with one contour cannot be fitted.
  Session one = io::read_session(in());
  one.contours.resize(1);
  const std::string one_path = path("one.json");
  io::write_session(one_path, one);
  reset();
  expect_bad_input(assist(image(), one_path), one_path);
  untouched("one contour");

  // Bad option values.
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--planes", "0"}, {"--min-confidence", "1.5"}, {"--speckle", "blur"}}) {
    reset();
    r = assist(image(), in(), bad);
    EXPECT_EQ(r.code, 2) << bad[0] << " " << bad[1] << ": " << r.err;
    EXPECT_NE(r.err.find(bad[0]), std::string::npos) << r.err;
    untouched(bad[0].c_str());
  }

  // An output in a missing folder: refused before anything runs.
  reset();
  expect_bad_input(run_args({"assist", image(), "--session", in(), "-o", path("no/such/dir/out.json")}), "no/such/dir");
}
