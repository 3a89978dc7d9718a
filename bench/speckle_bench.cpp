// Assisted contouring's speed (issue 12, docs/assist.md). Targets on 2
// cores: each speckle filter <= 30 ms per 512^2 slice (io/speckle.h; ITK's
// filters use every core), one proposal on one plane (sampling + speckle
// reduction + detection, core/assist/boundary_detector.h) <= 300 ms.
//   build/bench/speckle_bench --benchmark_min_time=1
// Input: the phantom at its default options (seed 1, 0.35 mm voxels): a
// 512^2 slice at 0.16 mm (an 82 mm view) across the probe axis through the
// gland's centre; for the proposal, the oblique plane (0.5, 0.2, 1) through
// the centre with the truth's cut inflated by 3 mm as the prior.
#include "core/assist/boundary_detector.h"
#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom.h"
#include "core/geometry/plane_sampling.h"
#include "io/speckle.h"

#include <benchmark/benchmark.h>

namespace {

using namespace trusmesh;

const Phantom& phantom() {
  static const Phantom ph = make_phantom(PhantomOptions{});
  return ph;
}

constexpr int kSize = 512;
constexpr double kPixel = 0.16;

const std::vector<float>& slice512() {
  static const std::vector<float> s = [] {
    const Phantom& ph = phantom();
    const SlicePlane plane = SlicePlane::from_plane(Plane{ph.metadata.center, ph.metadata.probe_axis});
    SliceGrid g;
    g.spacing = kPixel;
    g.width = g.height = kSize;
    g.origin = Eigen::Vector2d::Constant(-0.5 * kPixel * (kSize - 1));
    std::vector<float> out(static_cast<size_t>(kSize) * kSize);
    sample_plane(ph.volume, plane, g, out.data());
    return out;
  }();
  return s;
}

// Arg 0: the filter (0 off, 1 median, 2 curvature flow, 3 anisotropic
// diffusion); arg 1: 0 full, 1 cheap (while the plane moves).
void BM_Speckle512(benchmark::State& state) {
  const SpeckleFilter f = speckle_filters()[static_cast<size_t>(state.range(0))];
  const SpeckleQuality q = state.range(1) ? SpeckleQuality::cheap : SpeckleQuality::full;
  const std::vector<float>& in = slice512();
  std::vector<float> out(in.size());
  for (auto _ : state) {
    reduce_speckle(f, in.data(), out.data(), kSize, kSize, kPixel, q);
    benchmark::DoNotOptimize(out.data());
  }
  const SpecklePlan plan = speckle_plan(f, kPixel, q);
  state.SetLabel(std::string(speckle_filter_name(f)) + (state.range(1) ? " cheap" : " full"));
  state.counters["shrink"] = plan.shrink;
  state.counters["radius"] = plan.median_radius;
  state.counters["iterations"] = plan.iterations;
}
BENCHMARK(BM_Speckle512)
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({3, 0})->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

// The proposal's input: the oblique plane through the centre, the truth's
// cut inflated by 3 mm as the prior (plane coordinates), the probe's beam
// (world), the detector's default options.
struct ProposalInput {
  SlicePlane plane;
  std::vector<Eigen::Vector2d> prior;
  BeamModel beam;
  BoundaryDetectorOptions opt;
};

const ProposalInput& proposal_input() {
  static const ProposalInput in = [] {
    const Phantom& ph = phantom();
    const SlicePlane plane =
        SlicePlane::from_plane(Plane{ph.metadata.center, Eigen::Vector3d(0.5, 0.2, 1.0).normalized()});
    const MeshSlicer slicer(ph.truth);
    return ProposalInput{plane, offset_curve(surface_prior(slicer, plane), 3.0),
                         BeamModel{ph.metadata.probe_origin, ph.metadata.probe_axis}, BoundaryDetectorOptions{}};
  }();
  return in;
}

// One proposal: sample the band's grid at 0.3 mm, speckle-reduce it (arg:
// the filter as above), detect with the probe's beam.
void BM_ProposeOnPlane(benchmark::State& state) {
  const Phantom& ph = phantom();
  const SpeckleFilter f = speckle_filters()[static_cast<size_t>(state.range(0))];
  const auto& [plane, prior, beam, opt] = proposal_input();
  double runs = 0, length = 0, pixels = 0;
  for (auto _ : state) {
    const SliceGrid grid = grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3);
    SliceImage im = sample_slice(ph.volume, plane, grid);
    reduce_speckle(f, im.pixels, grid.width, grid.height, grid.spacing);
    const BoundaryProposal p = detect_boundary(im, prior, opt, &beam);
    runs = static_cast<double>(p.runs.size());
    length = 0;
    for (const auto& r : p.runs) length += r.length_mm;
    pixels = static_cast<double>(grid.width) * grid.height;
    benchmark::DoNotOptimize(p.runs.data());
  }
  state.SetLabel(speckle_filter_name(f));
  state.counters["runs"] = runs;
  state.counters["run_mm"] = length;
  state.counters["pixels"] = pixels;
}
BENCHMARK(BM_ProposeOnPlane)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// Detection alone on an already sampled and filtered image.
void BM_DetectOnly(benchmark::State& state) {
  const Phantom& ph = phantom();
  const auto& [plane, prior, beam, opt] = proposal_input();
  const SliceGrid grid = grid_around(prior, opt.band_mm + opt.window_mm + 1.0, 0.3);
  SliceImage im = sample_slice(ph.volume, plane, grid);
  reduce_speckle(SpeckleFilter::median, im.pixels, grid.width, grid.height, grid.spacing);
  for (auto _ : state) {
    const BoundaryProposal p = detect_boundary(im, prior, opt, &beam);
    benchmark::DoNotOptimize(p.runs.data());
  }
  state.counters["columns"] = static_cast<double>(detect_boundary(im, prior, opt, &beam).trace.offset.size());
}
BENCHMARK(BM_DetectOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
