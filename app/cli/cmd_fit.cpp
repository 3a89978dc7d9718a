// `trusmesh fit SESSION.json -o OUT.{stl,obj,ply,vtp}`: fits the V-Spring
// surface to a session's contours and writes it (world LPS mm, stated as
// "SPACE=LPS" for 3D Slicer). The input may also be 3D Slicer markups
// (.mrk.json: one contour per curve). Options come from the session's "fit"
// object, overridden by --resolution / --levels.
// Contour uncertainty sigma (mm): a contour's own "uncertainty_mm" wins, then
// the session's top-level default, then vspring's hand-drawn default
// (vspring::kHandDrawnUncertaintyMm). --uncertainty MM replaces the session's
// default (per-contour values still win); --uncertainty 0 fits the contours
// exactly (synthetic input).
// Prints one summary line, ending ", no conflicts" or ", 2 conflicts
// (largest 12.3 mm, contours 1 and 4)" (session contour ids); warnings go to
// stderr as "warning: ...".
// --report writes (atomically) a JSON object: quads, triangles (2 per quad),
// vertices, iterations, iterations_per_level, converged, fit_ms,
// residual_rms_mm, residual_max_mm, volume_ml, area_mm2, watertight, euler,
// self_intersections, contours, contour_points (as drawn), resampled_points
// (as fitted), contour_ids, contour_uncertainty_mm (the sigma each contour
// was fitted with), contour_weights (each contour's mean robust weight, in
// (0, 1]; these three in session order), conflicts ([{"contours": [id_a,
// id_b], "gap_mm", "at": [x, y, z] world LPS mm, "downweighted": id,
// "points": [first, last] input points of the down-weighted stretch}],
// largest gap first), warnings, options (the FitOptions used, with
// uncertainty_mm: the default sigma of contours without their own), session,
// output, trusmesh_version. Nothing is written unless the fit succeeded.
#include "app/cli/commands.h"

#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "io/atomic_file.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_image.h"
#include "io/session_json.h"
#include "io/shape_model_io.h"
#include "vspring/deform.h"
#include "vspring/errors.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace trusmesh::cli {
namespace {

struct FitArgs {
  std::string session;
  std::string output;
  std::string report;
  int resolution = 0;  // used only if given
  int levels = 0;      // used only if given
  double uncertainty_mm = 0;  // used only if given
  CLI::Option* resolution_opt = nullptr;
  CLI::Option* levels_opt = nullptr;
  CLI::Option* uncertainty_opt = nullptr;
  std::string prior;  // none | shipped | a model file; empty: the session's setting
  double prior_weight = 1.0;
  CLI::Option* prior_weight_opt = nullptr;
};

/// The shape prior that --prior names, and how the report names it.
std::pair<std::shared_ptr<const vspring::ShapeModel>, std::string> load_prior(const std::string& arg) {
  if (arg == "none") return {nullptr, "none"};
  if (arg == "shipped") {
    const auto p = io::shipped_prior();
    if (!p) return {nullptr, "none (this build has no shipped model)"};
    return {p, io::shipped_shape_model_label()};
  }
  auto f = std::make_shared<const io::ShapeModelFile>(io::read_shape_model(arg));
  return {std::shared_ptr<const vspring::ShapeModel>(f, &f->model), arg};
}

long count_points(const Session& s) {
  long n = 0;
  for (const Contour& c : s.contours) n += static_cast<long>(c.points.size());
  return n;
}

/// ", no conflicts" or ", 2 conflicts (largest 12.3 mm, contours 1 and 4)",
/// with the contours' session ids.
std::string conflicts_text(const std::vector<vspring::Conflict>& conflicts) {
  if (conflicts.empty()) return ", no conflicts";
  const auto largest = std::max_element(conflicts.begin(), conflicts.end(),
                                        [](const vspring::Conflict& x, const vspring::Conflict& y) { return x.gap_mm < y.gap_mm; });
  char text[160];
  std::snprintf(text, sizeof text, ", %zu conflict%s (largest %.1f mm, contours %d and %d)", conflicts.size(),
                conflicts.size() == 1 ? "" : "s", largest->gap_mm, largest->contour_a, largest->contour_b);
  return text;
}

/// One line: "fit: 17 contours (2345 points) -> 1536 quads, ... 0 self-intersections, no conflicts".
std::string summary(const Session& s, const vspring::FitResult& r, const MeshCheck& check) {
  char line[512];
  std::snprintf(line, sizeof line,
                "fit: %zu contours (%ld points) -> %ld quads, %ld vertices, %d iterations%s, %.1f ms, "
                "residual %.2f mm rms, %.1f mL, %s, %ld self-intersections",
                s.contours.size(), count_points(s), static_cast<long>(r.mesh.F.rows()),
                static_cast<long>(r.mesh.V.rows()), r.report.iterations, r.report.converged ? "" : " (not converged)",
                r.report.fit_ms, r.report.residual_rms_mm, check.stats.volume_ml(),
                check.stats.watertight() ? "watertight" : "NOT watertight", check.self_intersections);
  return line + conflicts_text(r.report.conflicts);
}

/// The fit report's "conflicts": ids are the session's contour ids, `at` is
/// world LPS mm, `points` the first and last input point (0-based, into the
/// down-weighted contour's "points") of the stretch that counts less.
nlohmann::ordered_json conflicts_json(const std::vector<vspring::Conflict>& conflicts) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const vspring::Conflict& c : conflicts) {
    nlohmann::ordered_json j;
    j["contours"] = {c.contour_a, c.contour_b};
    j["gap_mm"] = c.gap_mm;
    j["at"] = {c.at.x(), c.at.y(), c.at.z()};
    j["downweighted"] = c.downweighted;
    j["points"] = {c.first_point, c.last_point};
    out.push_back(j);
  }
  return out;
}

