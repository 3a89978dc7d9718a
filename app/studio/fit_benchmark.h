// app/studio/fit_benchmark.h — `trusmesh-studio --benchmark-fit N`: on the
// session that is open (by default the phantom demo, 15 contours), N times:
// delete one contour (k mod count), wait for the final fit, then add it back
// the way the end of a stroke does (SessionModel::addContour) and time, from
// that call, the warm-start preview and the cold fit until each is rendered
// in both views. Prints medians and maxima.
#pragma once

#include <string>
#include <vector>

namespace trusmesh::studio {

class MainWindow;

struct FitBenchmarkResult {
  int trials = 0;
  int contours = 0;      ///< in the session
  long points = 0;       ///< contour points as drawn
  long quads = 0;        ///< of the fitted surface
  int resolution = 0, levels = 0;
  std::vector<double> preview_ms;   ///< stroke end -> warm preview on screen
  std::vector<double> final_ms;     ///< stroke end -> cold fit on screen
  std::vector<double> warm_fit_ms;  ///< the warm fit alone (FitReport::fit_ms)
  std::vector<double> cold_fit_ms;  ///< the cold fit alone
  std::vector<double> warm_worker_ms, cold_worker_ms;  ///< fit + support map, statistics, slicer in the worker
  std::vector<double> apply_ms;     ///< GUI thread: overlays + rendering both views, per result
  std::vector<double> preview_delivered_ms, final_delivered_ms;  ///< stroke end -> result reaches the GUI thread
  std::vector<double> edit_ms;      ///< the addContour call itself (the GUI thread's synchronous reactions)
  std::string error;                ///< non-empty: could not run
};

/// Runs the benchmark on the window's open session (needs >= 3 contours).
FitBenchmarkResult run_fit_benchmark(MainWindow& window, int trials);

/// The lines the command prints ("preview_ms: median X max Y" ...).
std::string format_fit_benchmark(const FitBenchmarkResult& r);

}  // namespace trusmesh::studio
