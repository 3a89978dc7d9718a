// V-Spring fitting (seed Sec. 2.2.3) on contours built in code: invariants,
// errors and the solver's warm start. Accuracy on realistic shapes is in
// fit_accuracy_test.cpp.
#include "vspring/deform.h"
#include "vspring/errors.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>

using namespace vspring;

namespace {

/// A circle of radius r about c in the plane spanned by unit vectors u, v
/// (world mm); `fraction` < 1 gives an open arc starting at angle `start`.
Contour circle(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& u, const Eigen::Vector3d& v, int n = 200,
               double fraction = 1.0, double start = 0.0) {
  Contour k;
  k.closed = fraction >= 1.0;
  k.points.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = start + 2 * M_PI * fraction * i / (k.closed ? n : n - 1);
    k.points.row(i) = (c + r * (std::cos(t) * u + std::sin(t) * v)).transpose();
  }
  return k;
}

std::vector<Contour> three_circles(const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  return {circle(c, r, X, Y), circle(c, r, Y, Z), circle(c, r, Z, X)};
}

double mean_radius(const QuadMesh& m, const Eigen::Vector3d& c) {
  return (m.V.rowwise() - c.transpose()).rowwise().norm().mean();
}

}  // namespace

TEST(Fit, SphereFromThreeOrthogonalCircles) {
  const Eigen::Vector3d c(12, -7, 30);
  for (int levels : {0, 1, 2}) {
    FitOptions o;
    o.levels = levels;
    o.uncertainty_mm = 0;  // exact circles: interpolate them
    const FitResult r = fit_contours(three_circles(c, 20), o);
    const QuadMesh& m = r.mesh;
    EXPECT_EQ(m.F.rows(), 384 << (2 * levels));
    const double R = mean_radius(m, c);
    EXPECT_NEAR(R, 20.0, 0.2) << "levels " << levels;  // within 1 %
    const double spread = (m.V.rowwise() - c.transpose()).rowwise().norm().maxCoeff() - R;
    EXPECT_LT(spread, 0.4);  // no vertex more than 2 % off the sphere
    EXPECT_TRUE(mesh_stats(m).watertight());
    EXPECT_LT(r.report.residual_rms_mm, 0.1);
    EXPECT_TRUE(r.report.converged);
  }
}

TEST(Fit, ReportsWhatItDid) {
  const FitResult r = fit_contours(three_circles(Eigen::Vector3d::Zero(), 15));
  EXPECT_GT(r.report.iterations, 0);
  EXPECT_EQ(r.report.iterations_per_level.size(), 2u);  // base + 1 default level
  EXPECT_GT(r.report.contour_points, 3 * 150);          // 94 mm loops at 0.5 mm
  EXPECT_GT(r.report.fit_ms, 0);
  EXPECT_EQ(r.base_mesh.F.rows(), 384);
  EXPECT_EQ(r.report.contour_weights.size(), 3u);
  for (double w : r.report.contour_weights) EXPECT_GT(w, 0.9);  // they agree where they cross
}

