// The synthetic TRUS phantom (core/synthetic/phantom.h): the gland's volume range, the
// truth's validity and placement, the image's contrast and its invisible
// parts, the label map, determinism, and the demo session drawn only where
// the boundary is visible.
#include "core/synthetic/phantom.h"

#include "core/geometry/mesh_check.h"
#include "core/geometry/surface_distance.h"
#include "vspring/validate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

using namespace trusmesh;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// One phantom at the default options, made once for the whole suite.
const Phantom& default_phantom() {
  static const Phantom ph = [] {
    const auto t0 = std::chrono::steady_clock::now();
    Phantom p = make_phantom(PhantomOptions{});
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& g = p.scene.grid;
    std::printf("phantom (default options, seed %u): %dx%dx%d voxels at %.2f mm, %.1f mL, %zu contours, "
                "generated in %.2f s (wall, incl. truth mesh, label and session)\n",
                p.options.seed, g.size[0], g.size[1], g.size[2], g.spacing(0), p.shape.volume_ml,
                p.session.contours.size(), s);
    return p;
  }();
  return ph;
}

PhantomOptions coarse(unsigned seed, int threads = 2) {
  PhantomOptions o;
  o.seed = seed;
  o.spacing_mm = 0.7;
  o.mesh_resolution = 32;
  o.threads = threads;
  return o;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

}  // namespace

TEST(PhantomShape, VolumeWithin20To80MlAcrossSeeds) {
  double lo = 1e9, hi = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    const PhantomShape s = phantom_shape(seed, Eigen::Vector3d(12.5, -31.0, 46.0));
    EXPECT_GE(s.volume_ml, 20.0) << "seed " << seed;
    EXPECT_LE(s.volume_ml, 80.0) << "seed " << seed;
    lo = std::min(lo, s.volume_ml);
    hi = std::max(hi, s.volume_ml);
    if (seed <= 4) {  // the quadrature agrees with the dense mesh
      const vspring::TriMesh m = shape_mesh(s.star(), 64);
      EXPECT_NEAR(vspring::mesh_stats(m).volume_ml(), s.volume_ml, 0.005 * s.volume_ml) << "seed " << seed;
    }
  }
  std::printf("gland volumes over 24 seeds: %.1f .. %.1f mL\n", lo, hi);
  EXPECT_LT(lo, 35.0);  // the seeds do vary the size
  EXPECT_GT(hi, 55.0);
}

