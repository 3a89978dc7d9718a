// Tests of core/synthetic/shapes.h: truth shapes, their meshes, plane cuts and the
// three contour sampling schemes (seed Sec. 3.2), and the demo session.
#include "core/synthetic/shapes.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

namespace {

using trusmesh::Contour;
using trusmesh::Plane;
using trusmesh::SampleOptions;
using trusmesh::Scheme;
constexpr double kPi = 3.14159265358979323846;

double plane_distance(const Plane& p, const Eigen::Vector3d& x) { return std::abs((x - p.origin).dot(p.normal)); }

double contour_length(const Contour& c) {
  double L = 0;
  for (size_t i = 0; i + 1 < c.points.size(); ++i) L += (c.points[i + 1] - c.points[i]).norm();
  if (c.closed && c.points.size() > 1) L += (c.points.front() - c.points.back()).norm();
  return L;
}

bool same(const std::vector<Contour>& a, const std::vector<Contour>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].closed != b[i].closed || a[i].points.size() != b[i].points.size()) return false;
    if (a[i].plane->origin != b[i].plane->origin || a[i].plane->normal != b[i].plane->normal) return false;
    for (size_t k = 0; k < a[i].points.size(); ++k)
      if (a[i].points[k] != b[i].points[k]) return false;
  }
  return true;
}

const Eigen::Vector3d kCenter(3.0, -4.0, 12.0);
const Eigen::Vector3d kAxes(22.0, 17.0, 15.0);

TEST(Shapes, EllipsoidMeshIsWatertightWithAnalyticVolume) {
  // A rotated ellipsoid too, so that the rotation is exercised.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (const Eigen::Matrix3d& rot : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), R}) {
    const auto shape = trusmesh::ellipsoid_shape(kCenter, kAxes, rot);
    const vspring::TriMesh mesh = trusmesh::shape_mesh(shape, 48);
    EXPECT_EQ(mesh.V.rows(), 6 * 48 * 48 + 2);
    EXPECT_EQ(mesh.F.rows(), 12 * 48 * 48);
    const vspring::MeshStats s = vspring::mesh_stats(mesh);
    EXPECT_TRUE(s.watertight());
    EXPECT_EQ(s.euler, 2);
    const double analytic = 4.0 / 3.0 * kPi * kAxes.prod();
    EXPECT_NEAR(s.signed_volume_mm3, analytic, 0.01 * analytic);
    EXPECT_LT(s.signed_volume_mm3, analytic);  // inscribed
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
      ASSERT_NEAR(shape.radial_distance(mesh.V.row(i).transpose()), 0.0, 1e-9);
    // the rotated ellipsoid's long axis is R's first column
    const Eigen::Vector3d tip = shape.boundary_point(rot.col(0));
    EXPECT_NEAR((tip - kCenter).norm(), kAxes(0), 1e-9);
  }
}

