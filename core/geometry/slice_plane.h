// core/geometry/slice_plane.h — the oblique slice plane the studio shows, a grid of
// sample points on it (SliceGrid: the pixels of a slice image), and the
// geometry that ties its 2D coordinates to the world and to a volume's index
// space. No Qt, no VTK: everything here is testable headless.
//
// Frames:
//   world  — the image's physical space, LPS, mm (core/geometry/volume.h)
//   plane  — 2D (u, v) in mm on the plane: world = origin + u*e1 + v*e2;
//            e1 points right on the screen, e2 up, normal = e1 x e2 points
//            towards the viewer
//   index  — a volume's continuous voxel index (i, j, k)
#pragma once

#include "core/geometry/plane.h"
#include "core/geometry/voxel_grid.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace trusmesh {

/// An oriented slice plane: a point (the pivot of tilts, shown as the
/// crosshair) and an orthonormal right-handed in-plane frame. The state is
/// (origin, normal, in-plane rotation); e1/e2 carry the rotation.
class SlicePlane {
 public:
  /// The plane z = 0 seen from +z: e1 = +x, e2 = +y.
  SlicePlane() = default;
  /// From a point and two in-plane directions (world). `e1` is normalised,
  /// `e2` made orthogonal to it (Gram–Schmidt). Throws std::invalid_argument
  /// if they are (nearly) parallel or zero.
  SlicePlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2);
  /// A session Plane (origin, normal) with e1 chosen as `preferred_e1`
  /// projected into the plane (minimal in-plane rotation); if that is
  /// degenerate, the canonical e1 of the normal (canonical_e1()).
  static SlicePlane from_plane(const Plane& plane, const Eigen::Vector3d& preferred_e1 = Eigen::Vector3d::UnitX());

  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Vector3d& e1() const { return e1_; }
  const Eigen::Vector3d& e2() const { return e2_; }
  Eigen::Vector3d normal() const { return e1_.cross(e2_); }
  /// As stored in a session: origin and unit normal.
  Plane plane() const { return Plane{origin_, normal()}; }

  /// World point (mm) of plane coordinates (u, v) (mm).
  Eigen::Vector3d to_world(const Eigen::Vector2d& uv) const { return origin_ + uv.x() * e1_ + uv.y() * e2_; }
  /// Plane coordinates (mm) of the orthogonal projection of a world point.
  Eigen::Vector2d to_plane(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin_;
    return {d.dot(e1_), d.dot(e2_)};
  }
  /// Signed distance (mm) of a world point from the plane, positive on the normal's side.
  double distance(const Eigen::Vector3d& p) const { return (p - origin_).dot(normal()); }

  /// Moves the plane along its normal by `mm` (positive: towards the viewer).
  void translate_along_normal(double mm) { origin_ += mm * normal(); }
  /// Moves the origin within the plane by (du, dv) mm.
  void slide(const Eigen::Vector2d& duv) { origin_ += duv.x() * e1_ + duv.y() * e2_; }
  /// Moves the origin to a world point (keeps the orientation).
  void set_origin(const Eigen::Vector3d& p) { origin_ = p; }
  /// Tilts about the origin: `about_vertical` radians about e2 (the view's
  /// vertical axis), then `about_horizontal` radians about e1 (its
  /// horizontal axis), both taken before the tilt.
  void tilt(double about_vertical, double about_horizontal);
  /// Rotates e1/e2 within the plane by `radians` (counter-clockwise on screen).
  void rotate_in_plane(double radians);
  /// Applies a rotation (world) to the frame about the origin.
  void rotate(const Eigen::Matrix3d& r);
  /// The angle (radians, (-pi, pi]) of e1 from canonical_e1(normal()),
  /// counter-clockwise about the normal: the in-plane rotation.
  double in_plane_rotation() const;
  /// The 4x4 matrix taking plane coordinates (u, v, w, 1) to world (w along the normal).
  Eigen::Matrix4d plane_to_world() const;

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e2_ = Eigen::Vector3d::UnitY();
};

