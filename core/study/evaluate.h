// core/study/evaluate.h — how far a reconstructed surface is from a true one: the
// scores of `trusmesh eval` and `trusmesh study` (world mm). Directed and
// symmetric distances from dense area-weighted samples, Dice of the enclosed
// volumes, and the volumes themselves.
#pragma once

#include "core/geometry/surface_distance.h"
#include "vspring/mesh.h"

#include <limits>
#include <memory>

namespace trusmesh {

struct EvalOptions {
  double per_mm2 = 4.0;     ///< sample density on each surface (points per mm^2)
  bool dice = true;         ///< also the Dice coefficient (costs two voxelisations)
  double voxel_mm = 0.25;   ///< voxel size for Dice
};

/// Scores of one surface against a reference ("truth").
struct Evaluation {
  DistanceStats truth_to_mesh;  ///< directed: samples on the truth, distance to the mesh
  DistanceStats mesh_to_truth;  ///< directed: samples on the mesh, distance to the truth
  DistanceStats symmetric;      ///< both samples pooled; max = Hausdorff distance
  double dice = std::numeric_limits<double>::quiet_NaN();  ///< NaN if not computed (or a mesh is not closed)
  double volume_truth_ml = 0;   ///< enclosed volumes (divergence theorem), mL
  double volume_mesh_ml = 0;
  double volume_diff_pct = 0;   ///< 100 (mesh - truth) / truth
  bool truth_closed = false;    ///< every edge in two faces
  bool mesh_closed = false;
};

/// A reference surface prepared once (its AABB tree and its samples) so that
/// many meshes can be scored against it, also from several threads at once
/// (evaluate() is const and thread-safe).
class Reference {
 public:
  /// Throws std::invalid_argument for a mesh without faces or area.
  explicit Reference(const vspring::TriMesh& truth, double per_mm2 = 4.0);
  ~Reference();
  Reference(Reference&&) noexcept;
  Reference& operator=(Reference&&) noexcept;

  /// Scores `mesh` against the reference. The sample density of the
  /// reference is the one given at construction; options.per_mm2 is used for
  /// the mesh's samples. Both sample sets use seed 1, so the result equals
  /// directed_distance / symmetric_distance of surface_distance.h.
  Evaluation evaluate(const vspring::TriMesh& mesh, const EvalOptions& options = {}) const;
  const vspring::TriMesh& mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reference(truth, options.per_mm2).evaluate(mesh, options).
Evaluation evaluate_surfaces(const vspring::TriMesh& truth, const vspring::TriMesh& mesh, const EvalOptions& options = {});

}  // namespace trusmesh