TEST(PhantomShape, FlatterPosteriorTaperedApexAndSmooth) {
  const PhantomShape s = phantom_shape(5, Eigen::Vector3d::Zero());
  // Posterior (+y) face flatter than the anterior: the radius 30 degrees off
  // the posterior pole stays closer to the pole's than off the anterior pole.
  const double rp = s.radius(Eigen::Vector3d(0, 1, 0)), ra = s.radius(Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d p30 = Eigen::Vector3d(std::sin(30 * kDeg), std::cos(30 * kDeg), 0);
  const Eigen::Vector3d a30 = Eigen::Vector3d(std::sin(30 * kDeg), -std::cos(30 * kDeg), 0);
  EXPECT_GT(s.radius(p30) * std::cos(30 * kDeg) / rp, s.radius(a30) * std::cos(30 * kDeg) / ra);
  // Apex (-z) narrower than the base: lateral radius at 45 degrees below vs above.
  const Eigen::Vector3d below = Eigen::Vector3d(1, 0, -1).normalized(), above = Eigen::Vector3d(1, 0, 1).normalized();
  EXPECT_LT(s.radius(below), s.radius(above));
  // Smooth: second differences along a great circle are small everywhere.
  double worst = 0;
  const int n = 3600;
  for (int k = 0; k < n; ++k) {
    auto d = [&](int i) {
      const double t = 2.0 * 3.14159265358979323846 * i / n;
      return Eigen::Vector3d(std::cos(t) * 0.6, std::sin(t), std::cos(t) * 0.8).normalized();
    };
    worst = std::max(worst, std::abs(s.radius(d(k + 1)) - 2 * s.radius(d(k)) + s.radius(d(k - 1))));
  }
  EXPECT_LT(worst, 1e-3);  // mm, at 0.1 degree steps
}

TEST(Phantom, GeometryIsObliqueAndOffset) {
  const Phantom& ph = default_phantom();
  const VoxelGrid& g = ph.volume.grid;
  EXPECT_GT((g.direction - Eigen::Matrix3d::Identity()).norm(), 0.2);
  EXPECT_NEAR((g.direction.transpose() * g.direction - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(g.direction.determinant(), 1.0, 1e-12);
  EXPECT_GT(g.origin.norm(), 10.0);
  EXPECT_GE(g.spacing.minCoeff(), 0.3);
  EXPECT_LE(g.spacing.maxCoeff(), 0.4);
  EXPECT_EQ(ph.volume.data.size(), static_cast<size_t>(g.count()));
  EXPECT_EQ(ph.volume.file_type, PixelType::UInt8);
  // the probe lies posterior (+y) of the gland, its axis roughly cranio-caudal
  EXPECT_GT((ph.scene.probe_origin - ph.shape.center).normalized().y(), 0.85);
  EXPECT_GT(std::abs(ph.scene.probe_axis().z()), 0.9);
}

TEST(Phantom, TruthIsWatertightAndInsideTheVolume) {
  const Phantom& ph = default_phantom();
  const MeshCheck c = check_mesh(ph.truth);
  EXPECT_TRUE(c.ok()) << "self-intersections " << c.self_intersections;
  EXPECT_TRUE(c.stats.watertight());
  const auto& g = ph.volume.grid;
  for (Eigen::Index i = 0; i < ph.truth.V.rows(); ++i) {
    const Eigen::Vector3d ijk = ph.volume.world_to_index(ph.truth.V.row(i).transpose());
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(ijk(a), 5.0) << "vertex " << i;
      ASSERT_LE(ijk(a), g.size[static_cast<size_t>(a)] - 6.0) << "vertex " << i;
    }
    ASSERT_TRUE(ph.scene.in_fan(ph.truth.V.row(i).transpose(), 2.0)) << "vertex " << i << " outside the fan";
  }
}

TEST(Phantom, LabelMatchesTheTruthVolume) {
  const Phantom& ph = default_phantom();
  long inside = 0;
  for (std::uint8_t v : ph.label) inside += v;
  const double label_ml = inside * ph.volume.grid.spacing.prod() / 1000.0;
  const double mesh_ml = vspring::mesh_stats(ph.truth).volume_ml();
  std::printf("label %.2f mL, truth mesh %.2f mL, analytic %.2f mL\n", label_ml, mesh_ml, ph.shape.volume_ml);
  EXPECT_NEAR(label_ml, mesh_ml, 0.02 * mesh_ml);
  EXPECT_NEAR(mesh_ml, ph.shape.volume_ml, 0.005 * mesh_ml);
  // label 1 exactly where the analytic surface says inside (away from the boundary)
  const StarShape star = ph.shape.star();
  const auto& g = ph.volume.grid;
  long wrong = 0, checked = 0;
  for (int k = 0; k < g.size[2]; k += 3)
    for (int j = 0; j < g.size[1]; j += 3)
      for (int i = 0; i < g.size[0]; i += 3) {
        const double rd = star.radial_distance(g.world(i, j, k));
        if (std::abs(rd) < 0.5) continue;
        ++checked;
        if ((rd < 0) != (ph.label[static_cast<size_t>(g.index(i, j, k))] == 1)) ++wrong;
      }
  EXPECT_GT(checked, 10000);
  EXPECT_EQ(wrong, 0);
}

TEST(Phantom, BoundaryHasContrastWhereVisibleAndNoneWhereFaded) {
  const Phantom& ph = default_phantom();
  const StarShape star = ph.shape.star();
  const auto& g = ph.volume.grid;
  const Eigen::Vector3d C = ph.shape.center;
  double in_sum = 0, out_sum = 0, fin_sum = 0, fout_sum = 0;
  long in_n = 0, out_n = 0, fin_n = 0, fout_n = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const Eigen::Vector3d p = g.world(i, j, k);
        const double rd = star.radial_distance(p);
        if (rd < -3.0 || rd > 3.0) {
          if (rd < -3.0) {  // deep inside the gland
            in_sum += ph.volume.at(i, j, k);
            ++in_n;
          }
          continue;
        }
        const Eigen::Vector3d b = star.boundary_point(p - C);
        const bool faded = ph.scene.fade(C, b) >= 1.0;
        const bool visible = ph.scene.boundary_visible(C, b);
        if (!faded && !visible) continue;
        const float v = ph.volume.at(i, j, k);
        if (rd > 1.5) {  // a shell just outside the capsule echo
          (visible ? out_sum : fout_sum) += v;
          ++(visible ? out_n : fout_n);
        } else if (rd < -1.5 && faded) {
          fin_sum += v;
          ++fin_n;
        }
      }
  ASSERT_GT(in_n, 1000);
  ASSERT_GT(out_n, 1000);
  ASSERT_GT(fout_n, 200);
  ASSERT_GT(fin_n, 200);
  const double in = in_sum / in_n, out = out_sum / out_n, fin = fin_sum / fin_n, fout = fout_sum / fout_n;
  std::printf("grey: gland interior %.1f, shell outside (visible) %.1f; faded sectors: inside %.1f, outside %.1f\n",
              in, out, fin, fout);
  EXPECT_GT(out - in, 40.0);                         // clear contrast where visible
  EXPECT_LT(std::abs(fout - fin), 0.35 * (out - in));  // little where faded
}

TEST(Phantom, BlackOutsideTheFanAndInsideTheProbe) {
  const Phantom& ph = default_phantom();
  const auto& g = ph.volume.grid;
  long outside = 0, nonzero_outside = 0, inside = 0;
  double inside_sum = 0;
  for (int k = 0; k < g.size[2]; k += 2)
    for (int j = 0; j < g.size[1]; j += 2)
      for (int i = 0; i < g.size[0]; i += 2) {
        const Eigen::Vector3d p = g.world(i, j, k);
        const Eigen::Vector3d q = ph.scene.to_probe(p);
        const double r = std::hypot(q.x(), q.y());
        const double theta = std::abs(std::atan2(q.x(), -q.y())) / kDeg;
        const float v = ph.volume.at(i, j, k);
        if (r < ph.scene.probe_radius_mm - 0.5 || theta > ph.scene.fan_half_angle_deg + 1.0 ||
            r > ph.scene.probe_radius_mm + ph.scene.fan_depth_mm + 0.5) {
          ++outside;
          if (v != 0.0f) ++nonzero_outside;
        } else if (ph.scene.in_fan(p, 1.0)) {
          ++inside;
          inside_sum += v;
        }
      }
  EXPECT_GT(outside, 1000);
  EXPECT_EQ(nonzero_outside, 0);
  EXPECT_GT(inside_sum / inside, 40.0);
  const auto [lo, hi] = ph.volume.range();
  EXPECT_EQ(lo, 0.0f);
  EXPECT_EQ(hi, 255.0f);  // the calcifications and capsule saturate
}

TEST(Phantom, CalcificationsCastShadows) {
  const Phantom& ph = default_phantom();
  ASSERT_GE(ph.scene.calcifications.size(), 1u);
  for (const Calcification& c : ph.scene.calcifications) {
    EXPECT_LT(ph.shape.star().radial_distance(c.center), 0.0);  // in the gland
    const Eigen::Vector3d beam = ph.scene.beam_direction(c.center);
    const Eigen::Vector3d side = ph.scene.probe_axis().cross(beam).normalized();
    EXPECT_GT(ph.volume.sample(c.center), 200.0f);  // a bright spot
    double in = 0, off = 0;
    int n = 0;
    for (double t = 4.0; t <= 12.0; t += 0.25)
      for (double e : {-0.3, 0.0, 0.3}) {
        const Eigen::Vector3d p = c.center + t * beam + e * c.radius_mm * ph.scene.probe_axis();
        if (!ph.scene.in_fan(p, 1.0)) continue;
        in += ph.volume.sample(p);
        const Eigen::Vector3d p1 = c.center + t * beam + 3.0 * c.radius_mm * side, p2 = c.center + t * beam - 3.0 * c.radius_mm * side;
        off += 0.5 * (ph.volume.sample(p1) + ph.volume.sample(p2));
        ++n;
      }
    ASSERT_GT(n, 10);
    EXPECT_LT(in / n, 0.6 * off / n) << "no shadow behind the calcification at " << c.center.transpose();
  }
}

TEST(Phantom, MetadataDescribesTheShapeAndScene) {
  const Phantom ph = make_phantom(coarse(5));
  const PhantomMetadata& m = ph.metadata;
  EXPECT_EQ(m.seed, 5u);
  EXPECT_EQ(m.volume_ml, ph.shape.volume_ml);
  EXPECT_EQ(m.center, ph.shape.center);
  EXPECT_EQ(m.probe_origin, ph.scene.probe_origin);
  EXPECT_NEAR(m.probe_axis.norm(), 1.0, 1e-12);
  EXPECT_EQ(m.probe_axis, ph.scene.grid.direction.col(2));
  ASSERT_EQ(m.faded_sectors.size(), ph.scene.faded.size());
  ASSERT_EQ(m.faded_sectors.size(), static_cast<size_t>(ph.options.faded_sectors));
  for (size_t i = 0; i < m.faded_sectors.size(); ++i) {
    EXPECT_EQ(m.faded_sectors[i].name, ph.scene.faded[i].name);
    EXPECT_EQ(m.faded_sectors[i].axis, ph.scene.faded[i].axis);
    EXPECT_EQ(m.faded_sectors[i].half_angle_deg, ph.scene.faded[i].half_angle_deg);
    EXPECT_EQ(m.faded_sectors[i].edge_deg, ph.scene.faded[i].edge_deg);
  }
  ASSERT_EQ(m.calcifications.size(), static_cast<size_t>(ph.options.calcifications));
  for (size_t i = 0; i < m.calcifications.size(); ++i) {
    EXPECT_EQ(m.calcifications[i].center, ph.scene.calcifications[i].center);
    EXPECT_EQ(m.calcifications[i].radius_mm, ph.scene.calcifications[i].radius_mm);
  }
}

TEST(Phantom, DeterministicPerSeedAndThreadCount) {
  const Phantom a = make_phantom(coarse(3, 1)), b = make_phantom(coarse(3, 2)), c = make_phantom(coarse(4, 2));
  EXPECT_EQ(a.volume.data, b.volume.data);
  EXPECT_EQ(a.volume.data, make_phantom(coarse(3, 5)).volume.data);  // more threads than cores, slices handed out as they free
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.truth.V, b.truth.V);
  ASSERT_EQ(a.session.contours.size(), b.session.contours.size());
  for (size_t i = 0; i < a.session.contours.size(); ++i) EXPECT_EQ(a.session.contours[i].points, b.session.contours[i].points);
  EXPECT_EQ(a.session.extra, b.session.extra);
  EXPECT_EQ(a.metadata.volume_ml, b.metadata.volume_ml);
  EXPECT_EQ(a.metadata.probe_origin, b.metadata.probe_origin);
  ASSERT_EQ(a.metadata.calcifications.size(), b.metadata.calcifications.size());
  for (size_t i = 0; i < a.metadata.calcifications.size(); ++i)
    EXPECT_EQ(a.metadata.calcifications[i].center, b.metadata.calcifications[i].center);
  EXPECT_NE(a.volume.data, c.volume.data);
  EXPECT_NE(a.shape.volume_ml, c.shape.volume_ml);
}

