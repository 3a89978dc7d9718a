// vspring/shape_model.cpp — generalised Procrustes + PCA, and the
// regularised projection onto the model (shape_model.h).
#include "vspring/shape_model.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace vspring {

Points Similarity::apply(const Points& x) const {
  return ((scale * x) * rotation.transpose()).rowwise() + translation.transpose();
}

Similarity Similarity::inverse() const {
  Similarity inv;
  inv.scale = 1.0 / scale;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.scale * (inv.rotation * translation));
  return inv;
}

Similarity fit_similarity(const Points& from, const Points& to, const Eigen::VectorXd& w, bool with_scale) {
  if (from.rows() != to.rows() || from.rows() != w.size() || from.rows() == 0)
    throw std::invalid_argument("fit_similarity: point sets and weights differ in size");
  const double W = w.sum();
  if (!(W > 0)) throw std::invalid_argument("fit_similarity: all weights are 0");
  const Eigen::RowVector3d mf = (w.transpose() * from) / W, mt = (w.transpose() * to) / W;
  const Points A = from.rowwise() - mf, B = to.rowwise() - mt;
  const Eigen::Matrix3d C = B.transpose() * w.asDiagonal() * A / W;  // cross-covariance
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Similarity T;
  T.rotation = svd.matrixU() * S * svd.matrixV().transpose();
  const double var_from = (A.array().square().rowwise().sum().matrix().transpose() * w)(0) / W;
  T.scale = with_scale && var_from > 0 ? (svd.singularValues().asDiagonal() * S).trace() / var_from : 1.0;
  T.translation = mt.transpose() - T.scale * (T.rotation * mf.transpose());
  return T;
}

Points ShapeModel::shape(const Eigen::VectorXd& b) const {
  Points out = mean;
  if (b.size() == 0) return out;
  const Eigen::Index k = std::min<Eigen::Index>(b.size(), modes.cols());
  const Eigen::VectorXd d = modes.leftCols(k) * b.head(k);
  out += Eigen::Map<const Points>(d.data(), mean.rows(), 3);
  return out;
}

void ShapeModel::validate() const {
  const Eigen::Index nv = mean.rows();
  if (resolution < 1) throw std::invalid_argument("shape model: resolution must be >= 1");
  if (nv != 6 * resolution * resolution + 2)
    throw std::invalid_argument("shape model: " + std::to_string(nv) + " mean vertices, resolution " +
                                std::to_string(resolution) + " needs " + std::to_string(6 * resolution * resolution + 2));
  if (F.rows() != 6 * resolution * resolution)
    throw std::invalid_argument("shape model: " + std::to_string(F.rows()) + " faces, resolution " + std::to_string(resolution) +
                                " needs " + std::to_string(6 * resolution * resolution));
  if ((F.array() < 0).any() || (F.array() >= nv).any()) throw std::invalid_argument("shape model: a face index is out of range");
  if (modes.rows() != 3 * nv) throw std::invalid_argument("shape model: modes have " + std::to_string(modes.rows()) +
                                                          " rows, 3 x vertices = " + std::to_string(3 * nv));
  if (variances.size() != modes.cols())
    throw std::invalid_argument("shape model: " + std::to_string(variances.size()) + " variances for " +
                                std::to_string(modes.cols()) + " modes");
  if (!mean.allFinite() || !modes.allFinite() || !variances.allFinite() || !std::isfinite(log_size_mean) ||
      !std::isfinite(log_size_sd))
    throw std::invalid_argument("shape model: a value is not a finite number");
  if ((variances.array() <= 0).any()) throw std::invalid_argument("shape model: a mode variance is <= 0");
}

