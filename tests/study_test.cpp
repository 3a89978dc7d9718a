// The study runner (core/study/study_runner.h) in-process on tiny studies: rows
// in order with sensible scores, the same rows for any thread count, n/a and
// failed cases, the repeatability pairs, progress, and option checks.
#include "core/study/study_runner.h"

#include "core/synthetic/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

using namespace trusmesh;
using study::Row;

namespace {

const study::Truth& truth() {
  static const study::Truth t = study::make_truth("demo", "(built in)", false, demo_truth_mesh(24), 2.0);
  return t;
}

struct Calls {
  std::vector<std::string> stages;
  std::vector<long> done, total;
};

study::StudyOptions tiny(Calls* calls = nullptr) {
  study::StudyOptions o;
  o.axes.schemes = {2};
  o.axes.counts = {8};
  o.axes.methods = {"vspring"};
  o.seeds = 1;
  o.threads = 2;
  if (calls)
    o.progress = [calls](const std::string& stage, long done, long total) {
      calls->stages.push_back(stage);
      calls->done.push_back(done);
      calls->total.push_back(total);
    };
  return o;
}

/// Every field but the fit time.
void expect_same_rows(const std::vector<Row>& a, const std::vector<Row>& b) {
  ASSERT_EQ(a.size(), b.size());
  auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].truth, b[i].truth) << i;
    EXPECT_EQ(a[i].scheme, b[i].scheme) << i;
    EXPECT_EQ(a[i].count, b[i].count) << i;
    EXPECT_EQ(a[i].seed, b[i].seed) << i;
    EXPECT_EQ(a[i].method, b[i].method) << i;
    EXPECT_EQ(a[i].noise_kind, b[i].noise_kind) << i;
    EXPECT_TRUE(same(a[i].noise_mm, b[i].noise_mm)) << i;
    EXPECT_EQ(a[i].status, b[i].status) << i;
    EXPECT_EQ(a[i].points, b[i].points) << i;
    EXPECT_TRUE(same(a[i].mean, b[i].mean)) << i;
    EXPECT_TRUE(same(a[i].hausdorff, b[i].hausdorff)) << i;
    EXPECT_TRUE(same(a[i].volume_mesh_ml, b[i].volume_mesh_ml)) << i;
  }
}

}  // namespace

TEST(StudyRunner, TinyStudyScoresEveryMethodInOrder) {
  Calls calls;
  study::StudyOptions o = tiny(&calls);
  o.axes.methods = {"rbf", "vspring", "laplacian", "vspring"};  // duplicates dropped, order kept
  int rbf_calls = 0;
  o.rbf_surface = [&](const std::vector<Contour>& cs) {  // a stand-in: the truth itself
    ++rbf_calls;
    EXPECT_EQ(cs.size(), 8u);
    return truth().mesh;
  };
  const std::vector<Row> rows = study::run_convergence({truth()}, o);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rbf_calls, 1);
  const std::vector<std::string> methods = {"rbf", "vspring", "laplacian"};
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    EXPECT_EQ(r.method, methods[i]);
    EXPECT_EQ(r.truth, "demo");
    EXPECT_EQ(r.scheme, 2);
    EXPECT_EQ(r.count, 8);
    EXPECT_EQ(r.seed, 1u);
    EXPECT_EQ(r.noise_kind, "white");
    EXPECT_EQ(r.status, "ok") << r.note;
    EXPECT_EQ(r.contours, 8);
    EXPECT_EQ(r.planes, 8);  // scheme 2: one closed contour per plane
    EXPECT_GT(r.points, 8 * 20);
    EXPECT_GE(r.hausdorff, r.mean);
    EXPECT_LE(r.p50, r.p95);
    EXPECT_EQ(r.watertight, 1);
    EXPECT_EQ(r.self_intersections, 0);
    EXPECT_NEAR(r.volume_truth_ml, truth().volume_ml, 0.01);
    EXPECT_TRUE(std::isnan(r.dice));  // not asked for
    EXPECT_GE(r.fit_ms, 0.0);
  }
  EXPECT_LT(rows[0].mean, 1e-6);  // the truth scored against itself
  EXPECT_TRUE(std::isnan(rows[0].uncertainty_mm));
  EXPECT_GT(rows[1].mean, 0.0);
  EXPECT_LT(rows[1].mean, 1.0);  // full oblique loops of a 25 mL gland
  EXPECT_TRUE(std::isnan(rows[1].uncertainty_mm));  // the fit's default: estimated from the contours
  EXPECT_EQ(rows[1].converged, 1);
  EXPECT_EQ(rows[1].silent_points, 0);
  EXPECT_GE(rows[1].sigma_estimated_mm, 0.0);
  EXPECT_GT(rows[2].mean, rows[1].mean);  // the Laplacian baseline shrinks
  // Progress: one stage, a start call, then one call per fit.
  ASSERT_EQ(calls.done.size(), 4u);
  for (size_t i = 0; i < calls.done.size(); ++i) {
    EXPECT_EQ(calls.stages[i], "study");
    EXPECT_EQ(calls.done[i], static_cast<long>(i));
    EXPECT_EQ(calls.total[i], 3);
  }
}

