// io/fit_report.h — the JSON report of a fit, as `trusmesh fit --report`
// writes it (and the Python module returns it): one function, so that every
// front end reports the same fields. docs/formats.md, "Fit report".
#pragma once

#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "vspring/deform.h"

#include <nlohmann/json.hpp>
#include <string>

namespace trusmesh::io {

/// The report's fields (quads ... prior, options) for `result`, fitted from
/// `session`'s contours with `options`; `prior_name` names the prior model.
/// Ids are the session's contour ids; points are world LPS mm; point ranges
/// are 0-based indices into the contour's "points". The caller adds where
/// the session and output are.
nlohmann::ordered_json fit_report_json(const Session& session, const vspring::FitOptions& options,
                                       const vspring::FitResult& result, const MeshCheck& check,
                                       const std::string& prior_name);

/// A mesh's check, as `trusmesh check --json` prints it (without "mesh"):
/// vertices, triangles, edges, boundary/nonmanifold/misoriented edges,
/// manifold, consistently_oriented, outward, euler, watertight,
/// self_intersections, volume_ml, area_mm2, valid.
nlohmann::ordered_json mesh_check_json(const MeshCheck& check);

/// "conflicts": [{"contours": [id_a, id_b], "gap_mm", "at": [x, y, z],
/// "downweighted": id, "points": [first, last]}], largest gap first.
nlohmann::ordered_json conflicts_json(const std::vector<vspring::Conflict>& conflicts);

}  // namespace trusmesh::io
