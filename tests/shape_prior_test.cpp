// The anatomical prior (issue 11): the shape model's algebra (Procrustes,
// PCA, projection), the model file, the fit with and without the prior, the
// leave-one-out gain on real glands (../shared/data, skipped where absent),
// and shapes that are not prostates not being pulled.
#include "core/study/evaluate.h"
#include "core/study/shape_training.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "io/atomic_file.h"
#include "io/label_surface.h"
#include "io/shape_model_io.h"
#include "vspring/deform.h"
#include "vspring/shape_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;
using namespace trusmesh;

namespace {

Eigen::Matrix3d rotation(double ax, double ay, double az) {
  return (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// A member of a two-parameter family on the base template: an ellipsoid
/// with semi-axes (20 + 3 p, 15 - 2 q, 14 + q) mm, then a similarity.
vspring::Points family_member(double p, double q, const vspring::Similarity& T) {
  const vspring::QuadMesh t = vspring::base_template(8);
  vspring::Points X = t.V;
  X.col(0) *= 20 + 3 * p;
  X.col(1) *= 15 - 2 * q;
  X.col(2) *= 14 + q;
  return T.apply(X);
}

vspring::Similarity some_similarity(int k) {
  vspring::Similarity T;
  T.scale = 1.0 + 0.1 * std::sin(k);
  T.rotation = rotation(0.1 * k, -0.05 * k, 0.07 * k);
  T.translation = Eigen::Vector3d(5.0 * k, -3.0 * k, 2.0);
  return T;
}

vspring::ShapeModel family_model() {
  std::vector<vspring::Points> shapes;
  for (int k = 0; k < 8; ++k) shapes.push_back(family_member(std::cos(1.3 * k), std::sin(2.1 * k), some_similarity(k)));
  return vspring::build_shape_model(shapes, vspring::base_template(8).F, 8, 5);
}

}  // namespace

TEST(ShapeModel, SimilarityIsRecoveredExactly) {
  const vspring::Points X = family_member(0.3, -0.2, vspring::Similarity{});
  const vspring::Similarity T = some_similarity(3);
  const vspring::Similarity R = vspring::fit_similarity(X, T.apply(X), Eigen::VectorXd::Ones(X.rows()));
  EXPECT_NEAR(R.scale, T.scale, 1e-12);
  EXPECT_LT((R.rotation - T.rotation).norm(), 1e-12);
  EXPECT_LT((R.translation - T.translation).norm(), 1e-9);
  EXPECT_LT((R.inverse().apply(T.apply(X)) - X).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ShapeModel, ProcrustesAndPcaFindTheFamilysModes) {
  const vspring::ShapeModel m = family_model();
  EXPECT_NO_THROW(m.validate());
  EXPECT_EQ(m.vertices(), 6 * 64 + 2);
  ASSERT_GE(m.mode_count(), 2);
  // Size and pose are factored out: what is left is (nearly) the family's
  // two shape parameters, so two modes hold almost all the variance.
  const double total = m.variances.sum() + 3 * m.vertices() * m.residual_variance;
  EXPECT_GT((m.variances(0) + m.variances(1)) / total, 0.97);
  // Modes are orthonormal; the mean is centred.
  EXPECT_LT((m.modes.transpose() * m.modes - Eigen::MatrixXd::Identity(m.mode_count(), m.mode_count())).norm(), 1e-9);
  EXPECT_LT(m.mean.colwise().mean().norm(), 1e-9);
}

TEST(ShapeModel, ProjectionReconstructsAnUnseenMemberInAnotherPose) {
  const vspring::ShapeModel m = family_model();
  vspring::Similarity T = some_similarity(11);
  const vspring::Points X = family_member(0.5, -0.6, T);  // not in the training set
  const vspring::ModelFit f = vspring::project_to_model(m, X, Eigen::VectorXd::Ones(X.rows()), 0.01, nullptr, 20);
  const double rms = std::sqrt((f.shape - X).squaredNorm() / X.rows());
  EXPECT_LT(rms, 0.15) << "the projection onto a model of the family should reconstruct a member of it";
  // A shape outside the family (a ball with a bump) is not reproduced: its
  // nearest plausible shape is an ellipsoid of the family.
  const vspring::Points U = vspring::base_template(8).V;
  vspring::Points S = U;
  for (Eigen::Index i = 0; i < U.rows(); ++i)
    S.row(i) = (15.0 + 6.0 * std::exp(-8.0 * (U.row(i) - Eigen::RowVector3d(1, 0, 0)).squaredNorm())) * U.row(i);
  const vspring::ModelFit g = vspring::project_to_model(m, S, Eigen::VectorXd::Ones(S.rows()), 1.0, nullptr, 20);
  EXPECT_GT(std::sqrt((g.shape - S).squaredNorm() / S.rows()), 0.5);
}

TEST(ShapeModel, BadModelsAreRefusedWithTheProblemNamed) {
  EXPECT_THROW(vspring::build_shape_model({}, vspring::Quads(), 8, 3), std::invalid_argument);
  vspring::ShapeModel m = family_model();
  m.variances(0) = -1;
  try {
    m.validate();
    FAIL() << "a negative variance was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("variance"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------- the file

TEST(ShapeModelFile, RoundTripsAndIsDeterministic) {
  io::ShapeModelFile f;
  f.model = family_model();
  f.name = "family";
  f.licence = "CC0-1.0";
  f.sources = {{"a.nii.gz", "00"}, {"b.nii.gz", "11"}};
  const std::string text = io::shape_model_to_json(f);
  EXPECT_EQ(text, io::shape_model_to_json(f));
  const io::ShapeModelFile g = io::shape_model_from_json(text, "mem.json");
  EXPECT_EQ(g.name, "family");
  EXPECT_EQ(g.sources.size(), 2u);
  EXPECT_EQ(g.model.resolution, 8);
  EXPECT_EQ(g.model.F, f.model.F);
  EXPECT_LT((g.model.mean - f.model.mean).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((g.model.modes - f.model.modes).cwiseAbs().maxCoeff(), 1e-6);
  // Written back, the read model gives the same bytes.
  EXPECT_EQ(io::shape_model_to_json(g), text);
}

TEST(ShapeModelFile, BadFilesNameTheFileAndTheProblem) {
  io::ShapeModelFile f;
  f.model = family_model();
  const std::string good = io::shape_model_to_json(f);
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      io::shape_model_from_json(text, "bad-model.json");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const io::FileError& e) {
      EXPECT_EQ(e.path(), "bad-model.json");
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("", "empty");
  expect_error("{\"format\": \"trusmesh.session\"}", "format");
  std::string newer = good;
  newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 9");
  expect_error(newer, "newer");
  std::string wrong_res = good;
  wrong_res.replace(wrong_res.find("\"resolution\": 8"), 15, "\"resolution\": 7");
  expect_error(wrong_res, "mean_mm");
  std::string neg = good;
  const size_t v = neg.find("\"variances_mm2\": [");
  neg.insert(neg.find('[', v) + 1, "-");
  expect_error(neg, "variances_mm2[0]");
  EXPECT_THROW(io::read_shape_model("/nonexistent/model.json"), io::FileError);
}

TEST(ShapeModelFile, TheShippedModelIsCompiledInAndValid) {
  const auto f = io::shipped_shape_model();
  ASSERT_TRUE(f) << "this build has no shipped model (data/models/prostate-msd16.json)";
  EXPECT_EQ(f->model.resolution, 8);
  EXPECT_EQ(f->model.training_shapes, 16);
  EXPECT_EQ(f->licence, "CC-BY-SA-4.0");
  EXPECT_NE(f->attribution.find("Medical Segmentation Decathlon"), std::string::npos);
  EXPECT_EQ(f->model.F, vspring::base_template(8).F) << "the model's connectivity must be the fit's base mesh's";
  // The committed file is the compiled-in one.
  const io::ShapeModelFile disk = io::read_shape_model(std::string(TRUSMESH_SOURCE_DIR) + "/data/models/prostate-msd16.json");
  EXPECT_EQ(io::shape_model_to_json(disk), io::shape_model_to_json(*f));
}

// ------------------------------------------------------------- the fit

namespace {

std::shared_ptr<const vspring::ShapeModel> shipped() {
  const auto f = io::shipped_shape_model();
  return f ? std::shared_ptr<const vspring::ShapeModel>(f, &f->model) : nullptr;
}

struct Scores {
  double mean = 0, hausdorff = 0;
};

Scores fit_and_score(const vspring::TriMesh& truth, int count, unsigned seed, std::shared_ptr<const vspring::ShapeModel> prior,
                     vspring::FitReport* report = nullptr) {
  SampleOptions so;
  so.scheme = Scheme::ObliquePartial;
  so.count = count;
  so.seed = seed;
  Session s;
  s.contours = study::sample_n_contours(truth, so);
  vspring::FitOptions fo;
  fo.uncertainty_mm = 0;
  fo.prior = std::move(prior);
  const vspring::FitResult r = vspring::fit_contours(to_fit_input(s), fo);
  if (report) *report = r.report;
  EvalOptions eo;
  eo.dice = false;
  const Evaluation e = evaluate_surfaces(truth, vspring::triangulate(r.mesh), eo);
  return {e.symmetric.mean, e.symmetric.max};
}

}  // namespace

TEST(PriorFit, ReportsTheModelUsedAndStaysWatertight) {
  const auto prior = shipped();
  ASSERT_TRUE(prior);
  const vspring::TriMesh truth = shape_mesh(prostate_like_shape(Eigen::Vector3d(10, -20, 35)), 32);
  vspring::FitReport rep;
  const Scores s = fit_and_score(truth, 10, 1, prior, &rep);
  EXPECT_TRUE(rep.prior_used);
  EXPECT_EQ(static_cast<int>(rep.prior_mode_sd.size()), prior->mode_count());
  EXPECT_GT(rep.prior_scale, 0.3);
  EXPECT_LT(s.mean, 1.5);
  // A model of another resolution is not used, and the report says so.
  SampleOptions so;
  so.count = 10;
  Session sess;
  sess.contours = study::sample_n_contours(truth, so);
  vspring::FitOptions fo;
  fo.prior = prior;
  fo.resolution = 6;
  const vspring::FitResult r = vspring::fit_contours(to_fit_input(sess), fo);
  EXPECT_FALSE(r.report.prior_used);
  bool warned = false;
  for (const std::string& w : r.report.warnings) warned = warned || w.find("shape prior was not used") != std::string::npos;
  EXPECT_TRUE(warned);
}

// Shapes outside the training set, with 20 or more contours: the prior
// fades where contours are dense, so the error is that of the fit without it.
TEST(PriorFit, ShapesThatAreNotProstatesAreNotPulledWithTwentyContours) {
  const auto prior = shipped();
  ASSERT_TRUE(prior);
  const double pi = 3.14159265358979;
  StarShape lobed{Eigen::Vector3d(0, 0, 0), [](const Eigen::Vector3d& d) {
                    // BPH-like: two lateral lobes and a median lobe at the base
                    return 19.0 + 3.5 * std::exp(-8 * (d - Eigen::Vector3d(0.8, 0, 0.3).normalized()).squaredNorm()) +
                           3.5 * std::exp(-8 * (d - Eigen::Vector3d(-0.8, 0, 0.3).normalized()).squaredNorm()) +
                           4.0 * std::exp(-10 * (d - Eigen::Vector3d(0, -0.4, 1).normalized()).squaredNorm());
                  }};
  StarShape tapered{Eigen::Vector3d(0, 0, 0), [](const Eigen::Vector3d& d) {
                      // an apex (z < 0) narrowing to a third of the base's radius
                      const double t = 0.5 * (1 + d.z());
                      return 8.0 + 13.0 * std::pow(t, 0.8);
                    }};
  (void)pi;
  const std::vector<std::pair<std::string, StarShape>> shapes = {
      {"lobed (BPH-like)", lobed},
      {"tapered apex", tapered},
      {"sphere r 20", ellipsoid_shape(Eigen::Vector3d::Zero(), Eigen::Vector3d(20, 20, 20))},
      {"ellipsoid 45 x 35 x 30", ellipsoid_shape(Eigen::Vector3d::Zero(), Eigen::Vector3d(22.5, 17.5, 15))},
  };
  for (const auto& [name, shape] : shapes) {
    const vspring::TriMesh truth = shape_mesh(shape, 40);
    for (unsigned seed : {1u, 2u}) {
      const Scores with = fit_and_score(truth, 20, seed, prior);
      const Scores without = fit_and_score(truth, 20, seed, nullptr);
      // The target is 0.02 mm; measured 0.000-0.023 mm over these 8
      // cases (docs/validation.md, "The anatomical prior"). 0.03 guards it.
      EXPECT_LE(with.mean, without.mean + 0.03) << name << ", seed " << seed << ": " << with.mean << " vs " << without.mean;
    }
  }
}

// Leave-one-out on real glands: a model built without the gland fits it
// better from 5 partial contours than the fit without a prior (at 10 the
// two are even on the mean: docs/validation.md, "The anatomical prior").
TEST(PriorFit, LeaveOneOutGainOnRealGlands) {
  const fs::path dir = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real data not found at " << dir << " (../shared/data is absent): skipped";
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().size() > 7 && e.path().string().substr(e.path().string().size() - 7) == ".nii.gz") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 12u);
  std::vector<vspring::TriMesh> surfaces;
  for (const std::string& f : files) surfaces.push_back(io::label_surface(f, 1.5, 1.0));
  double sum_with = 0, sum_without = 0;
  for (size_t g : {0u, 5u, 10u}) {
    std::vector<vspring::TriMesh> train;
    for (size_t k = 0; k < surfaces.size(); ++k)
      if (k != g) train.push_back(surfaces[k]);
    ShapeTrainingOptions to;
    const auto model = std::make_shared<const vspring::ShapeModel>(train_shape_model(train, to));
    for (unsigned seed : {1u, 2u}) {
      const Scores with = fit_and_score(surfaces[g], 5, seed, model);
      const Scores without = fit_and_score(surfaces[g], 5, seed, nullptr);
      sum_with += with.mean;
      sum_without += without.mean;
      std::printf("%s seed %u: with prior %.2f / %.1f mm, without %.2f / %.1f mm\n", files[g].c_str(), seed, with.mean,
                  with.hausdorff, without.mean, without.hausdorff);
    }
  }
  EXPECT_LT(sum_with, 0.95 * sum_without) << "the prior should lower the mean error from 5 contours by at least 5 %";
}