TEST(Fit, InvariantUnderRigidMotion) {
  std::vector<Contour> a;
  // An ellipsoid's partial arcs on oblique planes.
  const Eigen::Vector3d semi(22, 17, 15);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d n = Eigen::AngleAxisd(0.7 * k, Eigen::Vector3d(1, 0.3, 0.5).normalized()) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    Contour c;
    c.points.resize(120, 3);
    for (int i = 0; i < 120; ++i) {
      const double t = 0.3 * k + 3.5 * i / 119.0;
      const Eigen::Vector3d d = (std::cos(t) * u + std::sin(t) * v);
      // scale the in-plane circle point onto the ellipsoid along its ray
      const double s = 1.0 / std::sqrt(std::pow(d.x() / semi.x(), 2) + std::pow(d.y() / semi.y(), 2) + std::pow(d.z() / semi.z(), 2));
      c.points.row(i) = (s * d).transpose();
    }
    a.push_back(c);
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(-2, 1, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(40, -25, 90);
  std::vector<Contour> b = a;
  for (Contour& c : b) c.points = (c.points * R.transpose()).rowwise() + t.transpose();
  const FitResult ra = fit_contours(a), rb = fit_contours(b);
  const MeshStats sa = mesh_stats(ra.mesh), sb = mesh_stats(rb.mesh);
  EXPECT_NEAR(sb.signed_volume_mm3 / sa.signed_volume_mm3, 1.0, 1e-6);
  EXPECT_NEAR(sb.area_mm2 / sa.area_mm2, 1.0, 1e-6);
  EXPECT_NEAR(rb.report.residual_rms_mm, ra.report.residual_rms_mm, 1e-6 * 20);
  ASSERT_EQ(ra.mesh.V.rows(), rb.mesh.V.rows());
  const Points moved = (ra.mesh.V * R.transpose()).rowwise() + t.transpose();
  EXPECT_LT((moved - rb.mesh.V).cwiseAbs().maxCoeff(), 1e-6 * 25);  // 1e-6 of the size, vertex by vertex
}

TEST(Fit, ContradictoryContoursGiveASurfaceBetweenThem) {
  // Two loops 2 mm apart on nearly the same plane (z = 0 and z = 2, tilted
  // by 1 degree) plus two crossing loops to close the shape: the surface
  // there passes between them, not through either.
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double R = 20;
  std::vector<Contour> cs = {circle({0, 0, 0}, R, Y, Z), circle({0, 0, 0}, R, Z, X)};
  // Arcs over the top (+z) of the sphere, on planes x = 0 tilted by 1 degree, 2 mm apart in x... 
  // here: two arcs in the equatorial region on the y = 0 side, radially 2 mm apart.
  cs.push_back(circle({0, 0, 0}, R - 1, X, Y, 100, 0.3, -0.15 * 2 * M_PI));
  Contour outer = circle({0, 0, 0.0}, R + 1, X, Y, 100, 0.3, -0.15 * 2 * M_PI);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(M_PI / 180, Y).toRotationMatrix();
  outer.points = outer.points * tilt.transpose();
  cs.push_back(outer);
  const FitResult r = fit_contours(cs);
  // Where the arcs are (direction +x), the surface radius lies between R-1 and R+1, near R.
  double best = 1e9, radius = 0;
  for (Eigen::Index v = 0; v < r.mesh.V.rows(); ++v) {
    const Eigen::Vector3d p = r.mesh.V.row(v).transpose();
    const double ang = std::acos(p.normalized().dot(X));
    if (ang < best) { best = ang; radius = p.norm(); }
  }
  EXPECT_GT(radius, R - 0.6);
  EXPECT_LT(radius, R + 0.6);
}

TEST(Fit, DisplacedContourIsOutvotedByTheContoursCrossingIt) {
  // Six great circles of a sphere agree; a seventh, shifted 8 mm within its
  // plane, disagrees with every contour that crosses it.
  const double R = 20;
  std::vector<Contour> cs;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d n = Eigen::AngleAxisd(M_PI * k / 6, Eigen::Vector3d(0.2, 1, 0.1).normalized()) *
                              Eigen::Vector3d(1, 0.1, 0.3).normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    cs.push_back(circle(Eigen::Vector3d::Zero(), R, u, v));
  }
  const Eigen::Vector3d n(0.3, -0.4, 1.0), u = n.normalized().unitOrthogonal(), v = n.normalized().cross(u);
  cs.push_back(circle(8.0 * u, R, u, v));
  const FitResult r = fit_contours(cs);
  ASSERT_EQ(r.report.contour_weights.size(), 7u);
  EXPECT_LT(r.report.contour_weights[6], 0.5);
  for (int k = 0; k < 6; ++k) EXPECT_GT(r.report.contour_weights[static_cast<size_t>(k)], 0.8) << k;
  EXPECT_NEAR(mean_radius(r.mesh, Eigen::Vector3d::Zero()), R, 0.5);
  // Down-weighted only where it disagrees: the shifted circle meets the
  // sphere at two places; its points there keep their weight, its points
  // far off it count (almost) nothing.
  ASSERT_EQ(r.report.point_weights.size(), 7u);
  int near_kept = 0, near_total = 0, far_dropped = 0, far_total = 0;
  for (Eigen::Index p = 0; p < cs[6].points.rows(); ++p) {
    const double off = std::abs(cs[6].points.row(p).norm() - R);
    const double w = r.report.point_weights[6][static_cast<size_t>(p)];
    if (off < 0.3) { ++near_total; near_kept += w > 0.5; }
    if (off > 4.0) { ++far_total; far_dropped += w < 0.1; }
  }
  ASSERT_GT(near_total, 0);
  ASSERT_GT(far_total, 0);
  EXPECT_GE(near_kept, near_total * 8 / 10) << near_kept << " of " << near_total;
  EXPECT_GE(far_dropped, far_total * 2 / 3) << far_dropped << " of " << far_total;
  // Conflicts name it by its 1-based id (7), never a 0-based index.
  ASSERT_FALSE(r.report.conflicts.empty());
  for (const Conflict& k : r.report.conflicts) {
    EXPECT_EQ(k.downweighted, 7);
    EXPECT_TRUE(k.contour_a == 7 || k.contour_b == 7);
    EXPECT_GT(k.gap_mm, 2.0);
  }
  bool warned = false;
  for (const auto& w : r.report.warnings) warned |= w.find("contour 7, points") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Fit, ZeroUncertaintyInterpolatesAndAContoursOwnSigmaWins) {
  // sigma = 0 reproduces exact interpolation; a contour's own sigma wins
  // over the option; a bad one is a typed error naming the contour's id.
  const std::vector<Contour> cs = three_circles(Eigen::Vector3d::Zero(), 20);
  FitOptions exact;
  exact.uncertainty_mm = 0;
  const FitResult r0 = fit_contours(cs, exact);
  EXPECT_LT(r0.report.residual_rms_mm, 0.1);
  EXPECT_NEAR(r0.report.contour_uncertainty_mm[0], 0.0, 0);
  // A contour's own sigma wins over the option.
  std::vector<Contour> own = cs;
  own[1].uncertainty_mm = 2.0;
  const FitResult r1 = fit_contours(own, exact);
  EXPECT_EQ(r1.report.contour_uncertainty_mm[1], 2.0);
  EXPECT_EQ(r1.report.contour_uncertainty_mm[0], 0.0);
  // Bad sigma: a typed error naming the contour by id.
  own[1].uncertainty_mm = -1;
  own[1].id = 42;
  try {
    fit_contours(own, exact);
    ADD_FAILURE() << "negative uncertainty accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contour 42"), std::string::npos) << e.what();
  }
}