TEST(Shapes, ProstateLikeShape) {
  const auto shape = trusmesh::prostate_like_shape(Eigen::Vector3d::Zero());
  const vspring::TriMesh mesh = trusmesh::shape_mesh(shape, 48);
  const vspring::MeshStats s = vspring::mesh_stats(mesh);
  EXPECT_TRUE(s.watertight());
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::RowVector3d ext = hi - lo;
  std::printf("prostate_like_shape: volume %.2f mL, area %.0f mm^2, extents %.1f x %.1f x %.1f mm "
              "(x %.1f..%.1f, y %.1f..%.1f, z %.1f..%.1f)\n",
              s.volume_ml(), s.area_mm2, ext(0), ext(1), ext(2), lo(0), hi(0), lo(1), hi(1), lo(2), hi(2));
  EXPECT_GT(s.volume_ml(), 20.0);
  EXPECT_LT(s.volume_ml(), 30.0);
  EXPECT_NEAR(ext(0), 45.0, 3.0);
  EXPECT_NEAR(ext(1), 35.0, 3.0);
  EXPECT_NEAR(ext(2), 30.0, 3.0);
  // Flattened posterior (+y, LPS): the posterior half reaches less far than the anterior.
  EXPECT_LT(hi(1), -lo(1) - 2.0);
  // Apex taper: the cross-section width at z = -8 is smaller than at z = +8.
  auto width_at = [&](double z) {
    const vspring::Points loop = trusmesh::cut_loop(mesh, Plane{Eigen::Vector3d(0, 0, z), Eigen::Vector3d::UnitZ()});
    return loop.col(0).maxCoeff() - loop.col(0).minCoeff();
  };
  EXPECT_LT(width_at(-8.0), width_at(8.0) - 2.0);
  // Left-right asymmetry: left (x > 0) a little fuller.
  EXPECT_GT(hi(0), -lo(0) + 0.5);
  // Smooth: the radius function is differentiable (finite differences agree
  // from both sides) in a sample of directions, and deterministic.
  const auto again = trusmesh::prostate_like_shape(Eigen::Vector3d::Zero());
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d(std::sin(1.3 * k), std::cos(2.9 * k), std::sin(0.7 * k + 1)).normalized();
    const Eigen::Vector3d t = d.unitOrthogonal();
    const double h = 1e-4;
    const double r0 = shape.radius(d);
    const double rp = shape.radius((d + h * t).normalized()), rm = shape.radius((d - h * t).normalized());
    EXPECT_NEAR((rp - r0) / h, (r0 - rm) / h, 0.02) << "direction " << d.transpose();
    EXPECT_EQ(r0, again.radius(d));
  }
  // Star-shaped mesh: every face faces away from the centre.
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    ASSERT_GT((b - a).cross(c - a).dot(a + b + c), 0.0);
  }
}

TEST(Shapes, SphereCutIsACircle) {
  const double R = 20.0;
  const auto sphere = trusmesh::ellipsoid_shape(kCenter, Eigen::Vector3d(R, R, R));
  const vspring::TriMesh mesh = trusmesh::shape_mesh(sphere, 96);
  const trusmesh::MeshSlicer slicer(mesh);
  for (double d : {0.0, 5.0, 12.5, 17.0}) {
    Plane plane;
    plane.normal = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    plane.origin = kCenter + d * plane.normal + 7.0 * plane.normal.unitOrthogonal();  // any point of the plane
    const vspring::Points loop = slicer.loop(plane);
    ASSERT_GT(loop.rows(), 50) << "d = " << d;
    const double rho = std::sqrt(R * R - d * d);
    const Eigen::Vector3d foot = kCenter + d * plane.normal;
    for (Eigen::Index i = 0; i < loop.rows(); ++i) {
      const Eigen::Vector3d p = loop.row(i).transpose();
      ASSERT_LT(plane_distance(plane, p), 1e-9);
      ASSERT_NEAR((p - foot).norm(), rho, 0.05) << "d = " << d;
    }
    // Counter-clockwise about the normal, no repeated closing point.
    Eigen::Vector3d area = Eigen::Vector3d::Zero();
    for (Eigen::Index i = 0; i < loop.rows(); ++i)
      area += (loop.row(i).transpose() - foot).cross(loop.row((i + 1) % loop.rows()).transpose() - foot);
    EXPECT_GT(area.dot(plane.normal), 0.0);
    EXPECT_NEAR(0.5 * area.norm(), kPi * rho * rho, 0.01 * kPi * rho * rho);
    EXPECT_GT((loop.row(0) - loop.row(loop.rows() - 1)).norm(), 1e-6);
    // The one-shot function agrees.
    EXPECT_TRUE(trusmesh::cut_loop(mesh, plane).isApprox(loop));
  }
  // A plane that misses.
  EXPECT_EQ(slicer.loop(Plane{kCenter + Eigen::Vector3d(0, 0, R + 1), Eigen::Vector3d::UnitZ()}).rows(), 0);
  // A plane through mesh vertices (the equator of the quad sphere).
  const vspring::Points eq = slicer.loop(Plane{kCenter, Eigen::Vector3d::UnitZ()});
  ASSERT_GT(eq.rows(), 100);
  for (Eigen::Index i = 0; i < eq.rows(); ++i) EXPECT_NEAR(eq(i, 2), kCenter.z(), 1e-9);
}

