// core/synthetic/phantom_visibility.h — where the phantom's boundary can be made out
// in its image, and why not where it cannot: outside the imaged fan, in a
// faded sector, in a calcification's shadow, or where the beam grazes the
// boundary (with PhantomOptions::tangential_fade). It uses the weights the
// image is made of (PhantomScene::boundary_fade, PhantomScene::transmission,
// PhantomScene::in_fan, phantom_detail::shape_normal; core/synthetic/phantom_image.cpp),
// so it cannot drift from the picture. Built from the shape and scene in
// memory, or from a session's "phantom" metadata alone (made with a
// difficulty preset: io/phantom_metadata_json.h reads it). World LPS mm.
// Part of the TRUS phantom (core/synthetic/phantom.h); no Qt, no ITK.
#pragma once

#include "core/synthetic/phantom_metadata.h"
#include "core/synthetic/phantom_options.h"
#include "core/synthetic/phantom_scene.h"
#include "core/synthetic/phantom_shape.h"
#include "vspring/mesh.h"

#include <Eigen/Core>
#include <string>

namespace trusmesh {

/// Why the boundary is not visible at a point (bits of BoundaryVisibility::hidden_by).
enum PhantomHidden : unsigned {
  kHiddenOutsideFan = 1,   ///< outside the imaged fan or the volume (black)
  kHiddenFaded = 2,        ///< in a faded sector (isoechoic, no capsule echo)
  kHiddenShadow = 4,       ///< in a calcification's acoustic shadow
  kHiddenTangential = 8,   ///< the beam grazes the boundary (no capsule echo, no step)
};

/// The boundary at one place, as the image shows it.
struct BoundaryVisibility {
  bool visible = false;  ///< in the fan and contrast >= the threshold (PhantomVisibility::kThreshold)
  /// The displayed step across the boundary relative to an unobstructed,
  /// unfaded one at the same depth: (1 - fade) * transmission^display_gamma,
  /// 0 outside the fan. The image blends the tissue next to the gland into
  /// the gland's level and drops the capsule echo by `fade`, and multiplies
  /// both sides by `transmission` before the power-law display.
  double contrast = 0;
  double fade = 0;           ///< PhantomScene::boundary_fade: faded sectors and grazing beam together
  double sector_fade = 0;    ///< PhantomScene::fade: the faded sectors alone
  double tangential = 0;     ///< PhantomScene::tangential: the grazing beam alone
  double transmission = 1;   ///< PhantomScene::transmission (1: no shadow)
  double cos_incidence = 0;  ///< |cos(beam, outward normal)| (the capsule echo goes as its capsule_cos_power)
  bool in_fan = false;       ///< in the fan and the volume by 1 mm
  unsigned hidden_by = 0;    ///< PhantomHidden bits: each cause that hides it on its own (all the partial ones if only together)
  std::string sector;        ///< the name of the faded sector that fades it most ("" if none)
  Eigen::Vector3d boundary = Eigen::Vector3d::Zero();  ///< the true boundary point queried: radially from the gland centre, world mm
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< its outward unit normal, world
  /// "visible", or the causes: "faded sector (anterior), calcification shadow".
  std::string why() const;
};

class PhantomVisibility {
 public:
  /// Contrast at or above this is visible: at least half of the step.
  static constexpr double kThreshold = 0.5;

  /// For a phantom in memory: its shape, scene and options (display_gamma).
  PhantomVisibility(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& options);
  /// From a session's metadata alone. Throws std::invalid_argument without
  /// a visibility block (a phantom made without a difficulty preset).
  explicit PhantomVisibility(const PhantomMetadata& metadata);

  /// The boundary at the true boundary point radially (from the gland
  /// centre) through the world point p, which should lie on or near it.
  BoundaryVisibility at(const Eigen::Vector3d& p) const;
  bool visible(const Eigen::Vector3d& p) const { return at(p).visible; }

  /// The area fraction of a surface (the truth mesh) where the boundary is
  /// not visible: at() at every vertex, weighted by a third of the area of
  /// its triangles. `hidden_by`, if given, gets the fraction hidden by each
  /// cause in PhantomHidden's bit order (outside fan, faded, shadow, tangential).
  double invisible_fraction(const vspring::TriMesh& surface, double* hidden_by = nullptr) const;

  const PhantomShape& shape() const { return shape_; }
  const PhantomScene& scene() const { return scene_; }

 private:
  PhantomShape shape_;
  PhantomScene scene_;
  double gamma_;
};

}  // namespace trusmesh