TEST(Fit, TypedErrorsForBadInput) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY();
  auto problem = [](const std::vector<Contour>& cs) {
    try {
      fit_contours(cs);
    } catch (const InputError& e) {
      return e.problem();
    }
    return InputProblem::BadOption;  // "no error" marker, never expected below
  };
  EXPECT_EQ(problem({}), InputProblem::TooFewContours);
  EXPECT_EQ(problem({circle({0, 0, 0}, 10, X, Y)}), InputProblem::TooFewContours);
  std::vector<Contour> cs = three_circles({0, 0, 0}, 10);
  cs[1].points.conservativeResize(1, 3);
  EXPECT_EQ(problem(cs), InputProblem::TooFewPoints);
  cs = three_circles({0, 0, 0}, 10);
  cs[2].points(5, 1) = std::nan("");
  EXPECT_EQ(problem(cs), InputProblem::NonFinite);
  cs = three_circles({0, 0, 0}, 10);
  cs[0].points(3, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(problem(cs), InputProblem::NonFinite);
  cs = three_circles({0, 0, 0}, 10);
  cs[0].points(3, 0) = 2e5;
  EXPECT_EQ(problem(cs), InputProblem::Absurd);
  // Two circles on one plane.
  EXPECT_EQ(problem({circle({0, 0, 0}, 10, X, Y), circle({3, 0, 0}, 5, X, Y)}), InputProblem::AllCoplanar);
  // Two segments on one line.
  Contour a, b;
  a.points.resize(2, 3);
  a.points << 0, 0, 0, 1, 1, 1;
  b.points.resize(3, 3);
  b.points << 2, 2, 2, 3, 3, 3, 5, 5, 5;
  EXPECT_EQ(problem({a, b}), InputProblem::AllCollinear);
  // The message names the contour and the point.
  cs = three_circles({0, 0, 0}, 10);
  cs[2].points(7, 0) = std::nan("");
  try {
    fit_contours(cs);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.contour(), 2);
    EXPECT_EQ(e.point(), 7);
    EXPECT_NE(std::string(e.what()).find("contour 3, point 8"), std::string::npos) << e.what();
  }
  FitOptions bad;
  bad.levels = 7;
  EXPECT_THROW(fit_contours(three_circles({0, 0, 0}, 10), bad), InputError);
}

TEST(Fit, WarnsWhenContoursCoverOnlyPartOfTheShape) {
  // Arcs on the -z half only.
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  std::vector<Contour> cs = {circle({0, 0, 0}, 20, X, Z, 100, 0.5, M_PI), circle({0, 0, 0}, 20, Y, Z, 100, 0.5, M_PI),
                             circle({0, 0, -10}, 17.3, X, Y)};
  const FitResult r = fit_contours(cs);
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings[0].find("+z (superior)"), std::string::npos) << r.report.warnings[0];
  EXPECT_TRUE(mesh_stats(r.mesh).watertight());
  EXPECT_TRUE(fit_contours(three_circles({0, 0, 0}, 20)).report.warnings.empty());
}