TEST(Shapes, TwoLoopsLongestFirst) {
  // Two disjoint spheres in one mesh: a plane through both gives two loops.
  const vspring::TriMesh a = trusmesh::shape_mesh(trusmesh::ellipsoid_shape({0, 0, 0}, {10, 10, 10}), 24);
  const vspring::TriMesh b = trusmesh::shape_mesh(trusmesh::ellipsoid_shape({30, 0, 0}, {5, 5, 5}), 24);
  vspring::TriMesh both;
  both.V.resize(a.V.rows() + b.V.rows(), 3);
  both.V << a.V, b.V;
  both.F.resize(a.F.rows() + b.F.rows(), 3);
  both.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  const trusmesh::MeshSlicer slicer(both);
  const auto loops = slicer.loops(Plane{{0, 0, 0}, {0, 0, 1}});
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_LT(loops[0].col(0).maxCoeff(), 11.0);  // the big one first
  EXPECT_GT(loops[1].col(0).minCoeff(), 24.0);
  EXPECT_TRUE(slicer.loop(Plane{{0, 0, 0}, {0, 0, 1}}).isApprox(loops[0]));
}

struct SchemeCheck {
  const trusmesh::StarShape shape = trusmesh::ellipsoid_shape(kCenter, kAxes);
  const vspring::TriMesh truth = trusmesh::shape_mesh(shape, 64);
};

TEST(Shapes, SchemesCountsAndPointsOnTruth) {
  SchemeCheck t;
  for (Scheme scheme : {Scheme::ParallelFull, Scheme::ObliqueFull, Scheme::ObliquePartial}) {
    SampleOptions o;
    o.scheme = scheme;
    o.count = 12;
    o.seed = 5;
    const std::vector<Contour> cs = trusmesh::sample_contours(t.truth, o);
    std::set<std::pair<double, double>> planes;  // distinct planes
    for (const Contour& c : cs) planes.insert({c.plane->origin.x() + 3 * c.plane->origin.y(), c.plane->normal.x()});
    EXPECT_EQ(planes.size(), 12u) << static_cast<int>(scheme);
    if (scheme == Scheme::ObliquePartial) {
      EXPECT_GE(cs.size(), 12u);
      EXPECT_LE(cs.size(), 24u);
    } else {
      EXPECT_EQ(cs.size(), 12u);
    }
    int id = 1;
    for (const Contour& c : cs) {
      EXPECT_EQ(c.id, id++);
      ASSERT_TRUE(c.plane.has_value());
      EXPECT_NEAR(c.plane->normal.norm(), 1.0, 1e-12);
      EXPECT_EQ(c.closed, scheme != Scheme::ObliquePartial);
      ASSERT_GE(c.points.size(), 3u);
      for (const Eigen::Vector3d& p : c.points) {
        ASSERT_LT(plane_distance(*c.plane, p), 1e-9);
        ASSERT_LT(std::abs(t.shape.radial_distance(p)), 0.05);
      }
      // even spacing close to 0.5 mm
      const double L = contour_length(c);
      const double segs = static_cast<double>(c.closed ? c.points.size() : c.points.size() - 1);
      EXPECT_NEAR(L / segs, o.spacing_mm, 0.1 * o.spacing_mm);
      for (size_t i = 0; i + 1 < c.points.size(); ++i)
        ASSERT_LT((c.points[i + 1] - c.points[i]).norm(), 1.05 * o.spacing_mm);
    }
    if (scheme == Scheme::ParallelFull) {
      const double lo = kCenter.x() - kAxes.x(), ext = 2 * kAxes.x();
      for (size_t i = 0; i < cs.size(); ++i) {
        EXPECT_EQ(cs[i].plane->normal, Eigen::Vector3d::UnitX());
        const double f = 0.15 + 0.70 * static_cast<double>(i) / 11.0;
        EXPECT_NEAR(cs[i].plane->origin.x(), lo + f * ext, 1e-6);
      }
    } else {
      // planes within the central 70 % along their normal
      for (const Contour& c : cs) {
        const Eigen::Vector3d n = c.plane->normal;
        const Eigen::VectorXd proj = t.truth.V * n;
        const double lo = proj.minCoeff(), hi = proj.maxCoeff();
        const double f = (c.plane->origin.dot(n) - lo) / (hi - lo);
        EXPECT_GE(f, 0.15 - 1e-9);
        EXPECT_LE(f, 0.85 + 1e-9);
      }
    }
  }
}

