// Where the phantom's boundary can be made out (core/synthetic/phantom_visibility.h):
// the invisible fraction of the true surface per difficulty preset (easy <
// clinical < hard, clinical about a third), the image's contrast across the
// boundary where the query says visible and where it says not, each cause
// named where it hides, agreement with the demo session and with the query
// rebuilt from the session's metadata (through JSON), and the presets'
// options. The measured fractions are printed (docs/validation.md quotes them).
#include "core/synthetic/phantom.h"
#include "core/synthetic/phantom_visibility.h"
#include "io/phantom_metadata_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

using namespace trusmesh;

namespace {

PhantomOptions preset(PhantomDifficulty d, unsigned seed, double spacing = 0.8) {
  PhantomOptions o;
  apply_difficulty(o, d);
  o.seed = seed;
  o.spacing_mm = spacing;
  o.mesh_resolution = 32;
  return o;
}

constexpr PhantomDifficulty kAll[] = {PhantomDifficulty::Easy, PhantomDifficulty::Clinical, PhantomDifficulty::Hard};

/// The invisible area fraction of the truth (shape_mesh at 48) for a preset
/// and seed: the scene only, no volume is made.
double invisible_fraction(const PhantomOptions& o, double* by = nullptr) {
  const PhantomShape shape = phantom_shape(o.seed, o.center);
  const PhantomScene scene = phantom_scene(shape, o);
  return PhantomVisibility(shape, scene, o).invisible_fraction(shape_mesh(shape.star(), 48), by);
}

/// Grey step across the boundary at b along the outward unit direction n
/// (the normal; the beam in a shadow, which runs along it): the mean of the
/// image 1.5-3 mm outside minus 1.5-3 mm inside (beyond the capsule echo).
double step(const Volume& v, const Eigen::Vector3d& b, const Eigen::Vector3d& n) {
  double out = 0, in = 0;
  for (double t = 1.5; t <= 3.0; t += 0.5) {
    out += v.sample(b + t * n);
    in += v.sample(b - t * n);
  }
  return (out - in) / 4.0;
}

}  // namespace

TEST(PhantomDifficulty, NamesParseAndPresetsOverride) {
  for (PhantomDifficulty d : kAll) {
    ASSERT_TRUE(parse_difficulty(difficulty_name(d)).has_value());
    EXPECT_EQ(*parse_difficulty(difficulty_name(d)), d);
  }
  EXPECT_FALSE(parse_difficulty("bogus").has_value());
  EXPECT_FALSE(parse_difficulty("Clinical").has_value());
  EXPECT_FALSE(parse_difficulty("").has_value());
  EXPECT_FALSE(PhantomOptions{}.difficulty.has_value());  // the default phantom has no preset

  PhantomOptions o;
  o.seed = 9;
  o.spacing_mm = 0.9;
  apply_difficulty(o, PhantomDifficulty::Hard);
  EXPECT_TRUE(o.difficulty == PhantomDifficulty::Hard);
  EXPECT_EQ(o.seed, 9u);  // not the preset's business
  EXPECT_EQ(o.spacing_mm, 0.9);
  EXPECT_GT(o.tangential_fade, 0.0);
  EXPECT_GT(o.speckle_lateral_mm, PhantomOptions{}.speckle_lateral_mm);  // coarser speckle
  EXPECT_NO_THROW(check_phantom_options(o));
  o.faded_sectors = 1;  // an explicit option after the preset wins
  const PhantomShape shape = phantom_shape(o.seed, o.center);
  EXPECT_EQ(phantom_scene(shape, o).faded.size(), 1u);
  for (PhantomDifficulty d : kAll) {
    PhantomOptions p;
    apply_difficulty(p, d);
    EXPECT_NO_THROW(check_phantom_options(p)) << difficulty_name(d);
  }
}

TEST(PhantomVisibility, InvisibleFractionOrderedEasyClinicalHard) {
  double mean[3] = {0, 0, 0}, mean_default = 0;
  const unsigned seeds = 8;
  std::printf("invisible fraction of the true surface (area), per seed: easy / clinical / hard "
              "[clinical by cause: outside fan, faded, shadow, tangential]; no preset (the default phantom)\n");
  for (unsigned seed = 1; seed <= seeds; ++seed) {
    double f[3], by[4];
    for (int k = 0; k < 3; ++k) f[k] = invisible_fraction(preset(kAll[k], seed, 1.0), k == 1 ? by : nullptr);
    PhantomOptions plain;  // no preset: today's defaults, between easy and clinical
    plain.seed = seed;
    plain.spacing_mm = 1.0;
    const double f0 = invisible_fraction(plain);
    std::printf("  seed %u: %.3f / %.3f / %.3f  [%.3f %.3f %.3f %.3f]; %.3f\n", seed, f[0], f[1], f[2], by[0], by[1], by[2],
                by[3], f0);
    EXPECT_LT(f[0], f0) << "seed " << seed;
    EXPECT_LT(f0, f[1]) << "seed " << seed;
    mean_default += f0 / seeds;
    EXPECT_LT(f[0], f[1]) << "seed " << seed;
    EXPECT_LT(f[1], f[2]) << "seed " << seed;
    EXPECT_LE(f[0], 0.12) << "seed " << seed;  // easy: nearly all visible
    EXPECT_GE(f[1], 0.25) << "seed " << seed;  // clinical: about a third
    EXPECT_LE(f[1], 0.45) << "seed " << seed;
    EXPECT_GE(f[2], 0.42) << "seed " << seed;  // hard: about half
    EXPECT_LE(f[2], 0.65) << "seed " << seed;
    for (int k = 0; k < 3; ++k) mean[k] += f[k] / seeds;
  }
  std::printf("mean over seeds 1-%u: easy %.3f, clinical %.3f, hard %.3f; no preset %.3f\n", seeds, mean[0], mean[1],
              mean[2], mean_default);
  EXPECT_NEAR(mean[1], 1.0 / 3.0, 0.06);
  EXPECT_NEAR(mean[2], 0.5, 0.08);
}

