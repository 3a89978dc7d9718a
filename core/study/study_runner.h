// core/study/study_runner.h — planning and running a validation study (`trusmesh
// study`, the seed paper's Sec. 3.2, Figs. 12-13, and its Table 1) without
// files, processes or Qt: every truth x scheme x count x seed x noise kind x
// noise sigma is cut into contours (study::sample_n_contours), each method
// fits them and the fit is scored against the truth (core/study/evaluate.h). The
// rows go to the tables of core/study/study.h; app/cli/cmd_study.cpp parses the
// options, loads the truths, writes the files and draws the plot.
//
// Methods: vspring (vspring::fit_contours, default options, once per
// uncertainty sigma: FitOptions::uncertainty_mm), laplacian (the same with
// Smoothing::Laplacian and uncertainty 0: the exact springs, so that the
// baseline does not change with the uncertainty model), rbf (the surface
// StudyOptions::rbf_surface makes, io::rbf_surface in the command; closed
// contours only, n/a otherwise). Cases run on core/parallel.h; the rows do
// not depend on the number of threads (only fit_ms does).
#pragma once

#include "core/study/evaluate.h"
#include "core/session/session.h"
#include "core/study/study.h"
#include "vspring/mesh.h"

#include <functional>
#include <memory>
#include <limits>
#include <string>
#include <vector>

namespace trusmesh::study {

/// The method names, in the order of the tables.
inline const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"vspring", "laplacian", "rbf"};
  return names;
}
/// The noise kinds (SampleOptions::noise_kind) by name.
inline const std::vector<std::string>& noise_kind_names() {
  static const std::vector<std::string> names = {"white", "hand"};
  return names;
}

/// The uncertainty of the laplacian baseline's fits: exact springs, as before
/// the uncertainty model (the baseline does not take one).
constexpr double kLaplacianUncertaintyMm = 0.0;

/// The noise axis: a list of sigmas, or one range LO..HI (LO < HI) from which
/// each case draws its own sigma.
struct NoiseSpec {
  std::vector<double> levels;  ///< list: distinct, in the order given (mm)
  bool range = false;
  double lo = 0, hi = 0;       ///< range; for a list the smallest and largest level
  /// As the command line takes it: "0,0.5,1" or "0.5..1" (%g).
  std::string text() const;
};

/// Parses "0.7", "0,0.5,1" or "0.5..1" (a range with LO == HI is the one
/// sigma LO). Throws std::invalid_argument with a message that starts with
/// "--noise: " for a negative or non-numeric sigma, an empty item, a list
/// mixed with a range, or LO > HI.
NoiseSpec parse_noise(const std::string& text);

/// The study's axes (every list distinct, in the order given).
struct Axes {
  std::vector<int> schemes{1, 2, 3};     ///< 1, 2, 3 (core/synthetic/shapes.h Scheme)
  std::vector<int> counts;               ///< contours per case, 2..1000
  std::vector<std::string> methods{"vspring", "laplacian", "rbf"};  ///< of method_names()
  NoiseSpec noise{{0.0}, false, 0.0, 0.0};
  std::vector<std::string> kinds{"white"};  ///< of noise_kind_names()
  std::vector<double> uncertainties;     ///< vspring's sigmas (mm); empty: the fit's default
};

/// The axes with every list distinct (first occurrence kept), no noise kind:
/// white, no uncertainty: the fit's default. Throws std::invalid_argument
/// ("study: ...") for an empty list of schemes, counts or methods, a scheme
/// outside 1..3, a count outside 2..1000, or an unknown method or noise kind.
Axes normalised(const Axes& axes);

/// The fits of one set of contours: (method, uncertainty), vspring once per
/// uncertainty, the others once (uncertainty NaN: they take none).
std::vector<std::pair<std::string, double>> fits_of(const Axes& axes);

/// A true surface with the scoring reference built once (shared by the
/// cases, read concurrently).
struct Truth {
  std::string name;            ///< unique among the study's truths (the tables' column)
  std::string path;            ///< where it was read from (for the report)
  bool label = false;          ///< the smoothed surface of a label map
  vspring::TriMesh mesh;       ///< closed, world mm
  std::shared_ptr<const Reference> ref;
  double volume_ml = 0;        ///< |enclosed volume|
};
/// A Truth of `mesh` with its Reference at `density` samples per mm^2.
/// Throws std::invalid_argument for a mesh without area (Reference).
Truth make_truth(std::string name, std::string path, bool label, vspring::TriMesh mesh, double density);