TEST(Shapes, PartialArcLengths) {
  SchemeCheck t;
  const trusmesh::MeshSlicer slicer(t.truth);
  int one = 0, two = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SampleOptions o;
    o.scheme = Scheme::ObliquePartial;
    o.count = 15;
    o.seed = seed;
    const std::vector<Contour> cs = trusmesh::sample_contours(t.truth, o);
    for (size_t i = 0; i < cs.size();) {
      size_t j = i + 1;
      while (j < cs.size() && cs[j].plane->origin == cs[i].plane->origin && cs[j].plane->normal == cs[i].plane->normal) ++j;
      ASSERT_LE(j - i, 2u);
      (j - i == 1 ? one : two)++;
      const double loop_len = [&] {
        const vspring::Points loop = slicer.loop(*cs[i].plane);
        double L = 0;
        for (Eigen::Index k = 0; k < loop.rows(); ++k) L += (loop.row((k + 1) % loop.rows()) - loop.row(k)).norm();
        return L;
      }();
      double total = 0;
      for (size_t k = i; k < j; ++k) {
        const double f = contour_length(cs[k]) / loop_len;
        EXPECT_GE(f, 0.25 * 0.99) << "seed " << seed << " contour " << cs[k].id;
        EXPECT_LE(f, 0.60 + 1e-9) << "seed " << seed << " contour " << cs[k].id;
        total += f;
      }
      EXPECT_LE(total, 0.90 + 1e-9);  // two arcs leave gaps
      if (j - i == 2) {
        // disjoint: no point of one arc near the other's points (closer than a spacing)
        double dmin = 1e9;
        for (const auto& p : cs[i].points)
          for (const auto& q : cs[i + 1].points) dmin = std::min(dmin, (p - q).norm());
        EXPECT_GT(dmin, 0.5 * o.spacing_mm);
      }
      i = j;
    }
  }
  EXPECT_GT(one, 10);
  EXPECT_GT(two, 10);
}

TEST(Shapes, DeterministicPerSeed) {
  SchemeCheck t;
  for (Scheme scheme : {Scheme::ParallelFull, Scheme::ObliqueFull, Scheme::ObliquePartial}) {
    SampleOptions o;
    o.scheme = scheme;
    o.count = 6;
    o.seed = 11;
    o.noise_mm = 0.3;
    const auto a = trusmesh::sample_contours(t.truth, o);
    const auto b = trusmesh::sample_contours(t.truth, o);
    EXPECT_TRUE(same(a, b));
    o.seed = 12;
    const auto c = trusmesh::sample_contours(t.truth, o);
    EXPECT_FALSE(same(a, c));
    if (scheme == Scheme::ParallelFull) {
      // without noise scheme 1 does not depend on the seed
      o.noise_mm = 0;
      o.seed = 1;
      const auto d = trusmesh::sample_contours(t.truth, o);
      o.seed = 2;
      EXPECT_TRUE(same(d, trusmesh::sample_contours(t.truth, o)));
    }
  }
  // Scheme 3 uses scheme 2's planes for the same seed.
  SampleOptions o2;
  o2.scheme = Scheme::ObliqueFull;
  o2.count = 8;
  o2.seed = 3;
  SampleOptions o3 = o2;
  o3.scheme = Scheme::ObliquePartial;
  const auto full = trusmesh::sample_contours(t.truth, o2);
  const auto part = trusmesh::sample_contours(t.truth, o3);
  std::set<std::pair<double, double>> pf, pp;
  for (const auto& c : full) pf.insert({c.plane->origin.x(), c.plane->normal.y()});
  for (const auto& c : part) pp.insert({c.plane->origin.x(), c.plane->normal.y()});
  EXPECT_EQ(pf, pp);
}