ShapeModel build_shape_model(const std::vector<Points>& shapes, const Quads& F, int resolution, int max_modes) {
  const size_t n = shapes.size();
  if (n < 3) throw std::invalid_argument("shape model: at least 3 training shapes are needed, got " + std::to_string(n));
  if (max_modes < 1) throw std::invalid_argument("shape model: at least 1 mode");
  const Eigen::Index nv = shapes[0].rows();
  for (const Points& s : shapes)
    if (s.rows() != nv) throw std::invalid_argument("shape model: training shapes have different vertex counts");
  // Centre and normalise every shape to unit size; keep log(size).
  std::vector<Points> X(n);
  Eigen::VectorXd log_size(static_cast<Eigen::Index>(n));
  for (size_t j = 0; j < n; ++j) {
    X[j] = shapes[j].rowwise() - shapes[j].colwise().mean();
    const double size = std::sqrt(X[j].squaredNorm() / static_cast<double>(nv));
    if (!(size > 0)) throw std::invalid_argument("shape model: a training shape has zero size");
    X[j] /= size;
    log_size(static_cast<Eigen::Index>(j)) = std::log(size);
  }
  // Generalised Procrustes: rotate every shape onto the mean, re-estimate
  // the mean, keep its orientation that of the first shape and its size 1.
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(nv);
  Points mean = X[0];
  for (int it = 0; it < 20; ++it) {
    Points next = Points::Zero(nv, 3);
    for (size_t j = 0; j < n; ++j) {
      const Similarity T = fit_similarity(X[j], mean, ones, false);
      X[j] = X[j] * T.rotation.transpose();
      next += X[j];
    }
    next /= static_cast<double>(n);
    const Similarity back = fit_similarity(next, X[0], ones, false);  // keep the first shape's orientation
    next = next * back.rotation.transpose();
    next /= std::sqrt(next.squaredNorm() / static_cast<double>(nv));
    const double change = (next - mean).norm();
    mean = next;
    if (change < 1e-10) break;
  }
  // Final alignment to the mean, then project each shape onto the mean's
  // tangent plane scale-wise (scale 1/cos: the Procrustes fit with scale),
  // so that size lives in log_size alone.
  ShapeModel m;
  m.resolution = resolution;
  m.F = F;
  m.training_shapes = static_cast<int>(n);
  m.log_size_mean = log_size.mean();
  m.log_size_sd = n > 1 ? std::sqrt((log_size.array() - m.log_size_mean).square().sum() / static_cast<double>(n - 1)) : 0;
  const double size = std::exp(m.log_size_mean);
  Eigen::MatrixXd D(3 * nv, static_cast<Eigen::Index>(n));
  for (size_t j = 0; j < n; ++j) {
    const Similarity T = fit_similarity(X[j], mean, ones, true);
    const Points aligned = T.apply(X[j]);
    const Points dev = (aligned - mean) * size;
    D.col(static_cast<Eigen::Index>(j)) = Eigen::Map<const Eigen::VectorXd>(dev.data(), 3 * nv);
  }
  m.mean = mean * size;
  const Eigen::VectorXd dbar = D.rowwise().mean();
  m.mean += Eigen::Map<const Points>(dbar.data(), nv, 3);
  D.colwise() -= dbar;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeThinU);
  const int k = std::min<int>(max_modes, static_cast<int>(n) - 1);
  m.modes = svd.matrixU().leftCols(k);
  m.variances = svd.singularValues().head(k).array().square() / static_cast<double>(n - 1);
  // A mode's sign is arbitrary: make its largest component positive, so
  // that the file does not depend on the SVD's sign choice.
  for (int c = 0; c < k; ++c) {
    Eigen::Index imax;
    m.modes.col(c).cwiseAbs().maxCoeff(&imax);
    if (m.modes(imax, c) < 0) m.modes.col(c) *= -1;
  }
  const double total = svd.singularValues().array().square().sum() / static_cast<double>(n - 1);
  m.residual_variance = std::max(0.0, total - m.variances.sum()) / static_cast<double>(3 * nv);
  // Modes whose variance is numerically zero carry nothing.
  while (m.modes.cols() > 1 && !(m.variances(m.modes.cols() - 1) > 1e-12 * m.variances(0))) {
    m.modes.conservativeResize(Eigen::NoChange, m.modes.cols() - 1);
    m.variances.conservativeResize(m.variances.size() - 1);
  }
  m.validate();
  return m;
}

ModelFit project_to_model(const ShapeModel& model, const Points& X, const Eigen::VectorXd& w, double residual_mm,
                          const ModelFit* start, int iterations) {
  const Eigen::Index nv = model.mean.rows(), k = model.modes.cols();
  if (X.rows() != nv || w.size() != nv) throw std::invalid_argument("project_to_model: the mesh does not match the model");
  ModelFit fit;
  fit.b = start ? start->b : Eigen::VectorXd::Zero(k);
  Points S = model.shape(fit.b);
  fit.T = start ? start->T : fit_similarity(S, X, w, true);
  const double eta = residual_mm * residual_mm;
  const Eigen::MatrixXd WPhi = [&] {
    Eigen::MatrixXd out = model.modes;
    for (Eigen::Index i = 0; i < nv; ++i) out.middleRows(3 * i, 3) *= w(i);
    return out;
  }();
  const Eigen::MatrixXd G = model.modes.transpose() * WPhi;  // Phi^T W Phi
  for (int it = 0; it < iterations; ++it) {
    // b given T: in the model frame, z = T^-1(X); minimise
    // s^2 sum w |mean + Phi b - z|^2 + eta b^T Lambda^-1 b.
    const Points Z = fit.T.inverse().apply(X);
    const Points R = Z - model.mean;
    const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(R.data(), 3 * nv);
    const double s2 = fit.T.scale * fit.T.scale;
    if (k > 0) {
      Eigen::MatrixXd A = s2 * G;
      A.diagonal() += eta * model.variances.cwiseInverse();
      fit.b = A.ldlt().solve(s2 * (WPhi.transpose() * r));
    }
    S = model.shape(fit.b);
    fit.T = fit_similarity(S, X, w, true);
  }
  fit.shape = fit.T.apply(S);
  return fit;
}

}  // namespace vspring
