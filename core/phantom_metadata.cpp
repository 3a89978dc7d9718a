#include "core/phantom_metadata.h"

namespace trusmesh {

PhantomMetadata phantom_metadata(const PhantomShape& shape, const PhantomScene& scene) {
  PhantomMetadata m;
  m.seed = scene.seed;
  m.volume_ml = shape.volume_ml;
  m.center = shape.center;
  m.probe_origin = scene.probe_origin;
  m.probe_axis = scene.probe_axis();
  for (const FadedSector& f : scene.faded) m.faded_sectors.push_back({f.name, f.axis, f.half_angle_deg, f.edge_deg});
  for (const Calcification& c : scene.calcifications) m.calcifications.push_back({c.center, c.radius_mm});
  return m;
}

}  // namespace trusmesh
