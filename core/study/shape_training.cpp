// core/study/shape_training.cpp — see shape_training.h.
#include "core/study/shape_training.h"

#include "core/synthetic/shapes.h"

#include <cmath>
#include <memory>
#include <stdexcept>

namespace trusmesh {

std::vector<vspring::Contour> dense_axis_contours(const vspring::TriMesh& surface, double spacing_mm) {
  if (!(spacing_mm > 0)) throw std::invalid_argument("dense_axis_contours: spacing must be > 0 mm");
  const MeshSlicer slicer(surface);
  const Eigen::RowVector3d lo = surface.V.colwise().minCoeff(), hi = surface.V.colwise().maxCoeff();
  std::vector<vspring::Contour> out;
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = hi(axis) - lo(axis);
    const int planes = std::max(1, static_cast<int>(std::floor(extent / spacing_mm)));
    const double start = lo(axis) + 0.5 * (extent - (planes - 1) * spacing_mm);
    for (int k = 0; k < planes; ++k) {
      Plane plane;
      plane.origin = (0.5 * (lo + hi)).transpose();
      plane.origin(axis) = start + k * spacing_mm;
      plane.normal = Eigen::Vector3d::Unit(axis);
      const vspring::Points loop = slicer.loop(plane);
      if (loop.rows() < 8) continue;
      vspring::Contour c;
      c.points = vspring::resample_polyline(loop, true, 1.0);
      c.closed = true;
      c.uncertainty_mm = 0;
      c.id = static_cast<int>(out.size()) + 1;
      out.push_back(std::move(c));
    }
  }
  return out;
}

namespace {

/// A model with no modes whose mean is an ellipsoid on the surface's
/// world-axis bounding box: the start of a first-round training fit.
vspring::ShapeModel box_ellipsoid(const vspring::TriMesh& surface, int resolution) {
  const Eigen::RowVector3d lo = surface.V.colwise().minCoeff(), hi = surface.V.colwise().maxCoeff();
  const vspring::QuadMesh t = vspring::base_template(resolution);
  vspring::ShapeModel m;
  m.resolution = resolution;
  m.F = t.F;
  m.mean = (t.V.array().rowwise() * (0.5 * (hi - lo)).array()).matrix();
  m.mean.rowwise() += 0.5 * (lo + hi);
  m.modes.resize(3 * m.mean.rows(), 0);
  m.training_shapes = 1;
  return m;
}

}  // namespace

vspring::Points fit_training_surface(const vspring::TriMesh& surface, const vspring::ShapeModel* start,
                                     const ShapeTrainingOptions& options) {
  const std::vector<vspring::Contour> contours = dense_axis_contours(surface, options.slice_spacing_mm);
  vspring::FitOptions fo;
  fo.resolution = options.resolution;
  fo.levels = 0;
  fo.uncertainty_mm = 0;
  fo.robust = false;
  fo.prior_weight = 0;  // the model only places the start shape
  fo.prior = start ? std::make_shared<vspring::ShapeModel>(*start)
                   : std::make_shared<vspring::ShapeModel>(box_ellipsoid(surface, options.resolution));
  return vspring::fit_contours(contours, fo).base_mesh.V;
}

vspring::ShapeModel train_shape_model(const std::vector<vspring::TriMesh>& surfaces, const ShapeTrainingOptions& options) {
  if (surfaces.size() < 3) throw std::invalid_argument("a shape model needs at least 3 training surfaces, got " + std::to_string(surfaces.size()));
  if (options.resolution < 2 || options.resolution > 32) throw std::invalid_argument("resolution must be in [2, 32]");
  if (options.modes < 1) throw std::invalid_argument("modes must be >= 1");
  if (options.rounds < 1) throw std::invalid_argument("rounds must be >= 1");
  const vspring::Quads F = vspring::base_template(options.resolution).F;
  vspring::ShapeModel model;
  for (int round = 1; round <= options.rounds; ++round) {
    std::vector<vspring::Points> shapes;
    for (size_t i = 0; i < surfaces.size(); ++i) {
      shapes.push_back(fit_training_surface(surfaces[i], round == 1 ? nullptr : &model, options));
      if (options.progress) options.progress(round, static_cast<int>(i), static_cast<int>(surfaces.size()));
    }
    model = vspring::build_shape_model(shapes, F, options.resolution, options.modes);
  }
  return model;
}

}  // namespace trusmesh
