// core/synthetic/phantom_shape.h — the phantom's gland: a smooth star-shaped surface
// varied by a seed (size, posterior flattening, apex taper, median-lobe
// bulge, left-right asymmetry; 20–80 mL), and the volume of star shapes.
// World LPS mm. Part of the TRUS phantom (core/synthetic/phantom.h).
#pragma once

#include "core/synthetic/shapes.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace trusmesh {

/// The gland's parameters. The surface is r(d) = scale * r0(d) about
/// `center` along the unit direction d (world LPS axes), with
///   s      = 1 + apex_taper * d_z                     (narrower towards the apex, -z)
///   a'     = semi_lr * s * (1 - anterior_narrowing * max(0, -d_y)^2),  b' = semi_ap * s
///   re     = 1 / sqrt((d_x / a')^2 + (d_y / b')^2 + (d_z / semi_cc)^2)
///   rf     = re * (1 + (re * max(0, d_y) / posterior_flat)^6)^(-1/6)   (soft cut at the plane y = posterior_flat)
///   r0     = rf * (1 + asymmetry * d_x) * (1 + lobe * exp(-(1 - d.m) / lobe_width^2)),
/// m the unit median-lobe direction (superior, slightly posterior). r is
/// C^5 in d and positive, so the surface is smooth and star-shaped.
struct PhantomShape {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world mm
  double semi_lr = 22.0;         ///< left-right semi-axis (x), mm, before `scale`
  double semi_ap = 17.0;         ///< anterior-posterior semi-axis (y), mm, before `scale`
  double semi_cc = 16.0;         ///< cranio-caudal semi-axis (z), mm, before `scale`
  double posterior_flat = 13.0;  ///< the flattened posterior face lies near y = this (mm, before `scale`)
  double apex_taper = 0.2;       ///< lateral radii scale by 1 + apex_taper * d_z (apex at -z)
  double anterior_narrowing = 0.1;  ///< antero-lateral narrowing (a heart-shaped transverse section)
  double asymmetry = 0.04;       ///< radius scales by 1 + asymmetry * d_x (> 0: left side fuller)
  double lobe = 0.1;             ///< median-lobe bulge at the base, fraction of the radius
  double lobe_width = 0.3;       ///< its angular width, radians
  Eigen::Vector3d lobe_direction = Eigen::Vector3d(0.0, 0.25, 1.0).normalized();  ///< unit, world
  double scale = 1.0;            ///< uniform scale applied to all of the above lengths
  double volume_ml = 0.0;        ///< enclosed volume of the analytic surface (set by phantom_shape)

  /// Radius (mm) along a unit direction d (world axes) from `center`.
  double radius(const Eigen::Vector3d& unit_direction) const;
  /// The surface as a StarShape (world mm); copies these parameters.
  StarShape star() const;
};

/// The gland of a seed, centred at `center` (world mm): shape parameters
/// drawn per seed and a uniform scale giving a volume drawn log-uniformly in
/// [24, 72] mL. Deterministic per seed (std::mt19937, std distributions).
PhantomShape phantom_shape(unsigned seed, const Eigen::Vector3d& center);

/// Enclosed volume (mL) of a star-shaped surface about its centre, by
/// quadrature of r^3 / 3 over the sphere (n polar by 2n azimuthal cells).
double star_volume_ml(const StarShape& shape, int n = 200);

}  // namespace trusmesh
