// app/studio/fit_overlays.h — the fitted surface in the views (no Qt):
//   SurfaceView3D: the surface in the 3D view, plain or coloured by its
//     support map (mm to the nearest contour point) with a colour bar in mm;
//   SurfaceCut2D:  where the surface cuts the current slice, a thin outline
//     in its own colour in the 2D view (plane mm, just behind the contours).
// Each adds its actors to a view's renderer; the view renders them.
#pragma once

#include "app/studio/vtk_helpers.h"
#include "core/shapes.h"
#include "core/slice_plane.h"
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

}  // namespace trusmesh::studio