TEST(StudyRunner, NoiseConditionsInOrderAndTheSameRowsForAnyThreadCount) {
  study::StudyOptions o = tiny();
  o.axes.schemes = {3};
  o.axes.counts = {6};
  o.axes.noise = study::parse_noise("0,0.5");
  o.axes.kinds = {"white", "hand"};
  o.seeds = 2;
  o.threads = 1;
  const std::vector<Row> one = study::run_convergence({truth()}, o);
  o.threads = 3;
  const std::vector<Row> three = study::run_convergence({truth()}, o);
  expect_same_rows(one, three);
  // Per seed: white 0, white 0.5, hand 0, hand 0.5.
  ASSERT_EQ(one.size(), 8u);
  const char* kinds[] = {"white", "white", "hand", "hand"};
  const double sigmas[] = {0, 0.5, 0, 0.5};
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].seed, i < 4 ? 1u : 2u) << i;
    EXPECT_EQ(one[i].noise_kind, kinds[i % 4]) << i;
    EXPECT_EQ(one[i].noise_mm, sigmas[i % 4]) << i;
    EXPECT_EQ(one[i].status, "ok") << one[i].note;
    EXPECT_LE(one[i].contours, 6);
  }
  // Sigma 0 is the same contours for both kinds; noise changes them.
  EXPECT_EQ(one[0].mean, one[2].mean);
  EXPECT_NE(one[1].mean, one[3].mean);
  EXPECT_NE(one[0].mean, one[1].mean);
}

TEST(StudyRunner, RbfNeedsClosedContoursAndASurface) {
  study::StudyOptions o = tiny();
  o.axes.methods = {"rbf"};
  o.axes.schemes = {3, 2};  // open arcs, then closed loops without an RBF surface
  const std::vector<Row> rows = study::run_convergence({truth()}, o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].scheme, 3);
  EXPECT_EQ(rows[0].status, "n/a");
  EXPECT_EQ(rows[0].note, "the RBF baseline needs closed contours");
  EXPECT_EQ(rows[1].scheme, 2);
  EXPECT_EQ(rows[1].status, "failed");
  EXPECT_EQ(rows[1].note, "no RBF surface available");
  EXPECT_TRUE(std::isnan(rows[1].mean));
}

