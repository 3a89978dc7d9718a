// Speckle reduction of a 2D slice (io/speckle.h): every filter lowers the
// speckle's coefficient of variation in a homogeneous region and keeps a
// step edge where it was; off is the identity; NaN stays NaN; names parse;
// bad sizes and parameters throw.
#include "io/speckle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

using namespace trusmesh;

namespace {

constexpr int kW = 200, kH = 160;
constexpr double kPixel = 0.15;  // mm, a 512^2 view of ~ 77 mm
constexpr int kEdge = 100;       // the step between column 99 and 100

/// Multiplicative Rayleigh-like speckle (exponential intensity, grain of ~2
/// pixels by a 3x3 box) on a step: 60 left of the edge, 140 right. Fixed seed.
std::vector<float> speckled_step(unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> e(1.0);
  std::vector<double> n(static_cast<size_t>(kW) * kH);
  for (double& v : n) v = e(rng);
  std::vector<float> img(n.size());
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      double s = 0;
      int c = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = std::clamp(i + di, 0, kW - 1), b = std::clamp(j + dj, 0, kH - 1);
          s += n[static_cast<size_t>(b) * kW + a], ++c;
        }
      const double base = i < kEdge ? 60.0 : 140.0;
      img[static_cast<size_t>(j) * kW + i] = static_cast<float>(base * s / c);
    }
  return img;
}

/// Coefficient of variation in the box [i0, i1) x [j0, j1).
double cv(const std::vector<float>& img, int i0, int i1, int j0, int j1) {
  double s = 0, s2 = 0;
  int n = 0;
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const double v = img[static_cast<size_t>(j) * kW + i];
      s += v, s2 += v * v, ++n;
    }
  const double m = s / n;
  return std::sqrt(std::max(0.0, s2 / n - m * m)) / m;
}

/// The edge's position (pixels, continuous): where the row-averaged profile
/// crosses the midpoint between the two sides' means.
double edge_position(const std::vector<float>& img) {
  std::vector<double> p(kW, 0.0);
  for (int j = 20; j < kH - 20; ++j)
    for (int i = 0; i < kW; ++i) p[static_cast<size_t>(i)] += img[static_cast<size_t>(j) * kW + i] / (kH - 40);
  double lo = 0, hi = 0;
  for (int i = 40; i < 80; ++i) lo += p[static_cast<size_t>(i)] / 40;
  for (int i = 120; i < 160; ++i) hi += p[static_cast<size_t>(i)] / 40;
  const double mid = 0.5 * (lo + hi);
  for (int i = 80; i < 120; ++i)
    if (p[static_cast<size_t>(i)] < mid && p[static_cast<size_t>(i + 1)] >= mid)
      return i + (mid - p[static_cast<size_t>(i)]) / (p[static_cast<size_t>(i + 1)] - p[static_cast<size_t>(i)]);
  return -1;
}

}  // namespace

TEST(Speckle, NamesRoundTripAndBadNamesThrow) {
  for (SpeckleFilter f : speckle_filters()) EXPECT_EQ(parse_speckle_filter(speckle_filter_name(f)), f);
  EXPECT_EQ(parse_speckle_filter("curvature_flow"), SpeckleFilter::curvature_flow);
  EXPECT_EQ(speckle_filters().size(), 4u);
  try {
    parse_speckle_filter("gaussian");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gaussian"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("anisotropic-diffusion"), std::string::npos);
  }
}

TEST(Speckle, OffIsTheIdentity) {
  const std::vector<float> in = speckled_step();
  std::vector<float> out(in.size(), -1.0f);
  reduce_speckle(SpeckleFilter::off, in.data(), out.data(), kW, kH, kPixel);
  EXPECT_EQ(out, in);
  std::vector<float> same = in;
  reduce_speckle(SpeckleFilter::off, same, kW, kH, kPixel, SpeckleQuality::cheap);
  EXPECT_EQ(same, in);
}

TEST(Speckle, EachFilterLowersTheSpeckleAndKeepsTheEdge) {
  const std::vector<float> in = speckled_step();
  const double cv_left = cv(in, 20, 80, 20, 140), cv_right = cv(in, 120, 180, 20, 140);
  const double edge = edge_position(in);
  ASSERT_NEAR(edge, kEdge - 0.5, 1.0);
  for (SpeckleFilter f : {SpeckleFilter::median, SpeckleFilter::curvature_flow, SpeckleFilter::anisotropic_diffusion})
    for (SpeckleQuality q : {SpeckleQuality::full, SpeckleQuality::cheap}) {
      std::vector<float> out(in.size());
      reduce_speckle(f, in.data(), out.data(), kW, kH, kPixel, q);
      const double l = cv(out, 20, 80, 20, 140), r = cv(out, 120, 180, 20, 140);
      std::printf("%-22s %-5s CV %.3f -> %.3f (left), %.3f -> %.3f (right), edge %.2f -> %.2f px\n",
                  speckle_filter_name(f), q == SpeckleQuality::full ? "full" : "cheap", cv_left, l, cv_right, r, edge,
                  edge_position(out));
      EXPECT_LT(l, 0.8 * cv_left) << speckle_filter_name(f);
      EXPECT_LT(r, 0.8 * cv_right) << speckle_filter_name(f);
      EXPECT_NEAR(edge_position(out), edge, 1.0) << speckle_filter_name(f);
    }
}