nlohmann::ordered_json report_json(const FitArgs& a, const Session& s, const vspring::FitOptions& options,
                                   const vspring::FitResult& r, const MeshCheck& check, const std::string& prior_name) {
  nlohmann::ordered_json j;
  j["quads"] = r.mesh.F.rows();
  j["triangles"] = 2 * r.mesh.F.rows();  // the shorter-diagonal triangulation (STL, checks)
  j["vertices"] = r.mesh.V.rows();
  j["iterations"] = r.report.iterations;
  j["iterations_per_level"] = r.report.iterations_per_level;
  j["converged"] = r.report.converged;
  j["fit_ms"] = r.report.fit_ms;
  j["residual_rms_mm"] = r.report.residual_rms_mm;
  j["residual_max_mm"] = r.report.residual_max_mm;
  j["volume_ml"] = check.stats.volume_ml();
  j["area_mm2"] = check.stats.area_mm2;
  j["watertight"] = check.stats.watertight();
  j["euler"] = check.stats.euler;
  j["self_intersections"] = check.self_intersections;
  j["contours"] = s.contours.size();
  j["contour_points"] = count_points(s);             // as drawn
  j["resampled_points"] = r.report.contour_points;   // as fitted
  // Per contour, in session order: its id, the sigma it was fitted with, its
  // mean robust weight.
  const size_t n = s.contours.size();
  std::vector<int> ids(n);
  std::vector<double> sigma(n);
  for (size_t i = 0; i < n; ++i) {
    ids[i] = s.contours[i].id;
    sigma[i] = r.report.contour_uncertainty_mm.size() == n ? r.report.contour_uncertainty_mm[i]
                                                           : effective_uncertainty(s, i, options.uncertainty_mm);
  }
  j["contour_ids"] = ids;
  j["contour_uncertainty_mm"] = sigma;
  j["contour_weights"] = r.report.contour_weights;
  j["conflicts"] = conflicts_json(r.report.conflicts);
  j["warnings"] = r.report.warnings;
  nlohmann::ordered_json prior;
  prior["model"] = prior_name;
  prior["weight"] = options.prior_weight;
  prior["used"] = r.report.prior_used;
  prior["scale"] = r.report.prior_scale;
  prior["mode_sd"] = r.report.prior_mode_sd;  // fitted coefficients, in standard deviations of each mode
  j["prior"] = prior;
  vspring::FitOptions shown = options;
  shown.prior = nullptr;  // named in "prior" above (a model file is not a session setting)
  j["options"] = nlohmann::ordered_json::parse(io::serialize_fit_options(shown));
  j["options"]["uncertainty_mm"] = options.uncertainty_mm;  // not part of a session's "fit" (the session's default is top level)
  j["session"] = a.session;
  j["output"] = a.output;
  j["trusmesh_version"] = version();
  return j;
}