TEST(StudyRunner, RepeatabilityComparesEveryOrderedPairOfUsers) {
  Calls calls;
  study::StudyOptions o = tiny(&calls);
  o.axes.schemes = {3};
  o.axes.counts = {16};
  o.axes.noise = study::parse_noise("0.5..1");
  o.users = 3;
  const std::vector<study::PairRow> rows = study::run_repeatability({truth()}, o);
  ASSERT_EQ(rows.size(), 6u);
  const int from[] = {1, 1, 2, 2, 3, 3}, to[] = {2, 3, 1, 3, 1, 2};
  for (size_t i = 0; i < rows.size(); ++i) {
    const study::PairRow& r = rows[i];
    EXPECT_EQ(r.from_user, from[i]);
    EXPECT_EQ(r.to_user, to[i]);
    EXPECT_EQ(r.from_seed, static_cast<unsigned>(from[i]));
    EXPECT_DOUBLE_EQ(r.from_noise_mm, 0.5 + 0.25 * (from[i] - 1));  // spread evenly over 0.5..1
    EXPECT_EQ(r.method, "vspring");
    EXPECT_EQ(r.status, "ok") << r.note;
    EXPECT_GT(r.directed.mean, 0.0);
    EXPECT_LT(r.directed.mean, 2.0);  // two users' 16 noisy partial contours
    EXPECT_GE(r.directed.max, r.directed.mean);
    EXPECT_GT(r.dice, 0.8);
    EXPECT_LE(r.dice, 1.0);
    EXPECT_GT(r.from_error_mm, 0.0);
  }
  EXPECT_EQ(rows[0].dice, rows[2].dice);  // Dice is symmetric: one value per pair
  ASSERT_FALSE(calls.stages.empty());
  EXPECT_EQ(calls.stages.front(), "repeatability: reconstructions");
  EXPECT_EQ(calls.stages.back(), "repeatability: pairs");
  EXPECT_EQ(calls.done.back(), 3);  // 3 unordered pairs
}

TEST(StudyRunner, ParseNoise) {
  const study::NoiseSpec list = study::parse_noise("0, 0.5,1,0.5");
  EXPECT_FALSE(list.range);
  EXPECT_EQ(list.levels, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(list.lo, 0);
  EXPECT_EQ(list.hi, 1);
  EXPECT_EQ(list.text(), "0,0.5,1");
  const study::NoiseSpec range = study::parse_noise("0.5..1");
  EXPECT_TRUE(range.range);
  EXPECT_EQ(range.lo, 0.5);
  EXPECT_EQ(range.hi, 1);
  EXPECT_EQ(range.text(), "0.5..1");
  const study::NoiseSpec point = study::parse_noise("0.7..0.7");
  EXPECT_FALSE(point.range);
  EXPECT_EQ(point.levels, (std::vector<double>{0.7}));
  for (const char* bad : {"-1", "x", "0,,1", "0,0.5..1", "1..0.5", "", "nan", "0.5..inf"}) {
    try {
      study::parse_noise(bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--noise: ", 0), 0u) << bad << ": " << e.what();
    }
  }
}

TEST(StudyRunner, FitsNotesAndBadOptions) {
  study::Axes x;
  x.methods = {"vspring", "rbf"};
  x.uncertainties = {0, 1};
  const auto fits = study::fits_of(x);
  ASSERT_EQ(fits.size(), 3u);
  EXPECT_EQ(fits[0], std::make_pair(std::string("vspring"), 0.0));
  EXPECT_EQ(fits[1], std::make_pair(std::string("vspring"), 1.0));
  EXPECT_EQ(fits[2].first, "rbf");
  EXPECT_TRUE(std::isnan(fits[2].second));

  study::StudyOptions o = tiny();
  const std::vector<std::string> quiet = study::notes(o);
  ASSERT_FALSE(quiet.empty());
  EXPECT_EQ(quiet.front(), "No noise: every contour point lies on the truth.");
  o.axes.noise = study::parse_noise("0.5");
  o.axes.kinds = {"hand"};
  o.noise_corr_mm = 7;
  const std::vector<std::string> noisy = study::notes(o);
  ASSERT_FALSE(noisy.empty());
  EXPECT_NE(noisy.front().find("correlation length 7 mm"), std::string::npos) << noisy.front();

  EXPECT_THROW(study::run_convergence({}, tiny()), std::invalid_argument);
  study::StudyOptions bad = tiny();
  bad.seeds = 0;
  EXPECT_THROW(study::run_convergence({truth()}, bad), std::invalid_argument);
  bad = tiny();
  bad.axes.schemes = {4};
  EXPECT_THROW(study::run_convergence({truth()}, bad), std::invalid_argument);
  bad = tiny();
  bad.axes.methods = {"magic"};
  EXPECT_THROW(study::run_convergence({truth()}, bad), std::invalid_argument);
  bad = tiny();
  bad.users = 1;
  EXPECT_THROW(study::run_repeatability({truth()}, bad), std::invalid_argument);
}
