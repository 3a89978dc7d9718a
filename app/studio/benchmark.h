// app/studio/benchmark.h — `trusmesh-studio --benchmark-reslice N`: the
// window at 1600 x 1000, the plane tilted through N oblique positions as a
// drag would (3D view throttled as in the studio), each frame rendered and
// put on screen; and the floor: the same window re-rendering an unchanged
// scene N times. All in one run.
#pragma once

#include <string>

namespace trusmesh::studio {

class MainWindow;

struct BenchmarkResult {
  int frames = 0;
  int width = 0, height = 0;       ///< the window
  int slice_width = 0, slice_height = 0;  ///< the 2D view's pixels (= the reslice's)
  std::string volume;              ///< "nx x ny x nz"
  double reslice_ms = 0;           ///< mean reslice + grey mapping per frame (2D view, plus the 3D slice when it updated)
  double reslice_2d_ms = 0;        ///< mean for the 2D view alone
  double frame_fps = 0;            ///< end to end, as the studio renders during a drag
  double frame_fps_unthrottled = 0;  ///< the same with the 3D view rendered on every frame
  double floor_fps = 0;            ///< re-rendering the unchanged window
};

/// Runs the benchmark on the window's current volume (needs one loaded).
BenchmarkResult run_reslice_benchmark(MainWindow& window, int frames);

/// The lines the command prints ("reslice_ms: X" ...).
std::string format_benchmark(const BenchmarkResult& r);

}  // namespace trusmesh::studio