int run_fit(const FitArgs& a) {
  io::mesh_format_for(a.output);  // an unsupported extension fails before the fit
  io::check_writable(a.output);   // so does an output (or report) in a missing folder:
  if (!a.report.empty()) io::check_writable(a.report);  // nothing is replaced unless both can be written
  // A session, or Slicer markups; a moved or changed image is only a
  // warning (the fit needs the contours, not the image).
  const io::LoadedSession loaded = io::load_session(a.session);
  Session session = loaded.session;
  vspring::FitOptions options = session.fit;
  if (a.resolution_opt->count()) options.resolution = a.resolution;
  if (a.levels_opt->count()) options.levels = a.levels;
  // The default sigma of contours without their own: --uncertainty, else the
  // session's, else vspring's hand-drawn default (already in `options`).
  if (a.uncertainty_opt->count()) session.uncertainty_mm = a.uncertainty_mm;
  if (session.uncertainty_mm) options.uncertainty_mm = *session.uncertainty_mm;

  std::string prior_name;
  if (a.prior.empty()) {
    prior_name = options.prior ? io::shipped_shape_model_label() + ", from the session" : "none";
  } else {
    auto [prior, name] = load_prior(a.prior);
    options.prior = prior;
    prior_name = name;
  }
  if (a.prior_weight_opt->count()) options.prior_weight = a.prior_weight;

  vspring::FitResult result;
  try {
    result = vspring::fit_contours(to_fit_input(session), options);
  } catch (const vspring::InputError& e) {
    throw io::FileError(a.session, e.what());
  }
  const MeshCheck check = check_mesh(result.mesh);
  // Written only now, after a successful fit, and atomically.
  io::write_mesh(a.output, result.mesh, io::header_with_space("trusmesh " + version() + ", world LPS mm", io::Space::LPS));
  if (!a.report.empty())
    io::write_text_atomically(a.report, report_json(a, session, options, result, check, prior_name).dump(2) + "\n");

  if (!loaded.image.message.empty()) std::cerr << "warning: " << a.session << ": " << loaded.image.message << "\n";
  for (const std::string& w : result.report.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << summary(session, result, check) << std::endl;
  return check.ok() ? kExitOk : kExitFailed;
}

}  // namespace

Command add_fit_command(CLI::App& parent) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* sub = parent.add_subcommand("fit", "Fit a watertight surface to a session's contours");
  sub->add_option("session", args->session, "Session file (trusmesh.session JSON) or 3D Slicer markups curves (.mrk.json)")->required();
  sub->add_option("-o,--output", args->output, "Output mesh: .stl, .obj, .ply or .vtp (world LPS mm)")->required();
  args->resolution_opt = sub->add_option("--resolution", args->resolution, "Template quads per cube-face edge (overrides the session)")
                             ->check(CLI::Range(1, 64));
  args->levels_opt = sub->add_option("--levels", args->levels, "Catmull-Clark levels (overrides the session)")
                         ->check(CLI::Range(0, 3));
  args->uncertainty_opt =
      sub->add_option("--uncertainty", args->uncertainty_mm,
                      "Default contour uncertainty sigma, mm (overrides the session's; a contour's own value still wins; "
                      "0 = exact interpolation; without it and without a session default: " +
                          nlohmann::json(vspring::kHandDrawnUncertaintyMm).dump() + " mm, for hand-drawn contours)")
          ->type_name("MM")
          ->check(CLI::Validator(
              [](std::string& text) -> std::string {
                try {
                  size_t used = 0;
                  const double mm = std::stod(text, &used);
                  if (used == text.size() && std::isfinite(mm) && mm >= 0) return "";
                } catch (const std::exception&) {
                }
                return "must be a number of mm >= 0, got '" + text + "'";
              },
              "", "uncertainty"));
  sub->add_option("--prior", args->prior,
                  "Anatomical prior: 'shipped' (the statistical shape model of 16 real glands built in), 'none', or a model "
                  "file (trusmesh prior build); default: the session's \"fit\".\"prior\" (absent: none)")
      ->type_name("MODEL");
  args->prior_weight_opt =
      sub->add_option("--prior-weight", args->prior_weight,
                      "Strength of the prior where no contour is near (default: the session's, else 1; 0 = mean shape as start only)")
          ->check(CLI::Range(0.0, 100.0));
  sub->add_option("--report", args->report, "Also write a JSON report of the fit to this file");
  sub->footer("Exit status: 0 done, 1 the surface failed its check, 2 bad input.");
  return {sub, [args] { return run_fit(*args); }};
}

}  // namespace trusmesh::cli
