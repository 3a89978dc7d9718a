// core/phantom.h — ground truth: a synthetic 3D transrectal ultrasound (TRUS)
// volume of a prostate-like gland whose true surface is known exactly.
//
// The gland is a smooth star-shaped surface varied by a seed (size, posterior
// flattening, apex taper, median-lobe bulge, left-right asymmetry; 20–80 mL).
// The volume is what a rotating side-fire TRUS probe in the rectum would
// show: beams radiate from the probe's axis, which lies posterior (+y) of the
// gland; the image grid is the probe's frame (i lateral, j from anterior to
// posterior = towards the probe, k along the probe axis), tilted against the
// anatomy (a non-identity direction matrix) and placed at a non-zero origin.
// The picture: multiplicative Rayleigh speckle, a hypoechoic, mildly
// textured gland in brighter periprostatic tissue, a capsule echo as strong
// as the beam meets the surface head-on (|cos|), depth attenuation, a few
// calcifications with acoustic shadows, sectors of the boundary that fade
// out (isoechoic, no capsule echo), the bladder above the base, the probe's
// footprint with its near-field band, and black outside the imaged fan.
//
// World coordinates: LPS mm (+x left, +y posterior, +z superior). No ITK or
// VTK here; io/ writes the results (see `trusmesh phantom`).
#pragma once

#include "core/session.h"
#include "core/shapes.h"
#include "core/volume.h"
#include "core/voxelize.h"
#include "vspring/mesh.h"

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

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

/// Everything about how the phantom is made. Every field has a default; the
/// defaults give a plausible 3D TRUS volume of about 240 x 195 x 185 voxels.
struct PhantomOptions {
  unsigned seed = 1;          ///< shape, scene and speckle; the same seed and options give the same phantom
  double spacing_mm = 0.35;   ///< isotropic voxel size, mm (0.1–2)
  Eigen::Vector3d center = Eigen::Vector3d(12.5, -31.0, 46.0);  ///< gland centre, world LPS mm
  double tilt_deg = 15.0;     ///< rotation of the probe (= the image axes) against the anatomy
  Eigen::Vector3d tilt_axis = Eigen::Vector3d(0.8, 0.45, 0.4);  ///< its axis, world (normalised; skew on purpose)

  // --- probe, fan and field of view -----------------------------------------
  double probe_radius_mm = 10.0;    ///< the probe's radius; the probe axis runs along the image k axis
  double rectal_wall_mm = 5.0;      ///< gap from the probe surface to the gland's most posterior point
  double fan_half_angle_deg = 62.0; ///< the fan's half opening about the probe axis, from the anterior direction
  double fan_depth_mm = 55.0;       ///< imaged depth from the probe surface; black beyond
  double fov_lateral_margin_mm = 16.0;  ///< image box beyond the gland, left and right (i)
  double fov_axial_margin_mm = 10.0;    ///< image box beyond the gland along the probe axis (k)
  double fov_posterior_mm = 2.0;        ///< image box past the probe axis (j): the probe shows as a dark half-disc

  // --- speckle (point-spread function, Gaussian sigma) ------------------------
  double speckle_axial_mm = 0.3;       ///< along the beam
  double speckle_lateral_mm = 0.75;    ///< across the beam, in the transverse plane
  double speckle_elevation_mm = 0.6;   ///< along the probe axis

  // --- echogenicity (linear amplitude; 1 = periprostatic tissue) -----------
  double gland_echo = 0.3;         ///< gland interior (hypoechoic)
  double gland_texture = 0.3;      ///< relative amplitude of the interior's low-frequency texture
  double transition_zone = 0.25;   ///< the central (transition) zone is darker by this fraction
  double tissue_echo = 1.0;        ///< periprostatic tissue
  double tissue_texture = 0.6;     ///< relative amplitude of its texture (fat lobules)
  double capsule_echo = 3.5;       ///< capsule echo where the beam meets the surface head-on
  double capsule_thickness_mm = 0.5;   ///< Gaussian sigma of the capsule echo across the surface
  double capsule_cos_power = 1.5;  ///< echo ~ |cos(beam, normal)|^power
  double attenuation_db_per_cm = 1.5;  ///< net depth attenuation along the beam (after TGC)
  bool bladder = true;             ///< an anechoic bladder above the base, 4–6 mm from the gland

