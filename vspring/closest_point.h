// vspring/closest_point.h — internal to vspring: closest points of contour
// samples on a quad mesh's shorter-diagonal triangulation, by local search.
// Everything here is in the caller's frame (the fit's canonical frame).
#pragma once

#include "vspring/mesh.h"

#include <Eigen/Core>
#include <vector>

namespace vspring::detail {

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
/// Detection 5.1.5); returns barycentric weights of a, b, c.
Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c);

/// A mesh prepared for closest-point queries: its shorter-diagonal
/// triangulation and vertex -> incident triangle lists.
struct Topology {
  Adjacency adj;                    // quad-edge one-rings
  Triangles T;                      // current triangulation
  std::vector<int> vt_offsets, vt;  // vertex -> triangles
  std::vector<signed char> diag;    // per quad: 0 = split along 0-2, 1 = along 1-3
};

/// Fills topo's vertex -> incident triangle lists from topo.T.
void index_vertex_triangles(Topology& topo, int nv);

/// Triangulates along the shorter diagonal, with hysteresis: a quad keeps
/// its diagonal until the other one is 5 % shorter, so that near-square quads
/// do not flip back and forth between re-assignments.
void retriangulate(const QuadMesh& m, Topology& topo);

/// Where each contour point sits on the surface: triangle and barycentric
/// weights of its nearest surface point, and the nearest vertex (the start
/// of the next local search).
struct Assignment {
  std::vector<int> tri;
  std::vector<Eigen::Vector3d> bary;
  std::vector<int> hint;
};

/// hint[q] = the vertex of V nearest to Q.row(q), by brute force.
void nearest_vertices_brute(const Points& V, const Points& Q, std::vector<int>& hint);

/// Local search: walk from each point's hint to its nearest vertex (greedy
/// descent on the edge graph), then test the triangles around it and around
/// its nearest neighbour. Needs a.hint (one per point).
void assign(const QuadMesh& m, const Topology& topo, const Points& Q, Assignment& a);

/// assign() for small moves: a point whose closest point on its current
/// triangle lies strictly inside it keeps that triangle (its barycentric
/// weights are updated); only the others are searched again. Between two
/// solver steps that moved the surface little, almost every point stays.
void reassign(const QuadMesh& m, const Topology& topo, const Points& Q, Assignment& a);

/// Mean length of the mesh's edges.
double mean_edge_length(const QuadMesh& m, const Adjacency& adj);

}  // namespace vspring::detail
