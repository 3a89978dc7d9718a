// The studio's slice reslicing (issue 4: reslice_ms <= 5 for a 256^3 volume):
// app/studio/views/slice_reslicer.h's two engines on the same oblique planes, a
// 750 x 916 grid (the studio's slice view in its 1600 x 1000 window) across a
// 256^3 float volume with 0.5 mm voxels and a rotated direction matrix.
//   build/bench/reslice_bench --benchmark_min_time=2
// Threads: VTK's SMP pool (TBB in Debian's VTK) for both; pass
// VTK_SMP_MAX_THREADS=1 for one core.
#include "app/studio/views/slice_reslicer.h"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

using trusmesh::SliceGrid;
using trusmesh::SlicePlane;
using trusmesh::Volume;
using trusmesh::studio::SliceReslicer;

namespace {

std::shared_ptr<Volume> cube() {
  static std::shared_ptr<Volume> v = [] {
    auto v = std::make_shared<Volume>();
    v->grid.size = {256, 256, 256};
    v->grid.spacing = Eigen::Vector3d(0.5, 0.5, 0.5);
    v->grid.origin = Eigen::Vector3d(-64, -64, -64);
    v->grid.direction = Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    v->data.resize(static_cast<size_t>(v->grid.count()));
    std::mt19937 rng(1);
    for (float& x : v->data) x = static_cast<float>(rng() % 200);
    return v;
  }();
  return v;
}

// The k-th position of the studio's --benchmark-reslice wobble (up to ~25
// degrees about an axial plane through the centre).
// rows: 0 = rows run along the volume's i axis (memory order), 1 = along k
// (the worst case: every pixel step changes z-plane).
SlicePlane oblique(int k, int rows) {
  const Eigen::Matrix3d& d = cube()->grid.direction;
  SlicePlane p = rows == 0 ? SlicePlane(trusmesh::grid_center(cube()->grid), d.col(0), d.col(1))
                           : SlicePlane(trusmesh::grid_center(cube()->grid), d.col(2), d.col(1));
  const double t = 0.37 * k;
  p.tilt(0.45 * std::sin(t), 0.35 * std::sin(1.7 * t + 0.4));
  return p;
}

SliceGrid view_grid() {
  SliceGrid g;
  g.width = 750;
  g.height = 916;
  g.spacing = 1.03 * 181.0 / 916;  // the volume's diagonal cut fills the view's height, as fit() does
  g.origin = -0.5 * g.spacing * Eigen::Vector2d(g.width - 1, g.height - 1);
  return g;
}

void run(benchmark::State& state, SliceReslicer::Engine engine) {
  SliceReslicer r(engine);
  r.set_volume(cube());
  const SliceGrid g = view_grid();
  int k = 0;
  const int rows = static_cast<int>(state.range(0));
  // Between frames the studio renders (llvmpipe) and the volume leaves the
  // caches: so does it here, outside the timing.
  static std::vector<char> other(96 << 20);
  for (auto _ : state) {
    state.PauseTiming();
    for (size_t i = 0; i < other.size(); i += 64) other[i] = static_cast<char>(other[i] + 1);
    state.ResumeTiming();
    benchmark::DoNotOptimize(r.reslice(oblique(++k % 64, rows), g));
  }
  state.counters["pixels"] = static_cast<double>(g.width) * g.height;
}

void BM_Reslice_Rows(benchmark::State& state) { run(state, SliceReslicer::Engine::Rows); }
void BM_Reslice_VtkImageReslice(benchmark::State& state) { run(state, SliceReslicer::Engine::VtkImageReslice); }

void BM_WindowLevel(benchmark::State& state) {
  SliceReslicer r;
  r.set_volume(cube());
  const SliceGrid g = view_grid();
  r.reslice(oblique(3, 0), g);
  std::vector<std::uint8_t> grey(static_cast<size_t>(g.width) * g.height);
  trusmesh::WindowLevel wl;
  wl.window = 150;
  wl.level = 90;
  for (auto _ : state) trusmesh::studio::apply_window_level(wl, r.values(), grey.size(), grey.data());
}

}  // namespace

BENCHMARK(BM_Reslice_Rows)->Arg(0)->Arg(1)->ArgName("rows_along_k")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reslice_VtkImageReslice)->Arg(0)->Arg(1)->ArgName("rows_along_k")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WindowLevel)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