TEST(Shapes, NoiseIsInPlane) {
  SchemeCheck t;
  for (Scheme scheme : {Scheme::ParallelFull, Scheme::ObliqueFull, Scheme::ObliquePartial}) {
    SampleOptions o;
    o.scheme = scheme;
    o.count = 10;
    o.seed = 21;
    const auto clean = trusmesh::sample_contours(t.truth, o);
    o.noise_mm = 0.4;
    const auto noisy = trusmesh::sample_contours(t.truth, o);
    ASSERT_EQ(clean.size(), noisy.size());
    double sum2 = 0;
    long n = 0;
    for (size_t i = 0; i < clean.size(); ++i) {
      ASSERT_EQ(clean[i].points.size(), noisy[i].points.size());
      EXPECT_EQ(clean[i].plane->normal, noisy[i].plane->normal);
      for (size_t k = 0; k < clean[i].points.size(); ++k) {
        const Eigen::Vector3d e = noisy[i].points[k] - clean[i].points[k];
        ASSERT_LT(std::abs(e.dot(clean[i].plane->normal)), 1e-9);
        ASSERT_LT(plane_distance(*noisy[i].plane, noisy[i].points[k]), 1e-9);
        sum2 += e.squaredNorm();
        ++n;
      }
    }
    // two in-plane components of sigma 0.4 each
    const double rms = std::sqrt(sum2 / static_cast<double>(n));
    EXPECT_NEAR(rms, 0.4 * std::sqrt(2.0), 0.05) << static_cast<int>(scheme);
  }
}

TEST(Shapes, BadOptionsThrow) {
  SchemeCheck t;
  SampleOptions o;
  o.count = 0;
  EXPECT_THROW(trusmesh::sample_contours(t.truth, o), std::invalid_argument);
  o = {};
  o.spacing_mm = 0;
  EXPECT_THROW(trusmesh::sample_contours(t.truth, o), std::invalid_argument);
  o = {};
  o.min_arc_fraction = 0.7;
  EXPECT_THROW(trusmesh::sample_contours(t.truth, o), std::invalid_argument);
  o = {};
  o.noise_mm = -1;
  EXPECT_THROW(trusmesh::sample_contours(t.truth, o), std::invalid_argument);
}

TEST(Shapes, DemoSession) {
  const trusmesh::Session s = trusmesh::demo_session();
  ASSERT_EQ(s.contours.size(), 15u);
  const auto shape = trusmesh::prostate_like_shape(Eigen::Vector3d(10, -20, 35));
  std::set<std::pair<double, double>> planes;
  int transverse = 0, sagittal = 0;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    const Contour& c = s.contours[i];
    EXPECT_EQ(c.id, static_cast<int>(i) + 1);
    EXPECT_FALSE(c.closed);
    ASSERT_TRUE(c.plane.has_value());
    EXPECT_GE(c.points.size(), 10u);
    planes.insert({c.plane->origin.x() + 7 * c.plane->origin.z(), c.plane->normal.x()});
    for (const Eigen::Vector3d& p : c.points) {
      ASSERT_LT(plane_distance(*c.plane, p), 1e-9);
      ASSERT_LT(std::abs(shape.radial_distance(p)), 0.1);  // the demo's truth is an n = 48 mesh
    }
  }
  EXPECT_EQ(planes.size(), 9u);
  for (const Contour& c : s.contours) {
    if (std::abs(c.plane->normal.z()) > 0.95) ++transverse;
    if (std::abs(c.plane->normal.z()) < 0.05) ++sagittal;
  }
  EXPECT_GE(transverse, 4);
  EXPECT_GE(sagittal, 3);
  EXPECT_FALSE(s.image.has_value());
  EXPECT_FALSE(s.has_fit);
  // deterministic, and the seed matters
  const trusmesh::Session again = trusmesh::demo_session();
  EXPECT_TRUE(same(s.contours, again.contours));
  EXPECT_FALSE(same(s.contours, trusmesh::demo_session(8).contours));
}

}  // namespace