TEST(Speckle, EachFilterOnItsOwnWithoutTheShrink) {
  // work_pixel_mm = 0: the ITK filter alone at the slice's pixels.
  const std::vector<float> in = speckled_step();
  const double cv_left = cv(in, 20, 80, 20, 140), edge = edge_position(in);
  SpeckleParams p;
  p.work_pixel_mm = 0;
  for (SpeckleFilter f : {SpeckleFilter::median, SpeckleFilter::curvature_flow, SpeckleFilter::anisotropic_diffusion}) {
    std::vector<float> out(in.size());
    reduce_speckle(f, in.data(), out.data(), kW, kH, kPixel, SpeckleQuality::full, p);
    const SpecklePlan plan = speckle_plan(f, kPixel, SpeckleQuality::full, p);
    std::printf("%-22s alone (radius %d, %d iterations): CV %.3f -> %.3f, edge %.2f -> %.2f px\n",
                speckle_filter_name(f), plan.median_radius, plan.iterations, cv_left, cv(out, 20, 80, 20, 140), edge,
                edge_position(out));
    EXPECT_EQ(plan.shrink, 1);
    EXPECT_LT(cv(out, 20, 80, 20, 140), 0.8 * cv_left) << speckle_filter_name(f);
    EXPECT_NEAR(edge_position(out), edge, 1.0) << speckle_filter_name(f);
  }
}

TEST(Speckle, InPlaceEqualsOutOfPlaceAndIsDeterministic) {
  const std::vector<float> in = speckled_step();
  for (SpeckleFilter f : speckle_filters()) {
    std::vector<float> a(in.size()), b = in, c(in.size());
    reduce_speckle(f, in.data(), a.data(), kW, kH, kPixel);
    reduce_speckle(f, b, kW, kH, kPixel);
    reduce_speckle(f, in.data(), c.data(), kW, kH, kPixel);
    EXPECT_EQ(a, b) << speckle_filter_name(f);
    EXPECT_EQ(a, c) << speckle_filter_name(f);
  }
}

TEST(Speckle, NanStaysNanAndDoesNotSpread) {
  std::vector<float> in = speckled_step();
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < 10; ++i) in[static_cast<size_t>(j) * kW + i] = std::nanf("");
  for (SpeckleFilter f : speckle_filters()) {
    std::vector<float> out(in.size());
    reduce_speckle(f, in.data(), out.data(), kW, kH, kPixel);
    for (size_t k = 0; k < in.size(); ++k)
      ASSERT_EQ(std::isnan(out[k]), std::isnan(in[k])) << speckle_filter_name(f) << " at " << k;
  }
}

TEST(Speckle, ParametersInMmBecomePixels) {
  // At 0.15 mm the working pixel 0.3 mm is a shrink by 2; at 0.5 mm none.
  EXPECT_EQ(speckle_plan(SpeckleFilter::median, 0.15).shrink, 2);
  EXPECT_EQ(speckle_plan(SpeckleFilter::median, 0.5).shrink, 1);
  EXPECT_EQ(speckle_plan(SpeckleFilter::median, 0.15).median_radius, 1);
  EXPECT_EQ(speckle_plan(SpeckleFilter::anisotropic_diffusion, 0.15, SpeckleQuality::cheap).shrink, 4);  // 0.6 mm
  EXPECT_EQ(speckle_plan(SpeckleFilter::anisotropic_diffusion, 0.15, SpeckleQuality::cheap).iterations, 0);
  SpeckleParams p;
  p.median_radius_mm = 1.0;
  EXPECT_EQ(speckle_plan(SpeckleFilter::median, 0.1, SpeckleQuality::full, p).median_radius, 3);  // 1 mm / 0.3 mm
  EXPECT_EQ(speckle_plan(SpeckleFilter::median, 0.1, SpeckleQuality::cheap, p).median_radius, 1);
  EXPECT_GE(speckle_plan(SpeckleFilter::curvature_flow, 0.15).iterations, 1);
  EXPECT_LE(speckle_plan(SpeckleFilter::anisotropic_diffusion, 0.05).iterations, SpeckleParams{}.diffusion_max_iterations);
  EXPECT_EQ(speckle_plan(SpeckleFilter::off, 0.15).iterations, 0);
}

TEST(Speckle, BadSizesAndParametersThrow) {
  std::vector<float> img(100, 1.0f), out(100);
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, img.data(), out.data(), 0, 100, 0.2), std::invalid_argument);
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, img.data(), out.data(), 10, -1, 0.2), std::invalid_argument);
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, img, 10, 11, 0.2), std::invalid_argument);  // 100 != 110
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, img, 10, 10, 0.0), std::invalid_argument);
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, img, 10, 10, std::nan("")), std::invalid_argument);
  EXPECT_THROW(reduce_speckle(SpeckleFilter::median, nullptr, out.data(), 10, 10, 0.2), std::invalid_argument);
  SpeckleParams p;
  p.time_step = 0.5;
  EXPECT_THROW(reduce_speckle(SpeckleFilter::anisotropic_diffusion, img, 10, 10, 0.2, SpeckleQuality::full, p),
               std::invalid_argument);
  // A slice smaller than the shrink factor still works.
  std::vector<float> tiny(1, 5.0f);
  EXPECT_NO_THROW(reduce_speckle(SpeckleFilter::anisotropic_diffusion, tiny, 1, 1, 0.05));
  EXPECT_FLOAT_EQ(tiny[0], 5.0f);
}
