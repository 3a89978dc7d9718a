// core/geometry/mesh_check.h — the full validity check of an output surface: the
// topology and measures of vspring::mesh_stats plus self-intersections,
// decided with CGAL's exact predicates.
#pragma once

#include "vspring/mesh.h"
#include "vspring/validate.h"

namespace trusmesh {

struct MeshCheck {
  vspring::MeshStats stats;
  long self_intersections = 0;  ///< pairs of triangles that intersect other than at shared vertices/edges
  bool ok() const { return stats.watertight() && self_intersections == 0; }
};

/// Number of intersecting triangle pairs (CGAL::Polygon_mesh_processing::
/// self_intersections; exact predicates). Degenerate (zero-area) triangles
/// count as intersecting.
long count_self_intersections(const vspring::TriMesh& mesh);

/// mesh_stats + count_self_intersections.
MeshCheck check_mesh(const vspring::TriMesh& mesh);
MeshCheck check_mesh(const vspring::QuadMesh& mesh);  ///< on its shorter-diagonal triangulation

}  // namespace trusmesh
