// vspring/shape_model.h — a statistical shape model (SSM) on the fit's own
// template: training surfaces fitted by the template are in correspondence
// vertex by vertex; generalised Procrustes analysis aligns them, PCA gives
// the mean and the principal modes. The fit uses it as an anatomical prior
// (FitOptions::prior; docs/method.md, "Shape prior"). Eigen only: io/
// reads and writes the model file (io/shape_model_io.h).
#pragma once

#include "vspring/mesh.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vspring {

/// y = scale * rotation * x + translation.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< det +1
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Points apply(const Points& x) const;
  Similarity inverse() const;
};

/// The similarity minimising sum_i w_i |T(from_i) - to_i|^2 (Umeyama 1991,
/// weighted; rotation with det +1); `with_scale` false keeps scale 1.
/// from, to: #V by 3 in any one frame each; w: #V, >= 0, not all 0.
Similarity fit_similarity(const Points& from, const Points& to, const Eigen::VectorXd& w, bool with_scale = true);

/// Mean shape and principal modes of shapes in vertex correspondence.
///
/// Frames: the model frame is that of the generalised-Procrustes mean:
/// centroid at the origin, orientation that of the first training shape
/// (the training shapes are given in one patient frame, world LPS mm, so the
/// model frame's axes are LPS), size the geometric mean of the training
/// shapes' sizes. Everything in mm.
struct ShapeModel {
  int resolution = 0;  ///< template resolution n: the base mesh of a fit at this resolution
  Quads F;             ///< the template's quads, #F by 4 (the fit's base-mesh connectivity)
  Points mean;         ///< #V by 3, model frame, mm
  /// 3V by K, orthonormal columns, vertex-major (x0, y0, z0, x1, ...): the
  /// principal modes at the mean size, largest variance first.
  Eigen::MatrixXd modes;
  Eigen::VectorXd variances;  ///< K: variance of each mode's coefficient, mm^2
  /// Size (RMS distance of the vertices to their centroid, mm) as a mode of
  /// its own: mean and standard deviation of log(size) over the training set.
  double log_size_mean = 0, log_size_sd = 0;
  double residual_variance = 0;  ///< mean squared per-coordinate residual left by the K modes, mm^2
  int training_shapes = 0;

  int vertices() const { return static_cast<int>(mean.rows()); }
  int mode_count() const { return static_cast<int>(modes.cols()); }
  /// mean + sum_k b_k modes_k, model frame (b: K or fewer coefficients).
  Points shape(const Eigen::VectorXd& b) const;
  /// Throws std::invalid_argument naming what is inconsistent (sizes,
  /// non-finite values, non-positive variances, faces out of range).
  void validate() const;
};

/// Builds a model from shapes in vertex correspondence (all with faces F,
/// any one frame, mm): generalised Procrustes (rotation, translation, scale;
/// scale then kept as a mode of its own), PCA of the aligned shapes at the
/// mean size, the `max_modes` largest modes (at most #shapes - 1).
/// Deterministic. Throws std::invalid_argument for fewer than 3 shapes,
/// shapes of different sizes, or max_modes < 1.
ShapeModel build_shape_model(const std::vector<Points>& shapes, const Quads& F, int resolution, int max_modes);

/// The nearest plausible shape to X (#V by 3, any frame, in correspondence
/// with the model): T and b minimising
///   sum_i w_i |T(mean_i + Phi_i b) - X_i|^2 + residual_mm^2 * sum_k b_k^2 / variance_k
/// (a Mahalanobis penalty on the coefficients; residual_mm is the noise the
/// projection allows per coordinate), by alternating T (fit_similarity) and b
/// (a K by K solve), `iterations` times, starting from `start`.
struct ModelFit {
  Similarity T;       ///< model frame -> X's frame
  Eigen::VectorXd b;  ///< mode coefficients, mm
  Points shape;       ///< T(mean + Phi b), X's frame
};
ModelFit project_to_model(const ShapeModel& model, const Points& X, const Eigen::VectorXd& w, double residual_mm,
                          const ModelFit* start = nullptr, int iterations = 3);

}  // namespace vspring