TEST(Phantom, DemoSessionLiesOnTheTruthWhereTheBoundaryIsVisible) {
  const Phantom& ph = default_phantom();
  const Session& s = ph.session;
  const Eigen::Vector3d C = ph.shape.center;
  ASSERT_TRUE(s.image.has_value());
  EXPECT_EQ(s.image->path, "volume.mha");
  EXPECT_TRUE(s.image->sha256.empty());
  ASSERT_TRUE(s.display.has_value());
  EXPECT_GT(s.display->window, 50.0);
  EXPECT_LE(s.display->window, 255.0);
  EXPECT_GT(s.display->level, 40.0);
  EXPECT_LT(s.display->level, 215.0);
  EXPECT_FALSE(s.has_fit);
  EXPECT_TRUE(s.extra.empty());  // the "phantom" field is written from ph.metadata (io/phantom_metadata_json.h)
  EXPECT_GE(s.contours.size(), 12u);
  EXPECT_LE(s.contours.size(), 16u);

  const SurfaceDistance dist(ph.truth);
  std::vector<Eigen::Vector3d> normals;
  int transverse = 0, fanned = 0;
  double worst = 0;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    const Contour& c = s.contours[i];
    EXPECT_EQ(c.id, static_cast<int>(i) + 1);
    EXPECT_FALSE(c.closed);
    ASSERT_TRUE(c.plane.has_value());
    ASSERT_GE(c.points.size(), 8u);  // >= 8 mm at 1 mm spacing
    double grey = 0;
    for (const Eigen::Vector3d& p : c.points) {
      EXPECT_LT(std::abs((p - c.plane->origin).dot(c.plane->normal)), 1e-6);
      worst = std::max(worst, dist.distance(p));
      EXPECT_TRUE(ph.scene.boundary_visible(C, p)) << "contour " << c.id << " at " << p.transpose();
      for (const FadedSector& f : ph.scene.faded)
        EXPECT_GT(angle_deg(p - C, f.axis), f.half_angle_deg + f.edge_deg) << "contour " << c.id << " in sector " << f.name;
      grey += ph.volume.sample(p);
    }
    EXPECT_GT(grey / c.points.size(), 40.0) << "contour " << c.id << " drawn in the dark";
    bool seen = false;
    for (const Eigen::Vector3d& n : normals) seen = seen || (n - c.plane->normal).norm() < 1e-12;
    if (!seen) {
      normals.push_back(c.plane->normal);
      const double along = std::abs(c.plane->normal.dot(ph.scene.probe_axis()));
      if (along > 0.99) ++transverse;
      const double off_axis = std::abs((ph.scene.probe_origin - c.plane->origin).dot(c.plane->normal));
      if (along < 1e-9 && off_axis < 1e-6) ++fanned;  // holds the probe axis
    }
  }
  std::printf("demo session: %zu contours on %zu planes (%d transverse, %d fanned about the probe axis), "
              "largest distance to the truth %.2g mm\n",
              s.contours.size(), normals.size(), transverse, fanned, worst);
  EXPECT_LE(worst, 0.1);
  EXPECT_GE(normals.size(), 8u);
  EXPECT_GE(transverse, 3);
  EXPECT_GE(fanned, 2);
  EXPECT_GE(static_cast<int>(normals.size()) - transverse - fanned, 1);  // oblique
}

