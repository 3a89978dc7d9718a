// core/synthetic/phantom_metadata.h — what a phantom's session records about how it
// was made (its top-level "phantom" field): the seed, the gland's volume and
// centre, the probe, the faded sectors and the calcifications; with a
// difficulty preset also the preset's name and everything the visibility
// query (core/synthetic/phantom_visibility.h) needs to say, from the session alone,
// where the boundary can be made out. Plain data; io/phantom_metadata_json.h
// writes and reads it as JSON. World LPS mm.
#pragma once

#include "core/synthetic/phantom_options.h"
#include "core/synthetic/phantom_scene.h"
#include "core/synthetic/phantom_shape.h"
#include "core/geometry/voxel_grid.h"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh {

struct PhantomMetadata {
  /// A faded sector (core/synthetic/phantom_scene.h FadedSector).
  struct Sector {
    std::string name;              ///< "anterior", "left", "right", "apex", "base", "oblique"
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, world
    double half_angle_deg = 0;
    double edge_deg = 0;
  };
  /// A calcification (core/synthetic/phantom_scene.h Calcification). Its acoustic
  /// shadow is the region behind it along the beam: the points whose beam
  /// (the ray from the probe axis, perpendicular to it, through the point)
  /// passes within 1.1 radius_mm of the centre, from 0.2 radius_mm before
  /// the centre on; full (amplitude left: visibility->shadow_transmission)
  /// within 0.7 radius_mm of the ray and from 1.2 radius_mm past the centre
  /// (phantom_detail::shadow_transmission_at, core/synthetic/phantom_scene.cpp).
  struct Spot {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world mm
    double radius_mm = 0;
  };
  /// What decides where the boundary is visible, beyond the fields above
  /// (core/synthetic/phantom_visibility.h): the gland's shape, the grid, the fan, the
  /// shadows' depth, the grazing-beam fade and the display's compression.
  struct Visibility {
    PhantomShape shape;                 ///< the gland (its center and volume_ml are the fields above)
    VoxelGrid grid;                     ///< the volume's grid; direction = the probe frame (lateral, posterior, probe axis)
    double probe_radius_mm = 10.0;      ///< PhantomScene::probe_radius_mm
    double fan_half_angle_deg = 62.0;   ///< PhantomScene::fan_half_angle_deg (about the anterior direction)
    double fan_depth_mm = 55.0;         ///< PhantomScene::fan_depth_mm (from the probe surface)
    double shadow_transmission = 0.15;  ///< amplitude left in a full calcification shadow
    double tangential_fade = 0.0;       ///< PhantomOptions::tangential_fade
    double tangential_cos = 0.3;        ///< PhantomOptions::tangential_cos
    double display_gamma = 0.55;        ///< PhantomOptions::display_gamma
  };
  unsigned seed = 1;                                        ///< PhantomOptions::seed
  double volume_ml = 0;                                     ///< the analytic gland's volume
  Eigen::Vector3d center = Eigen::Vector3d::Zero();         ///< gland centre, world mm
  Eigen::Vector3d probe_origin = Eigen::Vector3d::Zero();   ///< on the probe axis, level with the gland centre, world mm
  Eigen::Vector3d probe_axis = Eigen::Vector3d::UnitZ();    ///< unit, world (the image's k axis)
  std::vector<Sector> faded_sectors;
  std::vector<Spot> calcifications;
  std::string difficulty;                                   ///< difficulty_name of the preset; empty: none
  /// Recorded with a preset only (options.difficulty), so that the default
  /// phantom's files stay byte for byte what they always were.
  std::optional<Visibility> visibility;
};

/// The metadata of a phantom made of `shape` and `scene` (no preset: no
/// difficulty, no visibility).
PhantomMetadata phantom_metadata(const PhantomShape& shape, const PhantomScene& scene);
/// The same, and with options.difficulty set its name and the visibility block.
PhantomMetadata phantom_metadata(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& options);

/// The gland and the parts of the scene that decide the boundary's
/// visibility (grid, probe, fan, faded sectors, calcifications and their
/// shadows, grazing-beam fade; not the bladder), rebuilt from metadata that
/// has a visibility block. Throws std::invalid_argument ("phantom metadata:
/// ...") without one.
PhantomShape metadata_shape(const PhantomMetadata& metadata);
PhantomScene metadata_scene(const PhantomMetadata& metadata);

}  // namespace trusmesh