TEST(PhantomVisibility, ImageHasContrastWhereVisibleAndNoneWhereNot) {
  long shadow_points = 0;
  for (PhantomDifficulty d : {PhantomDifficulty::Clinical, PhantomDifficulty::Hard}) {
    for (unsigned seed : {2u, 3u}) {
      const Phantom ph = make_phantom(preset(d, seed));
      const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
      // all points the query calls visible / not; then by cause: 0 clearly
      // visible, 1 faded sector, 2 shadow, 3 grazing beam (each alone, fully)
      double all[2] = {0, 0}, sum[4] = {0, 0, 0, 0};
      long all_n[2] = {0, 0}, n[4] = {0, 0, 0, 0};
      for (Eigen::Index i = 0; i < ph.truth.V.rows(); ++i) {
        const BoundaryVisibility v = vis.at(ph.truth.V.row(i).transpose());
        if (!ph.scene.in_fan(v.boundary, 4.0)) continue;  // the samples stay inside the fan
        const double across_normal = step(ph.volume, v.boundary, v.normal);
        all[v.visible ? 0 : 1] += across_normal;
        ++all_n[v.visible ? 0 : 1];
        int k = -1;
        if (v.visible && v.contrast > 0.9) k = 0;
        else if (v.hidden_by == kHiddenFaded && v.sector_fade > 0.9) k = 1;
        else if (v.hidden_by == kHiddenShadow && v.transmission < 0.1) k = 2;
        else if (v.hidden_by == kHiddenTangential && v.tangential > 0.9) k = 3;
        if (k < 0) continue;
        double s = across_normal;
        if (k == 2) {  // a shadow is a few mm wide along the beam: cross the boundary along it
          if (v.cos_incidence < 0.5) continue;
          const Eigen::Vector3d beam = ph.scene.beam_direction(v.boundary);
          s = step(ph.volume, v.boundary, beam.dot(v.normal) > 0 ? beam : Eigen::Vector3d(-beam));
        }
        sum[k] += s;
        ++n[k];
      }
      const char* names[4] = {"clearly visible", "faded sector", "shadow", "grazing beam"};
      std::printf("%s, seed %u: grey step across the boundary (1.5-3 mm out minus in): visible %.1f (%ld points), "
                  "invisible %.1f (%ld);",
                  difficulty_name(d), seed, all[0] / std::max(1L, all_n[0]), all_n[0], all[1] / std::max(1L, all_n[1]), all_n[1]);
      for (int k = 0; k < 4; ++k) std::printf(" %s %.1f (%ld)", names[k], n[k] ? sum[k] / n[k] : 0.0, n[k]);
      std::printf("\n");
      const std::string what = std::string(difficulty_name(d)) + " seed " + std::to_string(seed);
      ASSERT_GT(all_n[0], 1000) << what;
      ASSERT_GT(all_n[1], 500) << what;
      ASSERT_GT(n[0], 300) << what;
      ASSERT_GT(n[1], 100) << what;
      ASSERT_GT(n[3], 30) << what;
      shadow_points += n[2];
      const double seen = all[0] / all_n[0];
      EXPECT_GT(seen, 25.0) << what;                                // clearly present where visible
      EXPECT_LT(std::abs(all[1] / all_n[1]), 0.3 * seen) << what;  // and mostly gone where not
      EXPECT_GT(sum[0] / n[0], seen) << what;
      for (int k = 1; k < 4; ++k) {
        if (n[k] < 5) continue;  // a seed's shadows may miss the boundary
        EXPECT_LT(std::abs(sum[k] / n[k]), 0.2 * seen) << what << ": " << names[k];  // absent where hidden
      }
    }
  }
  EXPECT_GE(shadow_points, 10);  // the shadows were tested somewhere
}

