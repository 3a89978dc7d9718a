// The fit report (io/fit_report.h).
#include "io/fit_report.h"

#include "io/session_json.h"

#include <cmath>

namespace trusmesh::io {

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

nlohmann::ordered_json mesh_check_json(const MeshCheck& c) {
  const vspring::MeshStats& s = c.stats;
  nlohmann::ordered_json j;
  j["vertices"] = s.vertices;
  j["triangles"] = s.faces;
  j["edges"] = s.edges;
  j["boundary_edges"] = s.boundary_edges;
  j["nonmanifold_edges"] = s.nonmanifold_edges;
  j["misoriented_edges"] = s.misoriented_edges;
  j["manifold"] = s.closed_manifold;
  j["consistently_oriented"] = s.consistently_oriented;
  j["outward"] = s.outward;
  j["euler"] = s.euler;
  j["watertight"] = s.watertight();
  j["self_intersections"] = c.self_intersections;
  j["volume_ml"] = s.volume_ml();
  j["area_mm2"] = s.area_mm2;
  j["valid"] = c.ok();
  return j;
}

namespace {
/// A number, or null where it is not one (JSON has no NaN).
nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); }
}  // namespace

nlohmann::ordered_json fit_report_json(const Session& s, const vspring::FitOptions& options, const vspring::FitResult& r,
                                       const MeshCheck& check, const std::string& prior_name) {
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
  long points = 0;
  for (const Contour& c : s.contours) points += static_cast<long>(c.points.size());
  j["contour_points"] = points;                      // as drawn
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
  // The smoothing from the contours: the sigma their crossings give, and
  // where the sigma of contours without their own came from.
  j["uncertainty_estimated_mm"] = number_or_null(r.report.uncertainty_estimated_mm);
  j["uncertainty_crossings"] = r.report.uncertainty_crossings;
  j["uncertainty_source"] = r.report.uncertainty_source;
  j["contour_weights"] = r.report.contour_weights;
  j["conflicts"] = conflicts_json(r.report.conflicts);
  nlohmann::ordered_json aside = nlohmann::ordered_json::array();
  for (const vspring::SetAside& a : r.report.set_aside) {
    nlohmann::ordered_json e;
    e["contour"] = a.contour;
    e["points"] = {a.first_point, a.last_point};
    e["max_gap_mm"] = a.max_gap_mm;
    e["distance_mm"] = a.distance_mm;
    e["against"] = a.against;
    aside.push_back(e);
  }
  j["set_aside"] = aside;
  nlohmann::ordered_json unreached = nlohmann::ordered_json::array();
  for (const vspring::NotReached& u : r.report.not_reached) {
    nlohmann::ordered_json e;
    e["contour"] = u.contour;
    e["points"] = {u.first_point, u.last_point};
    e["distance_mm"] = u.distance_mm;
    e["cause"] = u.cause;
    if (u.suggested_levels >= 0) e["suggested_levels"] = u.suggested_levels;
    unreached.push_back(e);
  }
  j["not_reached"] = unreached;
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
  j["options"] = nlohmann::ordered_json::parse(serialize_fit_options(shown));
  // Not part of a session's "fit" (the session's default is top level);
  // null: estimated from the contours.
  j["options"]["uncertainty_mm"] = number_or_null(options.uncertainty_mm);
  return j;
}

}  // namespace trusmesh::io
