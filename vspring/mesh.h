// vspring/mesh.h — plain mesh containers and the small queries every other
// part of the fitting library shares. All coordinates are world mm unless a
// function says otherwise; vspring itself never changes frames.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vspring {

/// #V by 3 vertex positions (world, mm), one row per vertex.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 4 vertex indices of quads, counter-clockwise seen from outside.
using Quads = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// #F by 3 vertex indices of triangles, counter-clockwise seen from outside.
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// A closed quad mesh (the V-Spring template and its deformations).
struct QuadMesh {
  Points V;  ///< #V by 3, world mm
  Quads F;   ///< #F by 4, outward (counter-clockwise) orientation
};

/// A triangle mesh (export, validation, distance queries).
struct TriMesh {
  Points V;     ///< #V by 3, world mm
  Triangles F;  ///< #F by 3, outward orientation
};

/// Vertex one-rings in compressed form: the neighbours of vertex i are
/// neighbors[offsets[i] .. offsets[i+1]). Edge neighbours only (for a quad
/// mesh: the vertices sharing an edge with i, not the diagonal ones).
struct Adjacency {
  std::vector<int> offsets;    ///< #V + 1
  std::vector<int> neighbors;  ///< 2 * #E
};

/// Edge one-rings of a polygon mesh with faces given row-wise. Throws
/// std::invalid_argument if an index is outside [0, num_vertices).
Adjacency vertex_neighbors(const Quads& F, int num_vertices);
Adjacency vertex_neighbors(const Triangles& F, int num_vertices);

/// Area-weighted unit vertex normals of a quad mesh (#V by 3). A quad's normal
/// is the cross product of its diagonals (exact for a planar quad, the
/// average normal of a skew one). A vertex with zero total area gets (0,0,1).
Points vertex_normals(const QuadMesh& mesh);

/// Splits every quad into two triangles along its shorter diagonal (the
/// better-shaped pair for a convex quad). Vertices are shared, not copied.
TriMesh triangulate(const QuadMesh& mesh);

}  // namespace vspring
