// vspring/validate.h — topology and measures of a closed mesh. Self-
// intersection tests need exact predicates and live in core/ (CGAL).
#pragma once

#include "vspring/mesh.h"

namespace vspring {

struct MeshStats {
  int vertices = 0;               ///< referenced vertices
  int faces = 0;
  int edges = 0;                  ///< undirected edges
  int boundary_edges = 0;         ///< edges in one face
  int nonmanifold_edges = 0;      ///< edges in three or more faces
  int misoriented_edges = 0;      ///< edges whose two faces traverse it in the same direction
  int euler = 0;                  ///< V - E + F
  bool closed_manifold = false;   ///< every edge in exactly two faces
  bool consistently_oriented = false;
  double signed_volume_mm3 = 0;   ///< divergence theorem; > 0 for outward faces
  double area_mm2 = 0;
  bool outward = false;           ///< signed volume > 0
  /// closed 2-manifold, consistently and outwardly oriented, Euler 2
  bool watertight() const {
    return closed_manifold && consistently_oriented && outward && euler == 2;
  }
  double volume_ml() const { return signed_volume_mm3 / 1000.0; }
};

/// Topology and measures of a triangle mesh. Vertices are taken as given
/// (coincident but distinct vertices are distinct); merge them first when
/// reading formats such as STL that do not share vertices.
MeshStats mesh_stats(const TriMesh& mesh);
/// The same for a quad mesh (area and volume from its shorter-diagonal
/// triangulation).
MeshStats mesh_stats(const QuadMesh& mesh);

}  // namespace vspring
