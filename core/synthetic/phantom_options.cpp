// core/synthetic/phantom_options.cpp — the phantom's options (core/synthetic/phantom_options.h):
// the range checks and the difficulty presets.
#include "core/synthetic/phantom_options.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trusmesh {

void check_phantom_options(const PhantomOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("phantom: " + what); };
  if (!(o.spacing_mm >= 0.1 && o.spacing_mm <= 2.0)) bad("spacing_mm must be within [0.1, 2] mm");
  if (!o.center.allFinite() || o.center.cwiseAbs().maxCoeff() > 1e4) bad("center must be finite and within 1e4 mm");
  if (!(std::abs(o.tilt_deg) <= 90.0)) bad("tilt_deg must be within [-90, 90]");
  if (!(o.tilt_axis.norm() > 0) || !o.tilt_axis.allFinite()) bad("tilt_axis must be non-zero");
  if (!(o.probe_radius_mm > 0 && o.probe_radius_mm <= 30)) bad("probe_radius_mm must be within (0, 30]");
  if (!(o.rectal_wall_mm >= 0 && o.rectal_wall_mm <= 30)) bad("rectal_wall_mm must be within [0, 30]");
  if (!(o.fan_half_angle_deg > 10 && o.fan_half_angle_deg < 90)) bad("fan_half_angle_deg must be within (10, 90)");
  if (!(o.fan_depth_mm > 10 && o.fan_depth_mm <= 200)) bad("fan_depth_mm must be within (10, 200]");
  if (!(o.fov_lateral_margin_mm >= 0 && o.fov_axial_margin_mm >= 0 && o.fov_posterior_mm >= -o.probe_radius_mm))
    bad("field-of-view margins must be >= 0");
  if (!(o.speckle_axial_mm > 0 && o.speckle_lateral_mm >= o.speckle_axial_mm && o.speckle_elevation_mm > 0))
    bad("speckle sizes must be > 0, lateral >= axial");
  if (!(o.gland_echo > 0 && o.tissue_echo > 0 && o.capsule_echo >= 0 && o.capsule_thickness_mm > 0))
    bad("echo amplitudes must be > 0 (capsule >= 0)");
  if (!(o.gland_texture >= 0 && o.tissue_texture >= 0 && o.transition_zone >= 0 && o.transition_zone < 1))
    bad("textures must be >= 0, transition_zone in [0, 1)");
  if (!(o.attenuation_db_per_cm >= 0)) bad("attenuation_db_per_cm must be >= 0");
  if (o.calcifications < 0 || o.calcifications > 20) bad("calcifications must be within [0, 20]");
  if (o.faded_sectors < 0 || o.faded_sectors > 8) bad("faded_sectors must be within [0, 8]");
  if (!(o.faded_half_angle_deg > 0 && o.faded_half_angle_deg <= 60)) bad("faded_half_angle_deg must be within (0, 60]");
  if (!(o.tangential_fade >= 0 && o.tangential_fade <= 1)) bad("tangential_fade must be within [0, 1]");
  if (!(o.tangential_cos >= 0.1 && o.tangential_cos <= 0.9)) bad("tangential_cos must be within [0.1, 0.9]");
  if (!(o.shadow_transmission >= 0 && o.shadow_transmission <= 1)) bad("shadow_transmission must be within [0, 1]");
  if (!(o.display_gamma > 0 && o.display_gamma <= 2 && o.display_white > 0)) bad("display_gamma must be in (0, 2], display_white > 0");
  if (o.mesh_resolution < 4 || o.mesh_resolution > 256) bad("mesh_resolution must be within [4, 256]");
  if (o.demo_planes < 1 || o.demo_planes > 100) bad("demo_planes must be within [1, 100]");
  if (o.threads < 1) bad("threads must be >= 1");
}

void apply_difficulty(PhantomOptions& o, PhantomDifficulty d) {
  switch (d) {
    case PhantomDifficulty::Easy:  // one small faded sector, one faint shadow
      o.faded_sectors = 1;
      o.faded_half_angle_deg = 12.0;
      o.calcifications = 1;
      o.shadow_transmission = 0.6;
      o.tangential_fade = 0.0;
      break;
    case PhantomDifficulty::Clinical:  // the seed's Fig. 1: about a third of the boundary lost
      o.faded_sectors = 3;
      o.faded_half_angle_deg = 26.0;
      o.calcifications = 3;
      o.shadow_transmission = 0.03;
      o.tangential_fade = 1.0;
      o.tangential_cos = 0.17;
      break;
    case PhantomDifficulty::Hard:  // about half lost, coarser speckle, a less hypoechoic gland
      o.faded_sectors = 4;
      o.faded_half_angle_deg = 28.0;
      o.calcifications = 5;
      o.shadow_transmission = 0.02;
      o.tangential_fade = 1.0;
      o.tangential_cos = 0.28;
      o.speckle_axial_mm = 0.4;
      o.speckle_lateral_mm = 1.1;
      o.speckle_elevation_mm = 0.8;
      o.gland_echo = 0.42;
      o.gland_texture = 0.4;
      break;
  }
  o.difficulty = d;
}

const char* difficulty_name(PhantomDifficulty d) {
  switch (d) {
    case PhantomDifficulty::Easy: return "easy";
    case PhantomDifficulty::Clinical: return "clinical";
    case PhantomDifficulty::Hard: return "hard";
  }
  return "?";
}

std::optional<PhantomDifficulty> parse_difficulty(const std::string& name) {
  for (PhantomDifficulty d : {PhantomDifficulty::Easy, PhantomDifficulty::Clinical, PhantomDifficulty::Hard})
    if (name == difficulty_name(d)) return d;
  return std::nullopt;
}

}  // namespace trusmesh
