// `trusmesh fit SESSION.json -o OUT.{stl,obj,ply,vtp}`: fits the V-Spring
// surface to a session's contours and writes it (world LPS mm, stated as
// "SPACE=LPS" for 3D Slicer). The input may also be 3D Slicer markups
// (.mrk.json: one contour per curve). Options come from the session's "fit"
// object, overridden by --resolution / --levels.
// Contour uncertainty sigma (mm): a contour's own "uncertainty_mm" wins, then
// the session's top-level default, else it is estimated from where the
// contours cross (vspring::FitReport::uncertainty_estimated_mm; the
// hand-drawn default vspring::kHandDrawnUncertaintyMm where they cross too
// rarely). --uncertainty MM replaces the session's default (per-contour
// values still win); --uncertainty 0 fits the contours exactly.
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
// largest gap first), set_aside ([{"contour", "points", "max_gap_mm",
// "distance_mm", "against": [ids]}], one per stretch that counts less),
// not_reached ([{"contour", "points", "distance_mm", "cause",
// "suggested_levels"}]), uncertainty_estimated_mm (null if too few
// crossings), uncertainty_crossings, uncertainty_source ("estimated",
// "default", "option", "stated"), warnings, options (the FitOptions used,
// with uncertainty_mm: the default sigma of contours without their own, null
// = estimated), session, output, trusmesh_version (io/fit_report.h). Nothing
// is written unless the fit succeeded.
#include "app/cli/commands.h"

#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "io/atomic_file.h"
#include "io/fit_report.h"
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
  // The conflicts stay last (", no conflicts" ends a clean fit's line).
  std::string out = line;
  char more[160];
  if (r.report.uncertainty_source == "estimated") {
    std::snprintf(more, sizeof more, ", sigma %.2f mm estimated from %d crossings", r.report.uncertainty_estimated_mm,
                  r.report.uncertainty_crossings);
    out += more;
  } else if (r.report.uncertainty_source == "default") {
    out += ", sigma: hand-drawn default (too few crossings to estimate it)";
  }
  if (!r.report.not_reached.empty()) out += ", " + std::to_string(r.report.not_reached.size()) + " stretch(es) not reached";
  if (!r.report.set_aside.empty()) out += ", " + std::to_string(r.report.set_aside.size()) + " stretch(es) set aside";
  return out + conflicts_text(r.report.conflicts);
}

nlohmann::ordered_json report_json(const FitArgs& a, const Session& s, const vspring::FitOptions& options,
                                   const vspring::FitResult& r, const MeshCheck& check, const std::string& prior_name) {
  nlohmann::ordered_json j = io::fit_report_json(s, options, r, check, prior_name);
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
                      "0 = exact interpolation; without it and without a session default: estimated from where the contours cross, or " +
                          nlohmann::json(vspring::kHandDrawnUncertaintyMm).dump() + " mm where they cross too rarely)")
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
