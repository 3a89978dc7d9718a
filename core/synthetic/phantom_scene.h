// core/synthetic/phantom_scene.h — the scene around the phantom's gland: the image
// grid in the probe's frame (i lateral, j from anterior to posterior =
// towards the probe, k along the probe axis; tilted against the anatomy, at a
// non-zero origin), the rotating side-fire probe in the rectum posterior (+y)
// of the gland and its fan, and the parts of the boundary the volume will not
// show (faded sectors, calcifications and their shadows), and the bladder.
// World LPS mm. Part of the TRUS phantom (core/synthetic/phantom.h).
#pragma once

#include "core/synthetic/phantom_options.h"
#include "core/synthetic/phantom_shape.h"
#include "core/geometry/voxel_grid.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace trusmesh {

/// A cone of directions from the gland centre, world: the boundary within
/// `half_angle_deg` of `axis` fades out (no contrast, no capsule echo), with
/// a soft edge of `edge_deg` beyond it.
struct FadedSector {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, world
  double half_angle_deg = 25.0;
  double edge_deg = 7.0;
  std::string name;  ///< "anterior", "left", "right", "apex", "base", ...
};

/// A calcification: a bright spot casting a shadow away from the probe.
struct Calcification {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world mm
  double radius_mm = 1.2;
};

/// The scene around a gland: image grid, probe, fan and the invisible parts.
struct PhantomScene {
  unsigned seed = 1;
  VoxelGrid grid;              ///< the volume's geometry; grid.direction = the probe frame
  Eigen::Vector3d probe_origin = Eigen::Vector3d::Zero();  ///< on the probe axis, level with the gland centre, world mm
  double probe_radius_mm = 10.0;
  double fan_half_angle_deg = 62.0;
  double fan_depth_mm = 55.0;
  double shadow_transmission = 0.1;  ///< amplitude left in a calcification's shadow
  double tangential_fade = 0.0;      ///< PhantomOptions::tangential_fade (0: off)
  double tangential_cos = 0.3;       ///< PhantomOptions::tangential_cos
  std::vector<FadedSector> faded;
  std::vector<Calcification> calcifications;
  Eigen::Vector3d bladder_center = Eigen::Vector3d::Zero();  ///< world mm
  Eigen::Vector3d bladder_radii = Eigen::Vector3d::Zero();   ///< semi-axes along the world axes, mm; zero: no bladder

  /// Unit vector along the probe axis (world), = grid.direction.col(2).
  Eigen::Vector3d probe_axis() const { return grid.direction.col(2); }
  /// p (world) in the probe frame: (lateral, posterior, along the axis) mm from probe_origin.
  Eigen::Vector3d to_probe(const Eigen::Vector3d& p) const { return grid.direction.transpose() * (p - probe_origin); }
  /// Unit beam direction at p (world): from the probe axis towards p, perpendicular to the axis.
  Eigen::Vector3d beam_direction(const Eigen::Vector3d& p) const;
  /// Whether p (world) is inside the imaged fan by at least margin_mm (in
  /// depth, and laterally at p's depth).
  bool in_fan(const Eigen::Vector3d& p, double margin_mm = 0.0) const;
  /// Weight 0 (normal) .. 1 (boundary invisible) of the faded sectors at p;
  /// `sector`, if given, gets the index in `faded` of the one that decides
  /// it (-1 where none fades).
  double fade(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p, int* sector = nullptr) const;
  /// Whether p (world) lies inside the grid by at least margin_mm on every axis.
  bool in_grid(const Eigen::Vector3d& p, double margin_mm) const;
  /// Weight 0..1 of the fade where the beam grazes the boundary, for
  /// abs_cos = |cos(beam, outward normal)|: tangential_fade below
  /// tangential_cos - 0.1, none above tangential_cos + 0.1 (0 when off).
  double tangential(double abs_cos) const;
  /// The weight the image fades the boundary by at p (world; abs_cos as
  /// above): the larger of fade(gland_center, p) and tangential(abs_cos),
  /// exactly fade(...) when tangential_fade is 0. The image (tissue next to
  /// the gland takes the gland's level by this weight, the capsule echo
  /// drops by it) and core/synthetic/phantom_visibility.h both use it.
  double boundary_fade(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p, double abs_cos) const;
  /// Amplitude transmitted to p through the calcifications' shadows (1 = none).
  double transmission(const Eigen::Vector3d& p) const;
  /// Whether a boundary point p (world) is visible in the volume: in the fan
  /// and the grid by 2 mm, at least `margin_deg` beyond every faded sector's
  /// soft edge, and outside every shadow widened by 1 mm.
  bool boundary_visible(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p, double margin_deg = 4.0) const;
  /// The same, and with tangential_fade > 0 also |cos(beam, normal)| at
  /// least 0.05 beyond the tangential fade's edge (normal: the surface's
  /// outward unit normal at p; ignored when tangential_fade is 0).
  bool boundary_visible(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                        double margin_deg = 4.0) const;
};

/// The scene for a gland: the probe behind its posterior face, the grid
/// around gland and probe, and per seed the faded sectors (one anterior, one
/// lateral, one at the apex or base), the calcifications (inside the gland)
/// and the bladder. Deterministic per options.seed.
PhantomScene phantom_scene(const PhantomShape& shape, const PhantomOptions& options);

}  // namespace trusmesh