TEST(Fit, ObserverCanCancel) {
  FitOptions o;
  int calls = 0;
  o.observer = [&](int, int, const QuadMesh& m) {
    EXPECT_GT(m.V.rows(), 0);
    return ++calls < 5;
  };
  EXPECT_THROW(fit_contours(three_circles({0, 0, 0}, 10), o), Cancelled);
  EXPECT_EQ(calls, 5);
}

// The observer sees the placed template M0 as iteration 0 before the
// iterations move it, then every iteration, counted across levels.
TEST(Fit, ObserverSeesTheTemplateFirstThenEveryIteration) {
  FitOptions o;
  std::vector<std::pair<int, int>> calls;
  QuadMesh first, last;
  o.observer = [&](int level, int iteration, const QuadMesh& m) {
    if (calls.empty()) first = m;
    last = m;
    calls.emplace_back(level, iteration);
    return true;
  };
  const FitResult r = fit_contours(three_circles({0, 0, 0}, 10), o);
  ASSERT_GE(calls.size(), 2u);
  EXPECT_EQ(calls.front().second, 0) << "the first call is M0";
  for (size_t i = 1; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].second, calls[i - 1].second + 1) << "call " << i;
    EXPECT_GE(calls[i].first, calls[i - 1].first) << "levels only go up";
  }
  EXPECT_EQ(calls.back().first, o.levels);
  EXPECT_EQ(calls.back().second, r.report.iterations);
  // M0 is a closed quad sphere, the last call the final surface.
  EXPECT_TRUE(mesh_stats(first).watertight());
  EXPECT_EQ(mesh_stats(first).euler, 2);
  ASSERT_EQ(last.V.rows(), r.mesh.V.rows());
  EXPECT_LT((last.V - r.mesh.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(std::abs(mesh_stats(first).signed_volume_mm3 - mesh_stats(r.mesh).signed_volume_mm3), 1.0)
      << "the fit moved the template";
}

TEST(Solver, WarmStartsFromTheLastResult) {
  std::vector<Contour> cs = three_circles({0, 0, 0}, 20);
  Solver solver;
  const FitResult first = solver.fit(cs);
  EXPECT_FALSE(first.report.warm_started);
  ASSERT_TRUE(solver.last_base_mesh().has_value());
  // One more contour that agrees: the warm start needs far fewer iterations.
  const Eigen::Vector3d n = Eigen::Vector3d(1, 1, 1).normalized(), u = n.unitOrthogonal(), v = n.cross(u);
  cs.push_back(circle({0, 0, 0}, 20, u, v));
  const FitResult second = solver.fit(cs);
  EXPECT_TRUE(second.report.warm_started);
  const FitResult cold = fit_contours(cs);
  EXPECT_LT(second.report.iterations, cold.report.iterations);
  EXPECT_NEAR(mesh_stats(second.mesh).signed_volume_mm3 / mesh_stats(cold.mesh).signed_volume_mm3, 1.0, 1e-2);
  // Errors keep the previous state.
  EXPECT_THROW(solver.fit({}), InputError);
  EXPECT_TRUE(solver.last_base_mesh().has_value());
  FitOptions o = solver.options();
  o.resolution = 6;
  solver.set_options(o);
  EXPECT_FALSE(solver.last_base_mesh().has_value());
  EXPECT_EQ(solver.fit(cs).mesh.F.rows(), 6 * 36 * 4);
}

TEST(Resample, EvenSpacingKeepsEnds) {
  Points p(3, 3);
  p << 0, 0, 0, 10, 0, 0, 10, 0.2, 0;  // a dense stroke ending in a short hook
  const Points r = resample_polyline(p, false, 0.5);
  EXPECT_EQ(r.rows(), 21);  // round(10.2 mm / 0.5) = 20 segments
  EXPECT_EQ((r.row(0) - p.row(0)).norm(), 0.0);
  EXPECT_EQ((r.row(r.rows() - 1) - p.row(2)).norm(), 0.0);
  for (Eigen::Index i = 1; i < r.rows(); ++i) {
    const double chord = (r.row(i) - r.row(i - 1)).norm();  // = arc length except across the corner
    EXPECT_LE(chord, 10.2 / 20 + 1e-9);
    EXPECT_GE(chord, 10.2 / 20 / std::sqrt(2.0) - 1e-9);
    if (r(i, 1) == 0.0) {
      EXPECT_NEAR(chord, 10.2 / 20, 1e-9);
    }
  }
  const Contour c = circle({0, 0, 0}, 10, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 17);
  const Points rc = resample_polyline(c.points, true, 0.5);
  EXPECT_NEAR(rc.rows(), 2 * M_PI * 10 / 0.5, 2);
  for (Eigen::Index i = 0; i < rc.rows(); ++i) EXPECT_LE(rc.row(i).norm(), 10.0 + 1e-9);
}
