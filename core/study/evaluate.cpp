// core/study/evaluate.cpp — scores of a surface against a reference surface.
#include "core/study/evaluate.h"

#include "core/geometry/voxelize.h"
#include "vspring/validate.h"

#include <cmath>
#include <utility>
#include <vector>

namespace trusmesh {

struct Reference::Impl {
  vspring::TriMesh truth;
  SurfaceDistance tree;
  vspring::Points samples;
  vspring::MeshStats stats;
  Impl(const vspring::TriMesh& t, double per_mm2)
      : truth(t), tree(t), samples(sample_surface(t, per_mm2, 1)), stats(vspring::mesh_stats(t)) {}
};

Reference::Reference(const vspring::TriMesh& truth, double per_mm2) : impl_(std::make_unique<Impl>(truth, per_mm2)) {}
Reference::~Reference() = default;
Reference::Reference(Reference&&) noexcept = default;
Reference& Reference::operator=(Reference&&) noexcept = default;
const vspring::TriMesh& Reference::mesh() const { return impl_->truth; }

Evaluation Reference::evaluate(const vspring::TriMesh& mesh, const EvalOptions& o) const {
  Evaluation e;
  const SurfaceDistance to_mesh(mesh);
  std::vector<double> t2m = to_mesh.distances(impl_->samples);
  std::vector<double> m2t = impl_->tree.distances(sample_surface(mesh, o.per_mm2, 1));
  std::vector<double> all = t2m;
  all.insert(all.end(), m2t.begin(), m2t.end());
  e.truth_to_mesh = distance_stats(std::move(t2m));
  e.mesh_to_truth = distance_stats(std::move(m2t));
  e.symmetric = distance_stats(std::move(all));

  const vspring::MeshStats ms = vspring::mesh_stats(mesh);
  e.truth_closed = impl_->stats.closed_manifold;
  e.mesh_closed = ms.closed_manifold;
  // |signed volume|: orientation does not change what a surface encloses.
  e.volume_truth_ml = std::abs(impl_->stats.volume_ml());
  e.volume_mesh_ml = std::abs(ms.volume_ml());
  e.volume_diff_pct = e.volume_truth_ml > 0 ? 100.0 * (e.volume_mesh_ml - e.volume_truth_ml) / e.volume_truth_ml : 0.0;
  if (o.dice && e.truth_closed && e.mesh_closed) e.dice = dice(impl_->truth, mesh, o.voxel_mm);
  return e;
}

Evaluation evaluate_surfaces(const vspring::TriMesh& truth, const vspring::TriMesh& mesh, const EvalOptions& options) {
  return Reference(truth, options.per_mm2).evaluate(mesh, options);
}

}  // namespace trusmesh
