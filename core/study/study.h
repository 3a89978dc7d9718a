// core/study/study.h — the rows of a validation study (`trusmesh study`) and the
// files made from them: CSV, a Markdown summary (mean ± sd over seeds), the
// data and gnuplot script of the convergence plot, and the repeatability
// tables in the spirit of the seed paper's Table 1. Pure formatting: planning
// and running the cases is core/study/study_runner.h.
#pragma once

#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/geometry/surface_distance.h"
#include "vspring/mesh.h"

#include <limits>
#include <string>
#include <vector>

namespace trusmesh::study {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// v as printf %g prints it ("0.5", "1e-05"): how the study's files and
/// command lines write sigmas.
std::string gnum(double v);

/// Exactly options.count contours cut from `truth` (core/synthetic/shapes.h
/// sample_contours): schemes 1 and 2 give one contour per plane; for scheme 3
/// options.count planes are drawn (1-2 arcs each) and the first options.count
/// contours kept, so they lie on about 2/3 options.count planes. Same errors
/// as sample_contours.
std::vector<Contour> sample_n_contours(const vspring::TriMesh& truth, const SampleOptions& options);

/// Number of distinct planes among the contours' planes (contours without a
/// plane count one each).
int distinct_planes(const std::vector<Contour>& contours);

/// One case: a truth cut by one scheme into `count` contours (seed), fitted
/// by one method and scored against the truth.
struct Row {
  std::string truth;       ///< the truth's name (file stem)
  int scheme = 0;          ///< 1, 2, 3 (core/synthetic/shapes.h Scheme)
  int count = 0;           ///< contours asked for
  unsigned seed = 0;
  std::string method;      ///< "vspring", "laplacian", "rbf"
  double noise_mm = 0;     ///< noise sigma of this case (mm; SampleOptions::noise_mm)
  std::string noise_kind = "white";  ///< "white" or "hand" (SampleOptions::noise_kind)
  /// The noise level of the study this case belongs to, as the tables group
  /// it: the sigma as given ("0.5"), or "LO..HI" when noise_mm was drawn per
  /// case from that range. Empty: noise_mm (printed with %g).
  std::string noise_level;
  /// vspring: the contour uncertainty sigma the fit assumed
  /// (vspring::FitOptions::uncertainty_mm, 0 = exact); NaN for the methods
  /// that do not take one (laplacian, rbf).
  double uncertainty_mm = kNaN;
  std::string status;      ///< "ok", "n/a" (method does not apply), "failed"
  std::string note;        ///< why n/a or failed
  int contours = 0;        ///< contours fitted
  int planes = 0;          ///< distinct planes they lie on
  long points = 0;         ///< contour points
  double mean = kNaN, p25 = kNaN, p50 = kNaN, p75 = kNaN, p95 = kNaN, hausdorff = kNaN;  ///< symmetric, mm
  double truth_to_mesh_mean = kNaN, truth_to_mesh_max = kNaN;  ///< directed, mm
  double mesh_to_truth_mean = kNaN, mesh_to_truth_max = kNaN;
  double dice = kNaN;      ///< NaN unless computed
  double volume_truth_ml = kNaN, volume_mesh_ml = kNaN, volume_diff_pct = kNaN;
  int watertight = -1;     ///< 1 / 0, -1 unknown
  long self_intersections = -1;
  double fit_ms = kNaN;    ///< the method's wall time
  // vspring only (-1 / NaN otherwise; core/study/study_runner.h Fitted):
  int converged = -1;      ///< the fit converged (1 / 0)
  int iterations = -1;
  double sigma_estimated_mm = kNaN;  ///< sigma estimated from the contours' crossings
  int set_aside = -1, not_reached = -1;  ///< stretches the report names
  int silent_points = -1;  ///< drawn points set aside or far off the surface that the report does not name (must be 0)
};

/// Mean, sample standard deviation and count of the finite values.
struct MeanSd {
  double mean = kNaN, sd = kNaN;
  int n = 0;
};
MeanSd mean_sd(const std::vector<double>& values);

/// Header line + one line per row (RFC 4180 quoting where needed; NaN -> empty).
/// Columns in order: truth, scheme, count, seed, method, noise_mm,
/// noise_kind, uncertainty_mm, status, then the counts, scores and note.
std::string rows_csv(const std::vector<Row>& rows);

/// What the Markdown header says about the run.
struct RunInfo {
  std::string command;     ///< the command line, shell-quoted
  std::vector<std::string> truth_lines;  ///< one line per truth (name, source, size, volume)
  double wall_s = 0;
  int threads = 1;
  std::string version;
  std::vector<std::string> notes;  ///< further paragraphs for the header (e.g. the noise model, the fits' uncertainty)
};

/// study.md: header, then
/// - with more than one noise condition (noise kind × level): the noise
///   tables (rows: [scheme ×] [count ×] noise kind × sigma; columns: the
///   methods, vspring once per uncertainty (see plot_data); cells: mean ± sd over all truths and seeds) of
///   the mean and Hausdorff distances and Dice (when present), and, for more
///   than one count, the convergence table of the mean distance per noise
///   condition;
/// - otherwise the convergence pivot tables (rows: contours; columns:
///   scheme × method; cells as above) of the mean, p95 and Hausdorff
///   distances (and Dice and volume difference when present);
/// then the long table by scheme × count × [noise condition ×] method (mean
/// ± sd of every score, ok / n/a / failed counts, watertight count, fit time)
/// and, for more than one truth, the same long table per truth (sd over
/// seeds).
std::string study_markdown(const std::vector<Row>& rows, const RunInfo& info);

/// Whether the plot is against the noise sigma: the rows hold more than one
/// noise level (Row::noise_level). Otherwise it is against the number of
/// contours.
bool plot_against_noise(const std::vector<Row>& rows);
/// Data of the plot: one gnuplot data block per series (those with at least
/// one scored case) in the order of series_titles(), columns: x, mean, sd of
/// the symmetric mean distance, mean, sd of the Hausdorff distance. Against
/// the number of contours (x = count) a series is a scheme × method × noise
/// condition; against the noise (x = sigma) a scheme × count × method ×
/// noise kind. Methods are named as in the tables: "vspring σ=0.5" and
/// "vspring exact" (uncertainty 0) when vspring ran at more than one
/// uncertainty, else "vspring"; other methods by name.
std::string plot_data(const std::vector<Row>& rows);
std::vector<std::string> series_titles(const std::vector<Row>& rows);
/// A gnuplot script that draws `data_path` into `png_path` (pngcairo, log
/// y): against the number of contours, two panels (mean and Hausdorff
/// distance); against the noise sigma (plot_against_noise), the same two
/// panels for every scheme × count, one line per method × noise kind and one
/// legend below. Series without a scored case are left out.
std::string plot_script(const std::vector<Row>& rows, const std::string& data_path, const std::string& png_path,
                        const std::string& title);

/// Repeatability: one ordered pair of simulated users' reconstructions of the
/// same truth (same scheme, count and method).
struct PairRow {
  std::string truth;
  int scheme = 0, count = 0;
  std::string method;
  int from_user = 0, to_user = 0;   ///< 1-based
  double from_noise_mm = 0, to_noise_mm = 0;
  unsigned from_seed = 0, to_seed = 0;
  std::string status;               ///< "ok", "n/a", "failed"
  std::string note;
  DistanceStats directed;           ///< samples on from_user's surface, distance to to_user's (max = directed Hausdorff)
  double dice = kNaN;               ///< of the pair (symmetric)
  double from_error_mm = kNaN;      ///< from_user's symmetric mean distance to the truth
};
std::string pairs_csv(const std::vector<PairRow>& rows);
/// repeatability.md: per (scheme, count, method) a table like the seed's
/// Table 1 (rows: Hausdorff, Dice, mean, p25, p50, p75, p95; columns: the
/// truths; cells: mean ± sd over the ordered pairs), then the users.
std::string repeatability_markdown(const std::vector<PairRow>& rows, const RunInfo& info);

}  // namespace trusmesh::study