TEST(Phantom, FadedSectorsAndShadowsAreRecorded) {
  const Phantom& ph = default_phantom();
  ASSERT_EQ(ph.scene.faded.size(), 3u);
  std::set<std::string> names;
  for (const FadedSector& f : ph.scene.faded) {
    names.insert(f.name);
    EXPECT_NEAR(f.axis.norm(), 1.0, 1e-12);
    // a boundary point on the sector's axis is not visible, one well away is
    const Eigen::Vector3d b = ph.shape.star().boundary_point(f.axis);
    EXPECT_FALSE(ph.scene.boundary_visible(ph.shape.center, b));
    EXPECT_DOUBLE_EQ(ph.scene.fade(ph.shape.center, b), 1.0);
  }
  EXPECT_EQ(names.count("anterior"), 1u);
  EXPECT_EQ(ph.scene.calcifications.size(), 3u);
  // the posterior face (towards the probe) is visible
  const Eigen::Vector3d post = ph.shape.star().boundary_point(Eigen::Vector3d::UnitY());
  EXPECT_TRUE(ph.scene.boundary_visible(ph.shape.center, post));
}

TEST(Phantom, RejectsBadOptions) {
  PhantomOptions o;
  o.spacing_mm = 0.05;
  EXPECT_THROW(make_phantom(o), std::invalid_argument);
  o = PhantomOptions{};
  o.threads = 0;
  EXPECT_THROW(make_phantom(o), std::invalid_argument);
  o = PhantomOptions{};
  o.fan_half_angle_deg = 95;
  EXPECT_THROW(make_phantom(o), std::invalid_argument);
}