  // --- invisible parts of the boundary ----------------------------------------
  int calcifications = 3;           ///< bright spots in the gland, each with an acoustic shadow
  double calcification_echo = 9.0;  ///< their peak amplitude
  double shadow_transmission = 0.15; ///< amplitude left in a shadow
  int faded_sectors = 3;            ///< cones (about the gland centre) where the boundary fades out
  double faded_half_angle_deg = 26.0;  ///< their mean half-angle (drawn within +-25 %)

  // --- display: grey = 255 * (amplitude / white)^gamma, clamped ------------
  double display_gamma = 0.55;     ///< compression exponent (1 = linear; small = log-like)
  double display_white = 3.2;      ///< amplitude (1 = periprostatic tissue) shown as 255

  // --- ground truth and run ------------------------------------------------
  int mesh_resolution = 64;   ///< truth mesh: shape_mesh(star, n), 12 n^2 triangles
  int demo_planes = 10;       ///< planes of the demo session (about 1.5 contours each)
  int threads = 2;            ///< worker threads for the volume (1 or more); the result does not depend on it
};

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
  /// Weight 0 (normal) .. 1 (boundary invisible) of the faded sectors at p.
  double fade(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p) const;
  /// Amplitude transmitted to p through the calcifications' shadows (1 = none).
  double transmission(const Eigen::Vector3d& p) const;
  /// Whether a boundary point p (world) is visible in the volume: in the fan
  /// and the grid by 2 mm, at least `margin_deg` beyond every faded sector's
  /// soft edge, and outside every shadow widened by 1 mm.
  bool boundary_visible(const Eigen::Vector3d& gland_center, const Eigen::Vector3d& p, double margin_deg = 4.0) const;
};

/// The scene for a gland: the probe behind its posterior face, the grid
/// around gland and probe, and per seed the faded sectors (one anterior, one
/// lateral, one at the apex or base), the calcifications (inside the gland)
/// and the bladder. Deterministic per options.seed.
PhantomScene phantom_scene(const PhantomShape& shape, const PhantomOptions& options);

/// The TRUS-like volume (samples 0..255, already rounded: file_type UInt8)
/// on scene.grid. Deterministic; a few seconds at the default 0.35 mm.
Volume make_trus_volume(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& options);
/// The same with the scene of phantom_scene(shape, options).
Volume make_trus_volume(const PhantomShape& shape, const PhantomOptions& options);

/// A demo session on the phantom: contours cut from `truth` on `planes`
/// planes (4 transverse = normal along the probe axis, 3 sagittal fanned
/// about the probe axis, the rest oblique; the first `planes` of these), each keeping
/// only stretches where scene.boundary_visible holds (at most two per plane,
/// at least 8 mm long, 1 mm point spacing, at most 65 % of the loop), up to
/// 1.5 contours per plane. ids 1.., plane stored, closed = false. Image
/// "volume.mha" (sha256 empty: the writer fills it in); display window and
/// level from the 1st–99.5th percentiles of the volume's non-zero samples
/// (255 / 127.5 without a volume). The top-level extra field "phantom" records
/// seed, volume, faded sectors and calcifications.
Session phantom_demo_session(const PhantomShape& shape, const PhantomScene& scene, const vspring::TriMesh& truth,
                             const Volume* volume = nullptr, int planes = 10);

/// A whole phantom with its ground truth.
struct Phantom {
  PhantomOptions options;
  PhantomShape shape;
  PhantomScene scene;
  Volume volume;                      ///< samples 0..255 on scene.grid
  vspring::TriMesh truth;             ///< shape_mesh(shape.star(), options.mesh_resolution), world mm, watertight
  std::vector<std::uint8_t> label;    ///< voxelize(truth, scene.grid): 1 inside
  Session session;                    ///< phantom_demo_session(...)
  double seconds = 0;                 ///< wall time of make_phantom
};

/// Shape, scene, volume, truth mesh, label map and demo session for
/// `options`. Throws std::invalid_argument for spacing outside [0.1, 2] mm,
/// threads < 1 or other out-of-range options.
Phantom make_phantom(const PhantomOptions& options = {});

}  // namespace trusmesh
