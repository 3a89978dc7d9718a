// core/study/evaluate: the scores of `trusmesh eval` / `trusmesh study` on meshes
// built in code, where the answer is known: a mesh against itself scores 0
// (Dice 1, no volume difference); two concentric spheres are their radius
// difference apart everywhere (mean = Hausdorff), with the volume ratio and
// Dice of the exact scaling; the prepared Reference equals the one-shot call.
#include "core/study/evaluate.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace trusmesh;
using trusmesh::testing::cube_sphere;

namespace {
vspring::TriMesh sphere(double r, int n = 24, const Eigen::RowVector3d& c = Eigen::RowVector3d::Zero()) {
  return vspring::triangulate(cube_sphere(n, r, c));
}
}  // namespace

TEST(Evaluate, AMeshAgainstItselfIsZeroEverywhereWithDiceOne) {
  const vspring::TriMesh s = sphere(10.0);
  const Evaluation e = evaluate_surfaces(s, s);
  EXPECT_LT(e.symmetric.max, 1e-9);
  EXPECT_LT(e.truth_to_mesh.mean, 1e-9);
  EXPECT_LT(e.mesh_to_truth.mean, 1e-9);
  EXPECT_GT(e.symmetric.samples, 1000);  // 4 per mm^2 of a ~1,250 mm^2 surface, both ways
  EXPECT_NEAR(e.dice, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(e.volume_truth_ml, e.volume_mesh_ml);
  EXPECT_EQ(e.volume_diff_pct, 0.0);
  EXPECT_TRUE(e.truth_closed);
  EXPECT_TRUE(e.mesh_closed);
}

TEST(Evaluate, ConcentricSpheresAreTheirRadiusDifferenceApart) {
  // The outer mesh is the inner one scaled by 1.1: the distance is 1 mm at
  // the vertices and a little more between them (the facets of the inner
  // sphere lie inside it); the volume ratio is exactly 1.1^3.
  const vspring::TriMesh inner = sphere(10.0, 32), outer = sphere(11.0, 32);
  const Evaluation e = evaluate_surfaces(inner, outer);
  for (const DistanceStats* d : {&e.truth_to_mesh, &e.mesh_to_truth, &e.symmetric}) {
    EXPECT_NEAR(d->mean, 1.0, 0.05);
    EXPECT_GT(d->p25, 0.9);
    EXPECT_LT(d->max, 1.1);
  }
  EXPECT_NEAR(e.volume_diff_pct, 100 * (1.1 * 1.1 * 1.1 - 1), 1e-9);
  EXPECT_NEAR(e.volume_mesh_ml / e.volume_truth_ml, 1.331, 1e-12);
  // Dice of nested volumes: 2 |inner| / (|inner| + |outer|) = 2 / 2.331.
  EXPECT_NEAR(e.dice, 2.0 / 2.331, 0.01);
}

TEST(Evaluate, DiceOfTwoOverlappingSpheresIsTheLensVolume) {
  // Spheres of radius r whose centres are d apart overlap in a lens of
  // volume pi (4r + d)(2r - d)^2 / 12.
  const double r = 10, d = 5;
  const Evaluation e = evaluate_surfaces(sphere(r, 32), sphere(r, 32, Eigen::RowVector3d(d, 0, 0)));
  const double lens = M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12, ball = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(e.dice, lens / ball, 0.02);
  EXPECT_NEAR(e.symmetric.max, d, 0.2);  // Hausdorff: the far caps are d apart
}

TEST(Evaluate, NoDiceWhenNotAskedAndOpenMeshesAreSaidToBeOpen) {
  const vspring::TriMesh s = sphere(8.0);
  vspring::TriMesh open = s;
  open.F.conservativeResize(open.F.rows() - 2, 3);
  EvalOptions o;
  o.dice = false;
  const Evaluation e = evaluate_surfaces(s, open, o);
  EXPECT_TRUE(std::isnan(e.dice));
  EXPECT_TRUE(e.truth_closed);
  EXPECT_FALSE(e.mesh_closed);
}

TEST(Evaluate, APreparedReferenceScoresLikeTheOneShotCall) {
  const vspring::TriMesh truth = sphere(10.0), mesh = sphere(10.5, 20);
  const Reference ref(truth);
  const Evaluation a = ref.evaluate(mesh), b = evaluate_surfaces(truth, mesh);
  EXPECT_EQ(a.symmetric.mean, b.symmetric.mean);
  EXPECT_EQ(a.symmetric.max, b.symmetric.max);
  EXPECT_EQ(a.truth_to_mesh.p95, b.truth_to_mesh.p95);
  EXPECT_EQ(a.dice, b.dice);
  EXPECT_EQ(ref.mesh().F.rows(), truth.F.rows());
}

TEST(Evaluate, AReferenceWithoutFacesIsRefused) {
  EXPECT_THROW(Reference(vspring::TriMesh{}), std::invalid_argument);
}
