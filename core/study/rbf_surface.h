// core/study/rbf_surface.h — the implicit-surface baseline of the validation
// study: a radial-basis-function interpolant through closed contours, of the
// kind MITK's surface interpolation uses (mitk::CreateDistanceImageFromSurface-
// Filter: on-contour points with value 0 and points offset along the in-plane
// normal by -d / +d with values -d / +d). This file solves for the
// interpolant (Eigen, dense) and samples it on a grid; the zero level set is
// extracted where VTK is available (io/iso_surface.h, io::rbf_surface).
// World mm throughout.
#pragma once

#include "core/session/session.h"
#include "core/geometry/voxel_grid.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace trusmesh {

/// The radial function phi(r).
enum class RbfKernel {
  Biharmonic,   ///< phi = r (MITK's choice; the 3D "thin-plate" spline)
  Triharmonic,  ///< phi = r^3
  ThinPlate,    ///< phi = r^2 log r (the 2D thin-plate spline used in 3D)
};

/// "biharmonic", "triharmonic", "thin-plate".
const char* rbf_kernel_name(RbfKernel k);

struct RbfOptions {
  RbfKernel kernel = RbfKernel::Triharmonic;
  double offset_mm = 1.0;         ///< d: inside/outside constraints at -d / +d along the in-plane normal
  int max_centres = 1500;         ///< on-contour + offset centres (3 per kept contour point)
  double min_separation_mm = 0.5; ///< kept contour points are at least this far apart
  double smoothing = 0.0;         ///< added to the kernel matrix diagonal (0 = interpolate exactly)
  double grid_mm = 1.0;           ///< iso-surface grid spacing
  double margin_fraction = 0.3;   ///< grid box beyond the contours' box on each side, fraction of its extent (+ 2 grid cells)
  int coarse_factor = 3;          ///< the field is evaluated on a grid this many times coarser first; fine values only near its sign changes
};

/// A fitted interpolant f: f < 0 inside, f > 0 outside, f = 0 on the
/// contours; about the signed distance (mm) near them.
class RbfField {
 public:
  double operator()(const Eigen::Vector3d& p) const;
  int centres() const { return static_cast<int>(weights_.size()); }
  int contour_points() const { return on_contour_; }   ///< kept contour points (a third of the centres)
  double separation_mm() const { return separation_; } ///< the spacing the contour points were thinned to
  RbfKernel kernel() const { return kernel_; }
  const Eigen::AlignedBox3d& contour_box() const { return box_; }  ///< of all input contour points, world mm

 private:
  friend RbfField fit_rbf(const std::vector<Contour>&, const RbfOptions&);
  RbfKernel kernel_ = RbfKernel::Triharmonic;
  Eigen::Vector3d shift_ = Eigen::Vector3d::Zero();  // centres are stored as (p - shift) / scale
  double scale_ = 1;
  Eigen::ArrayXd cx_, cy_, cz_, weights_;
  Eigen::Vector4d poly_ = Eigen::Vector4d::Zero();  // a0 + a . (p - shift) / scale
  Eigen::AlignedBox3d box_;
  int on_contour_ = 0;
  double separation_ = 0;
};

/// Fits the interpolant. Every contour must be closed (the in-plane normal's
/// side is decided by the loop's orientation about its plane normal: the
/// contour's plane if it has one, else the normal of its best-fit plane).
/// Contour points are thinned (greedy, in input order) to the smallest
/// spacing >= min_separation_mm that keeps at most max_centres / 3 of them.
/// Throws std::invalid_argument for an open contour ("the RBF baseline needs
/// closed contours"), fewer than 2 contours, a contour with fewer than 3
/// points or without area, bad options, or a singular system.
RbfField fit_rbf(const std::vector<Contour>& contours, const RbfOptions& options = {});

/// The field sampled on the iso-surface grid: axis-aligned, spacing
/// options.grid_mm, covering the contour box plus the margin. Evaluated
/// exactly on a grid options.coarse_factor times coarser and on every fine
/// point of a coarse cell next to (26-neighbourhood) one whose corners
/// change sign; elsewhere trilinear from the coarse values (right sign, not
/// the value). Border voxels are forced outside (> 0) so that the zero level
/// set is closed, and exact zeros are nudged to +1e-6 grid_mm.
struct SampledField {
  VoxelGrid grid;
  std::vector<float> values;  ///< grid.count(), i fastest
  long evaluated = 0;         ///< points where f was evaluated exactly
};
SampledField sample_rbf_on_grid(const RbfField& field, const RbfOptions& options = {});

}  // namespace trusmesh