TEST(PhantomVisibility, NamesEachCause) {
  const PhantomOptions o = preset(PhantomDifficulty::Clinical, 3, 1.0);
  const PhantomShape shape = phantom_shape(o.seed, o.center);
  const PhantomScene scene = phantom_scene(shape, o);
  const PhantomVisibility vis(shape, scene, o);
  const StarShape star = shape.star();
  // a faded sector's axis
  for (const FadedSector& f : scene.faded) {
    const BoundaryVisibility v = vis.at(star.boundary_point(f.axis));
    EXPECT_FALSE(v.visible) << f.name;
    EXPECT_TRUE(v.hidden_by & kHiddenFaded) << f.name;
    EXPECT_EQ(v.sector, f.name);
    EXPECT_NE(v.why().find("faded sector (" + f.name + ")"), std::string::npos) << v.why();
  }
  // the boundary straight behind a calcification along the beam
  int shadowed = 0;
  for (const Calcification& c : scene.calcifications) {
    const Eigen::Vector3d beam = scene.beam_direction(c.center);
    double t = 0;
    while (star.radial_distance(c.center + t * beam) < 0) t += 0.05;
    const BoundaryVisibility v = vis.at(c.center + t * beam);
    EXPECT_LT(v.transmission, 0.5) << c.center.transpose();
    EXPECT_FALSE(v.visible);
    EXPECT_TRUE(v.hidden_by & kHiddenShadow);
    shadowed += (v.hidden_by & kHiddenShadow) ? 1 : 0;
  }
  EXPECT_EQ(shadowed, static_cast<int>(scene.calcifications.size()));
  // the apex and base, where the beam (perpendicular to the probe axis) grazes the boundary
  for (double sign : {-1.0, 1.0}) {
    const BoundaryVisibility v = vis.at(star.boundary_point(sign * scene.probe_axis()));
    EXPECT_LT(v.cos_incidence, 0.2);
    EXPECT_TRUE(v.hidden_by & kHiddenTangential);
  }
  // the posterior face, towards the probe: head-on, visible
  const BoundaryVisibility post = vis.at(star.boundary_point(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(post.visible) << post.why();
  EXPECT_EQ(post.why(), "visible");
  EXPECT_GT(post.cos_incidence, 0.9);
  // a point far from the boundary answers for the boundary point radially through it
  const BoundaryVisibility far = vis.at(shape.center + Eigen::Vector3d(0, -200, 0));
  EXPECT_EQ(far.visible, vis.at(star.boundary_point(Eigen::Vector3d(0, -1, 0))).visible);  // radially: the same boundary point
}

TEST(PhantomVisibility, DemoSessionDrawnOnlyWhereVisible) {
  for (PhantomDifficulty d : kAll) {
    const Phantom ph = make_phantom(preset(d, 4, 1.0));
    const PhantomVisibility vis(ph.shape, ph.scene, ph.options);
    ASSERT_GE(ph.session.contours.size(), 6u) << difficulty_name(d);
    for (const Contour& c : ph.session.contours)
      for (const Eigen::Vector3d& p : c.points) {
        const BoundaryVisibility v = vis.at(p);
        EXPECT_TRUE(v.visible) << difficulty_name(d) << " contour " << c.id << ": " << v.why();
        EXPECT_GE(v.contrast, 0.9) << difficulty_name(d) << " contour " << c.id;
      }
  }
}

TEST(PhantomVisibility, FromTheSessionMetadataAlone) {
  const PhantomOptions o = preset(PhantomDifficulty::Clinical, 6, 1.0);
  const PhantomShape shape = phantom_shape(o.seed, o.center);
  const PhantomScene scene = phantom_scene(shape, o);
  const PhantomMetadata m = phantom_metadata(shape, scene, o);
  EXPECT_EQ(m.difficulty, "clinical");
  ASSERT_TRUE(m.visibility.has_value());
  const PhantomMetadata back = io::parse_phantom_metadata(io::phantom_metadata_json(m), "session.json");
  const PhantomVisibility mem(shape, scene, o), file(back);
  const vspring::TriMesh truth = shape_mesh(shape.star(), 48);
  long differ = 0;
  double worst = 0;
  for (Eigen::Index i = 0; i < truth.V.rows(); ++i) {
    const BoundaryVisibility a = mem.at(truth.V.row(i).transpose()), b = file.at(truth.V.row(i).transpose());
    differ += a.visible != b.visible || a.hidden_by != b.hidden_by;
    worst = std::max(worst, std::abs(a.contrast - b.contrast));
  }
  EXPECT_LE(differ, 2) << "of " << truth.V.rows();  // 10 significant digits: at most a borderline point flips
  EXPECT_LT(worst, 1e-5);
  EXPECT_NEAR(mem.invisible_fraction(truth), file.invisible_fraction(truth), 1e-3);

  // the default phantom (no preset) records no visibility block
  PhantomOptions plain = o;
  plain.difficulty.reset();
  const PhantomMetadata legacy = phantom_metadata(shape, scene, plain);
  EXPECT_TRUE(legacy.difficulty.empty());
  EXPECT_FALSE(legacy.visibility.has_value());
  EXPECT_THROW(PhantomVisibility{legacy}, std::invalid_argument);
}
