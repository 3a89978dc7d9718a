// core/synthetic/phantom_metadata.cpp — what a phantom's session records about it
// (core/synthetic/phantom_metadata.h), and the shape and scene rebuilt from that.
#include "core/synthetic/phantom_metadata.h"

#include <stdexcept>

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

PhantomMetadata phantom_metadata(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& o) {
  PhantomMetadata m = phantom_metadata(shape, scene);
  if (!o.difficulty) return m;
  m.difficulty = difficulty_name(*o.difficulty);
  PhantomMetadata::Visibility v;
  v.shape = shape;
  v.grid = scene.grid;
  v.probe_radius_mm = scene.probe_radius_mm;
  v.fan_half_angle_deg = scene.fan_half_angle_deg;
  v.fan_depth_mm = scene.fan_depth_mm;
  v.shadow_transmission = scene.shadow_transmission;
  v.tangential_fade = scene.tangential_fade;
  v.tangential_cos = scene.tangential_cos;
  v.display_gamma = o.display_gamma;
  m.visibility = v;
  return m;
}

namespace {
const PhantomMetadata::Visibility& visibility_of(const PhantomMetadata& m) {
  if (!m.visibility)
    throw std::invalid_argument(
        "phantom metadata: no \"visibility\" block (the phantom was made without --difficulty, or by an older trusmesh)");
  return *m.visibility;
}
}  // namespace

PhantomShape metadata_shape(const PhantomMetadata& m) {
  PhantomShape s = visibility_of(m).shape;
  s.center = m.center;
  s.volume_ml = m.volume_ml;
  return s;
}

PhantomScene metadata_scene(const PhantomMetadata& m) {
  const PhantomMetadata::Visibility& v = visibility_of(m);
  PhantomScene sc;
  sc.seed = m.seed;
  sc.grid = v.grid;
  sc.probe_origin = m.probe_origin;
  sc.probe_radius_mm = v.probe_radius_mm;
  sc.fan_half_angle_deg = v.fan_half_angle_deg;
  sc.fan_depth_mm = v.fan_depth_mm;
  sc.shadow_transmission = v.shadow_transmission;
  sc.tangential_fade = v.tangential_fade;
  sc.tangential_cos = v.tangential_cos;
  for (const PhantomMetadata::Sector& s : m.faded_sectors) {
    FadedSector f;
    f.axis = s.axis;
    f.half_angle_deg = s.half_angle_deg;
    f.edge_deg = s.edge_deg;
    f.name = s.name;
    sc.faded.push_back(f);
  }
  for (const PhantomMetadata::Spot& c : m.calcifications) {
    Calcification k;
    k.center = c.center;
    k.radius_mm = c.radius_mm;
    sc.calcifications.push_back(k);
  }
  return sc;
}

}  // namespace trusmesh
