// core/study/shape_training.h — training the anatomical prior (vspring/shape_model.h)
// from closed training surfaces (world LPS mm): each surface is cut into dense
// closed contours and fitted by the template, so that the fits' base meshes
// are in vertex correspondence; their Procrustes-aligned PCA is the model.
#pragma once

#include "core/session/session.h"
#include "vspring/deform.h"
#include "vspring/mesh.h"
#include "vspring/shape_model.h"

#include <functional>
#include <string>
#include <vector>

namespace trusmesh {

struct ShapeTrainingOptions {
  int resolution = 8;            ///< template resolution of the model (the fit's default)
  int modes = 10;                ///< modes kept (at most #surfaces - 1)
  double slice_spacing_mm = 2.5; ///< dense contours: planes normal to x, y and z every this many mm
  /// Rounds of correspondence: round 1 starts every fit from an ellipsoid on
  /// the surface's world-axis extent; each further round starts it from the
  /// previous round's model, placed on the surface (its correspondence is
  /// then anatomical rather than that of the ellipsoid's parametrisation).
  int rounds = 2;
  /// Called after each surface of each round: (round, surface index, count).
  std::function<void(int, int, int)> progress;
};

/// Closed contours (world mm) where planes normal to the world x, y and z
/// axes, every spacing_mm across the surface's extent (offset half a spacing
/// from its ends), cut a closed triangle mesh: the longest loop of each cut,
/// points every 1 mm or closer. Ids 1..N, uncertainty 0 (exact).
std::vector<vspring::Contour> dense_axis_contours(const vspring::TriMesh& surface, double spacing_mm);

/// The template fitted to one training surface (its base mesh, world mm,
/// connectivity vspring::base_template(resolution)): exact fit of the dense
/// axis contours, started from `start` (a model whose mean is placed on the
/// contours) or, if null, from an ellipsoid on the surface's world-axis
/// bounding box (its axes the world's, so that every surface's template is
/// parametrised alike).
vspring::Points fit_training_surface(const vspring::TriMesh& surface, const vspring::ShapeModel* start,
                                     const ShapeTrainingOptions& options);

/// The model of the surfaces (at least 3), deterministic. Throws
/// std::invalid_argument for bad options or too few surfaces.
vspring::ShapeModel train_shape_model(const std::vector<vspring::TriMesh>& surfaces, const ShapeTrainingOptions& options);

}  // namespace trusmesh