/// A regular grid of sample points on the plane: pixel (i, j) has its centre
/// at origin + spacing * (i, j) (plane mm); j = 0 is the bottom row.
struct SliceGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< plane mm of pixel (0, 0)
  double spacing = 1;                                ///< mm per pixel (square pixels)
  int width = 1;                                     ///< pixels along u
  int height = 1;                                    ///< pixels along v
  Eigen::Vector2d point(int i, int j) const { return origin + spacing * Eigen::Vector2d(i, j); }
};

/// The reference in-plane direction for a normal: world +x projected into
/// the plane, or +y (then +z) when +x is (nearly) along the normal. Unit.
Eigen::Vector3d canonical_e1(const Eigen::Vector3d& normal);

/// The image's standard planes.
enum class Orientation { Axial, Sagittal, Coronal };

/// Name: "axial", "sagittal", "coronal".
const char* orientation_name(Orientation o);

/// The image's axial / sagittal / coronal plane through `through` (world):
/// spanned by the two index axes (direction matrix columns) closest to the
/// plane's anatomical screen axes, shown radiologically (LPS):
///   axial:    right = patient left (+x), up = anterior (-y), viewed from the feet
///   coronal:  right = patient left (+x), up = superior (+z), viewed from the front
///   sagittal: right = posterior (+y), up = superior (+z), viewed from the left
/// For an identity direction these are exactly the world planes.
SlicePlane image_plane(const VoxelGrid& grid, Orientation o, const Eigen::Vector3d& through);

/// World centre (mm) of the grid's voxel-centre box.
Eigen::Vector3d grid_center(const VoxelGrid& grid);

/// The studio's default view of a volume: its axial plane through its centre.
SlicePlane default_plane(const VoxelGrid& grid);

/// The distance (mm) along `normal` that moves a point by one voxel along the
/// index axis it crosses fastest: 1 / max_i |((D S)^-1 n)_i|. For a plane
/// perpendicular to an index axis that is that axis' spacing.
double voxel_step(const VoxelGrid& grid, const Eigen::Vector3d& normal);

/// The 4x4 matrix taking plane coordinates (u, v, w, 1) (mm) to the grid's
/// continuous index (i, j, k, 1): (D S)^-1 (plane_to_world - origin). Feed it
/// to a resampler that works in index space and the direction matrix,
/// spacing and origin are honoured exactly.
Eigen::Matrix4d plane_to_index(const VoxelGrid& grid, const SlicePlane& plane);

/// The 8 corners (world) of the box spanned by the voxel centres, index
/// order (i fastest): corner c has index ((c&1)? nx-1 : 0, (c&2)? ny-1 : 0, (c&4)? nz-1 : 0).
std::vector<Eigen::Vector3d> grid_corners(const VoxelGrid& grid);

/// Where the plane cuts the voxel-centre box: a convex polygon in plane
/// coordinates (mm), counter-clockwise; empty if the plane misses the box.
std::vector<Eigen::Vector2d> plane_box_intersection(const VoxelGrid& grid, const SlicePlane& plane);

/// Anatomical letters of a world direction (LPS): L/R for +-x, P/A for +-y,
/// S/I for +-z, the components of magnitude >= 0.3 in decreasing order
/// ("L", "LA", "SPL"). For the edges of the 2D view.
std::string orientation_label(const Eigen::Vector3d& direction);

/// Short text for a status bar or list: "axial", "sagittal", "coronal" when
/// the normal is within 0.5 degrees of the image's plane normal, else
/// "oblique", followed by the origin and normal, e.g.
/// "oblique  o=(1.0, -2.0, 3.5) n=(0.10, 0.00, 0.99)".
std::string describe_plane(const VoxelGrid* grid, const Plane& plane);

}  // namespace trusmesh
