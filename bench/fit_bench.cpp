// Fitting speed, one core. Targets (issue 10): 30 partial contours <= 10 ms
// at 384 quads (--levels 0) and <= 50 ms at the default 1,536; 15 closed
// contours of ~12,000 points converged in <= 100 ms; a warm refit after one
// new contour <= 5 ms at 384 quads. Figures in docs/performance.md.
//   build/bench/fit_bench --benchmark_min_time=1
// Input: partial contours (scheme 3) cut from the prostate-like shape.
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "io/shape_model_io.h"
#include "vspring/deform.h"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace {

std::vector<vspring::Contour> contours(int planes, double spacing_mm) {
  static const vspring::TriMesh truth = trusmesh::shape_mesh(trusmesh::prostate_like_shape({10, -20, 35}), 64);
  trusmesh::SampleOptions s;
  s.scheme = trusmesh::Scheme::ObliquePartial;
  s.count = planes;
  s.seed = 3;
  s.spacing_mm = spacing_mm;
  trusmesh::Session session;
  session.contours = trusmesh::sample_contours(truth, s);
  return trusmesh::to_fit_input(session);
}

void report(benchmark::State& state, const vspring::FitResult& r, const std::vector<vspring::Contour>& cs) {
  state.counters["contours"] = static_cast<double>(cs.size());
  state.counters["points"] = r.report.contour_points;
  state.counters["quads"] = static_cast<double>(r.mesh.F.rows());
  state.counters["iterations"] = r.report.iterations;
}

// Levels 0, 1, 2 on ~25 partial contours (16 planes, 1–2 arcs each).
void BM_FitLevels(benchmark::State& state) {
  const auto cs = contours(16, 0.5);
  vspring::FitOptions o;
  o.levels = static_cast<int>(state.range(0));
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  report(state, r, cs);
}
BENCHMARK(BM_FitLevels)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Growth with the number of contour points at the default level: denser
// sampling of the same contours.
void BM_FitPoints(benchmark::State& state) {
  const double spacing = 1.0 / static_cast<double>(state.range(0));  // points per mm
  const auto cs = contours(16, 0.1);
  vspring::FitOptions o;
  o.sample_spacing_mm = spacing;
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  report(state, r, cs);
}
BENCHMARK(BM_FitPoints)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

// The studio's case: one more contour on top of a fitted session, warm start.
void BM_WarmRefit(benchmark::State& state) {
  auto cs = contours(16, 0.5);
  const vspring::Contour extra = cs.back();
  cs.pop_back();
  vspring::Solver solver;
  solver.fit(cs);
  const auto base = *solver.last_base_mesh();
  cs.push_back(extra);
  vspring::FitResult r;
  for (auto _ : state) {
    state.PauseTiming();
    vspring::Solver s;
    s.fit({cs.begin(), cs.end() - 1});
    state.ResumeTiming();
    benchmark::DoNotOptimize(r = s.fit(cs));
  }
  report(state, r, cs);
}
BENCHMARK(BM_WarmRefit)->Unit(benchmark::kMillisecond);

// Issue 20: the same on several shapes, never one (arg 0: shape; 1: levels):
// 0 the prostate-like shape, 1 a rotated 45 x 35 x 30 mm ellipsoid, 2 a
// lobed BPH-like shape, 3 a 40 mm sphere; clean, sigma estimated.
std::vector<vspring::Contour> partial_on(int shape, int n) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  static const std::vector<vspring::TriMesh> truths = {
      trusmesh::shape_mesh(trusmesh::prostate_like_shape({10, -20, 35}), 64),
      trusmesh::shape_mesh(trusmesh::ellipsoid_shape(Eigen::Vector3d::Zero(), {22.5, 17.5, 15}, rot), 64),
      trusmesh::shape_mesh(trusmesh::StarShape{Eigen::Vector3d::Zero(),
                                               [](const Eigen::Vector3d& d) {
                                                 return 19.0 + 3.5 * std::exp(-8 * (d - Eigen::Vector3d(0.8, 0, 0.3).normalized()).squaredNorm()) +
                                                        3.5 * std::exp(-8 * (d - Eigen::Vector3d(-0.8, 0, 0.3).normalized()).squaredNorm()) +
                                                        4.0 * std::exp(-10 * (d - Eigen::Vector3d(0, -0.4, 1).normalized()).squaredNorm());
                                               }},
                           64),
      trusmesh::shape_mesh(trusmesh::ellipsoid_shape(Eigen::Vector3d::Zero(), {20, 20, 20}), 64)};
  trusmesh::SampleOptions s;
  s.scheme = trusmesh::Scheme::ObliquePartial;
  s.count = n;
  s.seed = 1;
  trusmesh::Session session;
  session.contours = trusmesh::sample_contours(truths[static_cast<size_t>(shape)], s);
  session.contours.resize(std::min<size_t>(session.contours.size(), static_cast<size_t>(n)));
  return trusmesh::to_fit_input(session);
}

