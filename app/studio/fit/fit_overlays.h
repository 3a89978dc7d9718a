// app/studio/fit/fit_overlays.h — the fitted surface in the views (no Qt):
//   SurfaceView3D: the surface in the 3D view, plain or coloured by its
//     support map (mm to the nearest contour point) with a colour bar in mm;
//   SurfaceCut2D:  where the surface cuts the current slice, a thin outline
//     in its own colour in the 2D view (plane mm, just behind the contours);
//   ConflictMark:  a fit conflict's down-weighted stretch of a contour, a
//     dashed red line in the 3D view and, while it lies on the slice, in the
//     2D view (in front of the contours).
// Each adds its actors to a view's renderer; the view renders them.
#pragma once

#include "app/studio/views/vtk_helpers.h"
#include "core/synthetic/shapes.h"
#include "core/geometry/slice_plane.h"
#include "vspring/mesh.h"

#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <memory>
#include <vector>

class vtkActor;
class vtkLookupTable;
class vtkPolyData;
class vtkRenderer;
class vtkScalarBarActor;

namespace trusmesh::studio {

/// The colour of the surface's cut in the 2D view (magenta: no contour,
/// crosshair or grey value has it).
inline constexpr Rgb kSurfaceCutColor{1.0, 0.2, 1.0};
/// The colour of the surface in 3D when not coloured by support.
inline constexpr Rgb kSurfaceColor{0.93, 0.72, 0.62};
/// The support map's colour range, mm (0: on a contour; beyond: clamped).
inline constexpr double kSupportRangeMm = 10.0;
/// The colour of a conflict's mark (red: in the 2D view no contour, outline
/// or grey value has it).
inline constexpr Rgb kConflictColor{1.0, 0.08, 0.08};
/// A conflict mark's dashes and gaps, mm along the stretch.
inline constexpr double kConflictDashMm = 2.0;
inline constexpr double kConflictGapMm = 1.2;

/// Splits an open polyline into dashes by arc length: pieces `dash_mm` long
/// separated by gaps of `gap_mm`, the first starting at the first point (the
/// last may be shorter). Fewer than 2 points, or a length of 0: no dashes.
std::vector<std::vector<Eigen::Vector3d>> dash_polyline(const std::vector<Eigen::Vector3d>& points, double dash_mm,
                                                        double gap_mm);

class SurfaceView3D {
 public:
  explicit SurfaceView3D(vtkRenderer* renderer);
  ~SurfaceView3D();
  /// Shows `mesh` (world mm) with per-vertex `support` (mm; may be empty);
  /// null clears.
  void setMesh(const vspring::QuadMesh* mesh, const std::vector<double>& support);
  void setVisible(bool on);
  void setOpacity(double opacity);
  void setSupportColoring(bool on);
  bool visible() const { return visible_; }
  bool supportColoring() const { return support_coloring_; }
  double opacity() const { return opacity_; }
  vtkActor* actor() const { return actor_; }
  vtkScalarBarActor* colorBar() const { return bar_; }
  vtkPolyData* polyData() const { return pd_; }

 private:
  void sync();
  vtkNew<vtkPolyData> pd_;
  vtkNew<vtkActor> actor_;
  vtkNew<vtkLookupTable> lut_;
  vtkNew<vtkScalarBarActor> bar_;
  bool has_mesh_ = false, has_support_ = false;
  bool visible_ = true, support_coloring_ = true;
  double opacity_ = 0.6;
};

class SurfaceCut2D {
 public:
  explicit SurfaceCut2D(vtkRenderer* renderer);
  ~SurfaceCut2D();
  /// The surface to cut (null: nothing to draw).
  void setSlicer(std::shared_ptr<const MeshSlicer> slicer);
  /// Recomputes the outline for `plane` (call when the plane or the surface changes).
  void update(const SlicePlane& plane);
  void setVisible(bool on);
  bool visible() const { return visible_; }
  /// The loops of the last update (world mm), longest first.
  const std::vector<vspring::Points>& loops() const { return loops_; }
  vtkActor* actor() const { return actor_; }

 private:
  std::shared_ptr<const MeshSlicer> slicer_;
  std::vector<vspring::Points> loops_;
  vtkNew<vtkPolyData> pd_;
  vtkNew<vtkActor> actor_;
  bool visible_ = true;
};

/// The stretch of a contour that a fit conflict down-weights
/// (vspring::Conflict::first_point..last_point), marked by a dashed red line
/// thicker than a contour: in the 3D view (world mm, with a faint copy on the
/// view's overlay layer so that it shows through the surface and the slice)
/// and in the 2D view while the stretch lies on the slice.
class ConflictMark {
 public:
  /// `slice`: the 2D view's renderer (plane mm); `volume`, `volume_overlay`:
  /// the 3D view's renderer and its overlay layer (may be null).
  ConflictMark(vtkRenderer* slice, vtkRenderer* volume, vtkRenderer* volume_overlay);
  ~ConflictMark();
  /// The stretch to mark (world mm, in drawing order); fewer than 2 points clears.
  void setStretch(std::vector<Eigen::Vector3d> stretch);
  void clear() { setStretch({}); }
  /// Redraws the 2D mark for `plane`: shown when every point of the stretch
  /// is within `tol_mm` of it (as the contour itself is drawn), else hidden.
  void update(const SlicePlane& plane, double tol_mm);
  bool empty() const { return stretch_.empty(); }
  const std::vector<Eigen::Vector3d>& stretch() const { return stretch_; }
  /// Whether the 2D view shows the mark (after the last update()).
  bool visible2D() const { return on_slice_; }
  vtkActor* actor2D() const { return actor2d_; }
  vtkActor* actor3D() const { return actor3d_; }
  vtkPolyData* polyData3D() const { return pd3d_; }

 private:
  std::vector<Eigen::Vector3d> stretch_;
  bool on_slice_ = false;
  vtkNew<vtkPolyData> pd2d_, pd3d_;
  vtkNew<vtkActor> actor2d_, actor3d_, ghost3d_;
};

}  // namespace trusmesh::studio
