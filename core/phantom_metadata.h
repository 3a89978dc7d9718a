// core/phantom_metadata.h — what a phantom's session records about how it
// was made (its top-level "phantom" field): the seed, the gland's volume and
// centre, the probe, the faded sectors and the calcifications. Plain data;
// io/phantom_metadata_json.h writes it as JSON. World LPS mm.
#pragma once

#include "core/phantom_scene.h"
#include "core/phantom_shape.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace trusmesh {

struct PhantomMetadata {
  /// A faded sector (core/phantom_scene.h FadedSector).
  struct Sector {
    std::string name;              ///< "anterior", "left", "right", "apex", "base", "oblique"
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, world
    double half_angle_deg = 0;
    double edge_deg = 0;
  };
  /// A calcification (core/phantom_scene.h Calcification).
  struct Spot {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world mm
    double radius_mm = 0;
  };
  unsigned seed = 1;                                        ///< PhantomOptions::seed
  double volume_ml = 0;                                     ///< the analytic gland's volume
  Eigen::Vector3d center = Eigen::Vector3d::Zero();         ///< gland centre, world mm
  Eigen::Vector3d probe_origin = Eigen::Vector3d::Zero();   ///< on the probe axis, level with the gland centre, world mm
  Eigen::Vector3d probe_axis = Eigen::Vector3d::UnitZ();    ///< unit, world (the image's k axis)
  std::vector<Sector> faded_sectors;
  std::vector<Spot> calcifications;
};

/// The metadata of a phantom made of `shape` and `scene`.
PhantomMetadata phantom_metadata(const PhantomShape& shape, const PhantomScene& scene);

}  // namespace trusmesh
