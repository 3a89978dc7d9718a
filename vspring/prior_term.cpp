// The shape prior's placement and its target at refined levels
// (vspring/fit_internal.h; docs/method.md, "Shape prior").
#include "vspring/fit_internal.h"
#include "vspring/subdivision.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vspring::detail {
namespace {
/// Steps of the robust similarity alignment that places the mean shape.
constexpr int kPlaceSteps = 24;
/// At most this many samples take part in the placement.
constexpr int kPlaceSamples = 800;
}  // namespace


/// M0 with a prior: the model's mean shape placed on the samples that count
/// by a robust similarity alignment (point to closest surface point, Geman–
/// McClure weights with a shrinking scale), starting from the model's
/// orientation in the patient frame (the model frame's axes are world LPS),
/// its mean size, and its centroid at the centre of the contours' extent.
ModelFit place_prior(const Problem& pb, const ShapeModel& model, const FitOptions& o) {
  std::vector<Eigen::Index> use_from = counting_samples(pb);
  if (use_from.size() < 3) {
    use_from.resize(static_cast<size_t>(pb.Q.rows()));
    std::iota(use_from.begin(), use_from.end(), Eigen::Index{0});
  }
  const size_t stride = std::max<size_t>(1, use_from.size() / kPlaceSamples);
  std::vector<Eigen::Index> use;
  for (size_t k = 0; k < use_from.size(); k += stride) use.push_back(use_from[k]);
  Points Qs(static_cast<Eigen::Index>(use.size()), 3);
  double sigma = 0;
  for (size_t k = 0; k < use.size(); ++k) Qs.row(static_cast<Eigen::Index>(k)) = pb.Q.row(use[k]);
  for (double s : pb.contour_sigma) sigma = std::max(sigma, s);
  ModelFit f;
  f.b = Eigen::VectorXd::Zero(model.mode_count());
  f.T.rotation = pb.R.transpose();  // world axes in the canonical frame
  f.T.scale = 1;
  // The frame's origin is the centre of the contours' extent.
  const Eigen::Vector3d c_model = model.mean.colwise().mean().transpose();
  f.T.translation = -(f.T.rotation * c_model);
  QuadMesh M{f.T.apply(model.mean), model.F};
  detail::Topology topo;
  topo.adj = vertex_neighbors(M.F, static_cast<int>(M.V.rows()));
  detail::Assignment asg;
  detail::nearest_vertices_brute(M.V, Qs, asg.hint);
  const double final_scale = std::max(o.robust_scale_mm, kRobustSigmas * sigma);
  Points feet(Qs.rows(), 3);
  Eigen::VectorXd w(Qs.rows());
  for (int step = 0; step < kPlaceSteps; ++step) {
    M.V = f.T.apply(model.mean);
    detail::retriangulate(M, topo);
    detail::assign(M, topo, Qs, asg);
    const double scale = final_scale * std::max(1.0, 8.0 * std::pow(0.7, step));
    for (Eigen::Index q = 0; q < Qs.rows(); ++q) {
      const int t = asg.tri[static_cast<size_t>(q)];
      const Eigen::Vector3d& b = asg.bary[static_cast<size_t>(q)];
      Eigen::Vector3d foot = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) foot += b(k) * M.V.row(topo.T(t, k)).transpose();
      feet.row(q) = foot.transpose();
      const double u = (Qs.row(q).transpose() - foot).norm() / scale;
      const double c = 1.0 / (1.0 + u * u);
      w(q) = c * c;
    }
    if (!(w.sum() > 0)) break;
    // The closest points, taken back to the model frame, should land on the
    // samples: the new similarity maps the model onto the contours.
    const Points P = f.T.inverse().apply(feet);
    f.T = fit_similarity(P, Qs, w, true);
  }
  f.shape = f.T.apply(model.mean);
  return f;
}

/// Catmull–Clark of a shape on the model's quads, as often as it takes to
/// reach `vertices` (a refined level); empty if it never does.
Points refined_prior(const ShapeModel& model, const Points& base, Eigen::Index vertices) {
  QuadMesh q{base, model.F};
  for (int k = 0; k < 4 && q.V.rows() < vertices; ++k) q = catmull_clark(q);
  return q.V.rows() == vertices ? q.V : Points();
}

/// Weight of the internal energy (docs/method.md, "Objective"): lambda
/// (1/mm) per unit normal_spring, chosen by the noise study
/// (docs/validation.md, "Noise") over four shapes, white and hand-like noise
}  // namespace vspring::detail
