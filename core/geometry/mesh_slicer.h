// core/geometry/mesh_slicer.h — the closed loops where planes cut a closed triangle
// mesh (CGAL Polygon_mesh_slicer): contours cut from truths
// (core/synthetic/shapes.h sample_contours, the phantom's demo session) and the
// studio's outline of the fitted surface on the current plane. World mm.
#pragma once

#include "core/geometry/plane.h"
#include "vspring/mesh.h"

#include <memory>
#include <vector>

namespace trusmesh {

/// Repeated plane cuts of one closed triangle mesh: holds a CGAL copy of the
/// mesh and its AABB tree, built once (a few ms for 30k triangles). The
/// TriMesh may be discarded after construction. Queries are const and may run
/// concurrently from several threads.
class MeshSlicer {
 public:
  explicit MeshSlicer(const vspring::TriMesh& mesh);
  ~MeshSlicer();
  MeshSlicer(MeshSlicer&&) noexcept;
  MeshSlicer& operator=(MeshSlicer&&) noexcept;

  /// The longest closed loop where `plane` cuts the mesh (CGAL
  /// Polygon_mesh_slicer): #P by 3 world mm, one point per mesh edge crossed,
  /// without the repeated closing point, oriented counter-clockwise seen from
  /// the side `plane.normal` points to. Empty if the plane misses the mesh or
  /// cuts it in open polylines only (a mesh with boundary). The plane normal
  /// need not be unit length.
  vspring::Points loop(const Plane& plane) const;
  /// Every closed loop of the cut (same conventions), longest first.
  std::vector<vspring::Points> loops(const Plane& plane) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot MeshSlicer(mesh).loop(plane): the longest closed loop where
/// `plane` cuts a triangle mesh; #P by 3 world mm, empty if the plane misses.
/// Build a MeshSlicer instead for several cuts of the same mesh.
vspring::Points cut_loop(const vspring::TriMesh& mesh, const Plane& plane);

}  // namespace trusmesh
