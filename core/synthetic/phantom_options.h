// core/synthetic/phantom_options.h — every setting of the TRUS phantom
// (core/synthetic/phantom.h) with its default, and the check of their ranges.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>

namespace trusmesh {

/// A preset of how much of the boundary the image hides (apply_difficulty):
/// easy (nearly all of it visible), clinical (about a third invisible, like
/// real TRUS: shadows, faded sectors, a weak boundary where the beam grazes
/// it), hard (about half invisible, coarser speckle, less contrast). The
/// measured fractions are in docs/validation.md ("The phantom's difficulty").
enum class PhantomDifficulty { Easy, Clinical, Hard };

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
  /// Where the beam grazes the boundary (|cos(beam, normal)| below about
  /// tangential_cos) the boundary fades like a faded sector, by this weight
  /// (0..1; 0 = off, as the phantom always was: then only the capsule echo
  /// weakens there, as |cos|^capsule_cos_power).
  double tangential_fade = 0.0;
  double tangential_cos = 0.3;      ///< the |cos| of that fade's middle; it is full below tangential_cos - 0.1, none above + 0.1

  // --- display: grey = 255 * (amplitude / white)^gamma, clamped ------------
  double display_gamma = 0.55;     ///< compression exponent (1 = linear; small = log-like)
  double display_white = 3.2;      ///< amplitude (1 = periprostatic tissue) shown as 255

  // --- ground truth and run ------------------------------------------------
  int mesh_resolution = 64;   ///< truth mesh: shape_mesh(star, n), 12 n^2 triangles
  int demo_planes = 10;       ///< planes of the demo session (about 1.5 contours each)
  int threads = 2;            ///< worker threads for the volume (1 or more); the result does not depend on it

  /// The preset these options started from (apply_difficulty); recorded in
  /// the metadata, which then also holds what core/synthetic/phantom_visibility.h
  /// needs. None: today's defaults, and the metadata as it always was.
  std::optional<PhantomDifficulty> difficulty;
};

/// Sets the fields a preset decides (the invisible parts, speckle and
/// contrast; not seed, spacing, centre, mesh resolution, demo planes or
/// threads) and options.difficulty. Apply it first, then the options given
/// explicitly, so that these override the preset. The values are listed in
/// phantom_options.cpp and docs/validation.md.
void apply_difficulty(PhantomOptions& options, PhantomDifficulty difficulty);
/// "easy", "clinical", "hard".
const char* difficulty_name(PhantomDifficulty difficulty);
/// The preset of a name (as difficulty_name, exact); none for anything else.
std::optional<PhantomDifficulty> parse_difficulty(const std::string& name);

/// Throws std::invalid_argument ("phantom: ...") for spacing outside [0.1,
/// 2] mm, threads < 1 or another option out of its range (each field's
/// comment and the checks in phantom_options.cpp).
void check_phantom_options(const PhantomOptions& options);

}  // namespace trusmesh