/// The surface of the RBF baseline from closed contours (world mm).
using RbfSurface = std::function<vspring::TriMesh(const std::vector<Contour>&)>;
/// Told when a stage starts (done 0) and after every finished case: the
/// stage ("study", "repeatability: reconstructions", "repeatability:
/// pairs"), cases done and the stage's total. Calls come from the worker
/// threads but never at the same time, with `done` increasing within a stage.
using ProgressFn = std::function<void(const std::string& stage, long done, long total)>;

struct StudyOptions {
  Axes axes;
  int seeds = 3;                ///< convergence: seeds 1..seeds per truth, scheme and count
  int users = 0;                ///< repeatability: simulated users (seeds 1..users), >= 2; 0: convergence
  double noise_corr_mm = 5.0;   ///< hand noise: correlation length along the arc (SampleOptions::noise_corr_mm)
  bool dice = false;            ///< convergence: also score Dice (slower)
  double density = 2.0;         ///< sample points per mm^2 for the distances
  double voxel_mm = 0.25;       ///< voxel size for Dice
  int threads = 0;              ///< worker threads; 0: one per core
  RbfSurface rbf_surface;       ///< the rbf method's surface; empty: rbf cases fail ("no RBF surface available")
  ProgressFn progress;          ///< optional
};

/// One fit of one set of contours.
struct Fitted {
  std::string status = "ok";    ///< "ok", "n/a", "failed"
  std::string note;             ///< why n/a or failed
  vspring::TriMesh mesh;        ///< triangulated, world mm (status "ok")
  double ms = 0;                ///< wall time of the fit
  // vspring only (else -1 / NaN):
  int converged = -1;           ///< FitReport::converged (1 / 0)
  int iterations = -1;
  double sigma_estimated_mm = std::numeric_limits<double>::quiet_NaN();  ///< FitReport::uncertainty_estimated_mm
  int set_aside = -1;           ///< stretches the report lists as set aside
  int not_reached = -1;         ///< ... and as not reached
  /// Drawn points that count less than 1/2 or lie further than max(2 mm,
  /// 4 sigma) from the surface, yet are in no set-aside or not-reached
  /// stretch of the report: checked here, independently of the fit's own
  /// summary. Must be 0.
  int silent_points = -1;
};
/// Fits `contours` by `method`; vspring assumes `uncertainty_mm`, laplacian
/// kLaplacianUncertaintyMm, rbf none (n/a unless every contour is closed).
/// Errors of the fit become status "failed" with the message as note.
Fitted run_method(const std::string& method, const std::vector<Contour>& contours, double uncertainty_mm,
                  const RbfSurface& rbf_surface);

/// The convergence study: for every truth x scheme x count x seed 1..seeds x
/// noise condition one set of contours, fitted by every fit of fits_of().
/// With a noise range each (seed, count, scheme) draws its sigma from its own
/// stream (the same for every kind); sigma 0 is cut once for every kind.
/// Rows in the order truth, scheme, count, seed, noise kind and level as
/// given, then the fits. A case whose contours cannot be cut is a "failed"
/// row. Throws std::invalid_argument for no truths, empty axes or seeds < 1.
std::vector<Row> run_convergence(const std::vector<Truth>& truths, const StudyOptions& options);

/// The repeatability study: per truth x scheme x count, options.users
/// simulated users (seed u, sigma evenly spread over axes.noise.lo..hi,
/// the first noise kind and uncertainty) reconstruct the truth by every
/// method; every ordered pair of two users' surfaces is compared (directed
/// distances, Dice when both are closed). Rows in the order truth, scheme,
/// count, method, from user, to user. Throws std::invalid_argument for no
/// truths, empty axes or users < 2.
std::vector<PairRow> run_repeatability(const std::vector<Truth>& truths, const StudyOptions& options);

/// Paragraphs for study.md / repeatability.md (RunInfo::notes): the noise
/// model and the uncertainties the fits assumed.
std::vector<std::string> notes(const StudyOptions& options);

/// One line per truth for RunInfo::truth_lines (name, path, triangles,
/// volume; a label map's smoothing sigma `label_sigma_mm`).
std::vector<std::string> truth_lines(const std::vector<Truth>& truths, double label_sigma_mm);

/// The title of study.png: the truth (or "N truths"), the noise and, for a
/// plot against the noise with one count, the count.
std::string plot_title(const std::vector<Row>& rows, const std::vector<Truth>& truths, const Axes& axes);

}  // namespace trusmesh::study