// The case: 30 partial contours, default options (hand-drawn sigma),
// levels 0 (384 quads) and 1 (1,536 quads).
void BM_Fit30Partial(benchmark::State& state) {
  const auto cs = partial_on(0, 30);
  vspring::FitOptions o;
  o.levels = static_cast<int>(state.range(0));
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  report(state, r, cs);
  state.counters["converged"] = r.report.converged;
}
BENCHMARK(BM_Fit30Partial)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Fit30PartialShapes(benchmark::State& state) {
  const auto cs = partial_on(static_cast<int>(state.range(0)), 30);
  vspring::FitOptions o;
  o.levels = static_cast<int>(state.range(1));
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  report(state, r, cs);
  state.counters["converged"] = r.report.converged;
  state.counters["sigma"] = r.report.uncertainty_estimated_mm;
}
BENCHMARK(BM_Fit30PartialShapes)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->ArgNames({"shape", "levels"})
    ->Unit(benchmark::kMillisecond);

// Issue 11: the anatomical prior (the shipped model) costs at most 1.5x a
// fit without it. 10 and 30 partial contours at the default 1,536 quads,
// prior off (arg 1 = 0) and on (1).
void BM_FitPrior(benchmark::State& state) {
  const auto cs = partial_on(0, static_cast<int>(state.range(0)));
  vspring::FitOptions o;
  if (state.range(1)) o.prior = trusmesh::io::shipped_prior();
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  report(state, r, cs);
  state.counters["prior"] = r.report.prior_used;
}
BENCHMARK(BM_FitPrior)->Args({10, 0})->Args({10, 1})->Args({30, 0})->Args({30, 1})->Unit(benchmark::kMillisecond);

// A dense session: 15 closed contours on oblique planes drawn with a point
// every 0.1 mm (about 12,000 points, like a session drawn by dragging),
// default options (the fit resamples them to 0.5 mm).
void BM_FitDense15Closed(benchmark::State& state) {
  static const vspring::TriMesh truth = trusmesh::shape_mesh(trusmesh::prostate_like_shape({10, -20, 35}), 64);
  trusmesh::SampleOptions s;
  s.scheme = trusmesh::Scheme::ObliqueFull;
  s.count = 15;
  s.seed = 2;
  s.spacing_mm = 0.1;
  trusmesh::Session session;
  session.contours = trusmesh::sample_contours(truth, s);
  const auto cs = trusmesh::to_fit_input(session);
  vspring::FitOptions o;
  vspring::FitResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = vspring::fit_contours(cs, o));
  long drawn = 0;
  for (const auto& c : cs) drawn += static_cast<long>(c.points.rows());
  state.counters["drawn_points"] = static_cast<double>(drawn);
  report(state, r, cs);
  state.counters["converged"] = r.report.converged;
}
BENCHMARK(BM_FitDense15Closed)->Unit(benchmark::kMillisecond);

// Warm refit after one new contour at 384 quads (levels 0), 30 contours.
void BM_WarmRefit384(benchmark::State& state) {
  auto cs = partial_on(0, 30);
  vspring::FitOptions o;
  o.levels = 0;
  vspring::FitResult r;
  for (auto _ : state) {
    state.PauseTiming();
    vspring::Solver s(o);
    s.fit({cs.begin(), cs.end() - 1});
    state.ResumeTiming();
    benchmark::DoNotOptimize(r = s.fit(cs));
  }
  report(state, r, cs);
  state.counters["converged"] = r.report.converged;
}
BENCHMARK(BM_WarmRefit384)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
