// core/synthetic/shapes.h — analytic ground-truth shapes and contours cut from them
// (the seed's Case Study 2 sampling). World mm.
#pragma once

#include "core/geometry/mesh_slicer.h"  // MeshSlicer, cut_loop: the cuts sample_contours makes
#include "core/session/session.h"
#include "vspring/deform.h"
#include "vspring/mesh.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <vector>

namespace trusmesh {

/// A closed, star-shaped (about `center`) analytic shape: its boundary along
/// the unit direction d from center is at center + radius(d) * d.
struct StarShape {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world mm
  std::function<double(const Eigen::Vector3d& unit_direction)> radius;  ///< mm, > 0, smooth

  /// The boundary point in the unit direction d (normalised here), world mm.
  Eigen::Vector3d boundary_point(const Eigen::Vector3d& direction) const;
  /// Signed radial distance of p (world mm) to the boundary, mm: |p - center|
  /// minus radius along (p - center); > 0 outside. Not the Euclidean distance
  /// to the surface, but within a factor 1/cos(angle between the ray and the
  /// surface normal) of it (equal on a sphere).
  double radial_distance(const Eigen::Vector3d& p) const;
};

/// Ellipsoid with semi-axes (a, b, c) mm along the columns of `rotation`
/// (the world axes by default), centred at `center` (world mm).
StarShape ellipsoid_shape(const Eigen::Vector3d& center, const Eigen::Vector3d& semi_axes,
                          const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());

/// A prostate-like shape in world LPS mm (+x left, +y posterior, +z
/// superior), about 45 (left-right, x) x 35 (anterior-posterior, y) x 30
/// (cranio-caudal, z) mm overall and about 25 mL: an ellipsoid-like gland
/// with a flattened posterior face (the +y side, towards the rectum and the
/// TRUS probe), a taper towards the apex (the inferior, z < 0 end; the base
/// is at z > 0), a slight left-right asymmetry (the left, x > 0, side a
/// little fuller) and a mild median-lobe bulge at the base. Smooth (C^2 or
/// better) and star-shaped about `center`; its radius is found by a 1-D root
/// search along each ray (to ~1e-12 mm). Deterministic.
StarShape prostate_like_shape(const Eigen::Vector3d& center = Eigen::Vector3d::Zero());

/// A dense watertight triangle mesh of the shape, world mm: the unit quad
/// sphere vspring::quad_sphere(n) (6 n^2 quads), each vertex d mapped to
/// center + radius(d) * d, each quad split along its shorter diagonal.
/// Outward, Euler 2, 6 n^2 + 2 vertices, 12 n^2 triangles. Vertices lie on the
/// analytic surface; faces are chords of it (inside by about h^2 / 8R, h the
/// edge length, R the local radius of curvature).
vspring::TriMesh shape_mesh(const StarShape& shape, int n = 48);

/// Sampling schemes of the seed (Sec. 3.2).
enum class Scheme {
  ParallelFull = 1,   ///< full closed contours on parallel planes (normal = world x: the seed's yz planes)
  ObliqueFull = 2,    ///< full contours on random oblique planes
  ObliquePartial = 3, ///< one or two arcs of 25–60 % of a loop on random oblique planes
};

/// How sample_contours displaces the points (the user's hand).
enum class NoiseKind {
  White,  ///< independent in-plane Gaussian noise on every point
  Hand,   ///< a smooth offset along the contour's in-plane normal, correlated along the arc, plus a per-contour offset
};

struct SampleOptions {
  Scheme scheme = Scheme::ObliquePartial;
  int count = 20;             ///< number of planes (scheme 3: planes, each 1–2 arcs)
  unsigned seed = 1;          ///< random seed; same seed -> same contours
  double noise_mm = 0.0;      ///< noise sigma (mm): per in-plane axis (White), of the offset across the boundary (Hand)
  NoiseKind noise_kind = NoiseKind::White;
  double noise_corr_mm = 5.0; ///< Hand: correlation length of the offset along the arc (mm)
  double spacing_mm = 0.5;    ///< point spacing along each contour
  double min_arc_fraction = 0.25;  ///< scheme 3: shortest arc, fraction of loop length
  double max_arc_fraction = 0.60;  ///< scheme 3: longest arc
};

/// Contours cut from a closed truth mesh (world mm) by the chosen scheme.
///
/// - Scheme 1: `count` planes with normal (1, 0, 0) at x evenly spaced over
///   the central 70 % of the mesh's x extent (both ends of that range
///   included; one plane: the middle), origin (x, centroid y, centroid z).
/// - Scheme 2: `count` planes with a random unit normal (uniform on the
///   sphere) and an offset along it uniform within +-35 % of the mesh's
///   extent along that normal about the middle of that extent; the stored
///   origin is the vertex centroid projected onto the plane. A plane whose
///   loop is shorter than 4 spacings is redrawn.
/// - Scheme 3: the same planes as scheme 2 with the same seed; on each, one
///   or two arcs (50/50), each of length uniform in [min_arc_fraction,
///   max_arc_fraction] of the loop length at a random start, disjoint (with a
///   gap of at least 5 % of the loop) when two. count to 2 count contours.
///
/// Each contour is resampled along the cut polyline to an even spacing close
/// to spacing_mm (closed: round(L / spacing) points; open: end points kept),
/// so without noise every point lies on the mesh and on its plane. White
/// noise is a Gaussian 3-vector (sigma noise_mm per axis) projected onto the
/// plane. Hand noise moves every point along the contour's in-plane normal
/// (plane normal x tangent) by o(s) = a + g(s): a per-contour offset a ~
/// N(0, noise_mm^2 / 2) plus a stationary Gaussian process g of variance
/// noise_mm^2 / 2 and squared-exponential correlation exp(-ds^2 / 2 l^2),
/// l = noise_corr_mm, along the arc length s (32 random Fourier features), so
/// the offset across the boundary has standard deviation noise_mm. Both are
/// drawn from their own random stream (the planes and arcs do not depend on
/// the noise). Every contour carries its plane (unit normal); ids 1..N in
/// order; schemes 1 and 2 give closed contours, scheme 3 open ones.
/// Deterministic for a given seed and standard library (std::mt19937 with
/// std distributions). Throws std::invalid_argument for count < 1,
/// spacing_mm <= 0, noise_mm < 0, noise_corr_mm <= 0, or arc fractions outside
/// 0 < min <= max < 1.
std::vector<Contour> sample_contours(const vspring::TriMesh& truth, const SampleOptions& options);

/// The studio's demo session: prostate_like_shape centred at world (10, -20,
/// 35) mm, cut by 9 planes of mixed orientation (4 near-transverse, 3
/// near-sagittal fanned about the cranio-caudal axis, 2 random oblique)
/// within the central 60 % of the gland, giving 15 partial contours ("drawn
/// where the boundary is visible"): two arcs on six planes and one on three,
/// each 25–60 % of its loop, spacing 1 mm, no noise. Every contour has its
/// plane, ids 1..15, closed = false. No image, display or fit settings
/// (has_fit false). Deterministic for a given seed.
Session demo_session(unsigned seed = 7);

/// The demo session's true surface: prostate_like_shape centred at world
/// (10, -20, 35) mm, meshed at resolution n (shape_mesh).
vspring::TriMesh demo_truth_mesh(int n = 64);

}  // namespace trusmesh
