// `trusmesh fit SESSION.json -o OUT.{stl,obj,ply,vtp}`: fits the V-Spring
// surface to a session's contours and writes it (world LPS mm, stated as
// "SPACE=LPS" for 3D Slicer). The input may also be 3D Slicer markups
// (.mrk.json: one contour per curve). Options come from the session's "fit"
// object, overridden by --resolution / --levels.
// Prints one summary line; warnings go to stderr as "warning: ...".
// --report writes (atomically) a JSON object: quads, triangles (2 per quad),
// vertices, iterations, iterations_per_level, converged, fit_ms,
// residual_rms_mm, residual_max_mm, volume_ml, area_mm2, watertight, euler,
// self_intersections, contours, contour_points (as drawn), resampled_points
// (as fitted), warnings, options (the FitOptions used), session, output,
// trusmesh_version. Nothing is written unless the fit succeeded.
#include "app/cli/commands.h"

#include "core/mesh_check.h"
#include "core/session.h"
#include "io/atomic_file.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_image.h"
#include "io/session_json.h"
#include "vspring/deform.h"
#include "vspring/errors.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace trusmesh::cli {
namespace {

struct FitArgs {
  std::string session;
  std::string output;
  std::string report;
  int resolution = 0;  // used only if given
  int levels = 0;      // used only if given
  CLI::Option* resolution_opt = nullptr;
  CLI::Option* levels_opt = nullptr;
};

long count_points(const Session& s) {
  long n = 0;
  for (const Contour& c : s.contours) n += static_cast<long>(c.points.size());
  return n;
}

/// One line: "fit: 17 contours (2345 points) -> 1536 quads, ... 0 self-intersections".
std::string summary(const Session& s, const vspring::FitResult& r, const MeshCheck& check) {
  char line[512];
  std::snprintf(line, sizeof line,
                "fit: %zu contours (%ld points) -> %ld quads, %ld vertices, %d iterations%s, %.1f ms, "
                "residual %.2f mm rms, %.1f mL, %s, %ld self-intersections",
                s.contours.size(), count_points(s), static_cast<long>(r.mesh.F.rows()),
                static_cast<long>(r.mesh.V.rows()), r.report.iterations, r.report.converged ? "" : " (not converged)",
                r.report.fit_ms, r.report.residual_rms_mm, check.stats.volume_ml(),
                check.stats.watertight() ? "watertight" : "NOT watertight", check.self_intersections);
  return line;
}

nlohmann::ordered_json report_json(const FitArgs& a, const Session& s, const vspring::FitOptions& options,
                                   const vspring::FitResult& r, const MeshCheck& check) {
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
  j["warnings"] = r.report.warnings;
  j["options"] = nlohmann::ordered_json::parse(io::serialize_fit_options(options));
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
  const Session& session = loaded.session;
  vspring::FitOptions options = session.fit;
  if (a.resolution_opt->count()) options.resolution = a.resolution;
  if (a.levels_opt->count()) options.levels = a.levels;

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
    io::write_text_atomically(a.report, report_json(a, session, options, result, check).dump(2) + "\n");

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
  sub->add_option("--report", args->report, "Also write a JSON report of the fit to this file");
  sub->footer("Exit status: 0 done, 1 the surface failed its check, 2 bad input.");
  return {sub, [args] { return run_fit(*args); }};
}

}  // namespace trusmesh::cli
