#include "app/studio/fit/fit_overlays.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

namespace trusmesh::studio {

namespace {
constexpr double kCutZ = 0.45;       // in front of the slice image (z = 0), behind the contours (0.5)
constexpr double kConflictZ = 0.55;  // in front of the contours

void setup_mark(vtkActor* actor, vtkPolyData* pd, double width, double opacity) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd);
  mapper->ScalarVisibilityOff();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(kConflictColor[0], kConflictColor[1], kConflictColor[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->SetOpacity(opacity);
  actor->GetProperty()->SetLighting(false);
  actor->PickableOff();
  actor->SetVisibility(false);
}

std::vector<Polyline> dashes_of(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Polyline> lines;
  for (auto& d : dash_polyline(points, kConflictDashMm, kConflictGapMm)) {
    Polyline l;
    l.points = std::move(d);
    l.color = kConflictColor;
    lines.push_back(std::move(l));
  }
  return lines;
}
}  // namespace

std::vector<std::vector<Eigen::Vector3d>> dash_polyline(const std::vector<Eigen::Vector3d>& points, double dash_mm,
                                                        double gap_mm) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  if (points.size() < 2 || !(dash_mm > 0) || !(gap_mm >= 0)) return out;
  double s = 0;  // arc length at points[i]
  std::vector<Eigen::Vector3d> dash{points.front()};
  bool in_dash = true;
  double next = dash_mm;  // arc length where the current dash (or gap) ends
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector3d a = points[i - 1], b = points[i];
    const double len = (b - a).norm();
    if (len <= 0) continue;
    const double end = s + len;
    while (next <= end) {  // a dash or gap boundary inside this segment
      const Eigen::Vector3d p = a + (next - s) / len * (b - a);
      if (in_dash) {
        dash.push_back(p);
        out.push_back(std::move(dash));
        dash.clear();
        next += gap_mm;
      } else {
        dash = {p};
        next += dash_mm;
      }
      in_dash = !in_dash;
    }
    if (in_dash) dash.push_back(b);
    s = end;
  }
  if (in_dash && dash.size() >= 2) out.push_back(std::move(dash));
  if (s <= 0) out.clear();
  return out;
}

// ---- 3D surface ---------------------------------------------------------------

SurfaceView3D::SurfaceView3D(vtkRenderer* renderer) {
  // Support colours: blue (on a contour) -> pale yellow (kUnsupportedMm, half
  // the range) -> red (kSupportRangeMm and beyond: guessed).
  vtkNew<vtkColorTransferFunction> ctf;
  ctf->AddRGBPoint(0.0, 0.17, 0.45, 0.95);
  ctf->AddRGBPoint(0.25, 0.35, 0.80, 0.95);
  ctf->AddRGBPoint(0.5, 0.98, 0.95, 0.65);
  ctf->AddRGBPoint(0.75, 0.98, 0.55, 0.25);
  ctf->AddRGBPoint(1.0, 0.85, 0.12, 0.12);
  lut_->SetNumberOfTableValues(256);
  lut_->SetRange(0, kSupportRangeMm);
  for (int i = 0; i < 256; ++i) {
    double rgb[3];
    ctf->GetColor(i / 255.0, rgb);
    lut_->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  lut_->UseAboveRangeColorOn();
  lut_->SetAboveRangeColor(0.85, 0.12, 0.12, 1.0);
  lut_->Build();

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd_);
  mapper->SetLookupTable(lut_);
  mapper->SetScalarModeToUsePointData();
  mapper->UseLookupTableScalarRangeOn();
  mapper->SetColorModeToMapScalars();
  actor_->SetMapper(mapper);
  actor_->GetProperty()->SetColor(kSurfaceColor[0], kSurfaceColor[1], kSurfaceColor[2]);
  actor_->GetProperty()->SetInterpolationToPhong();
  actor_->GetProperty()->SetSpecular(0.15);
  actor_->GetProperty()->SetSpecularPower(20);
  actor_->PickableOff();
  actor_->SetVisibility(false);
  renderer->AddActor(actor_);

  bar_->SetLookupTable(lut_);
  bar_->SetTitle("support mm");
  bar_->SetNumberOfLabels(6);
  bar_->SetLabelFormat("%.0f");
  bar_->SetOrientationToVertical();
  bar_->SetPosition(0.86, 0.1);
  bar_->SetWidth(0.1);
  bar_->SetHeight(0.55);
  bar_->SetMaximumWidthInPixels(90);
  bar_->SetBarRatio(0.3);
  bar_->GetTitleTextProperty()->SetFontSize(12);
  bar_->GetTitleTextProperty()->ItalicOff();
  bar_->GetTitleTextProperty()->BoldOff();
  bar_->GetLabelTextProperty()->SetFontSize(11);
  bar_->GetLabelTextProperty()->ItalicOff();
  bar_->AnnotationTextScalingOff();
  bar_->UnconstrainedFontSizeOn();
  bar_->SetVisibility(false);
  bar_->PickableOff();
  renderer->AddActor2D(bar_);
  sync();
}

SurfaceView3D::~SurfaceView3D() = default;

void SurfaceView3D::setMesh(const vspring::QuadMesh* mesh, const std::vector<double>& support) {
  has_mesh_ = mesh && mesh->V.rows() > 0 && mesh->F.rows() > 0;
  has_support_ = has_mesh_ && support.size() == static_cast<size_t>(mesh->V.rows());
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkFloatArray> normals;
  vtkNew<vtkDoubleArray> scalars;
  normals->SetNumberOfComponents(3);
  normals->SetName("Normals");
  scalars->SetName("support_mm");
  if (has_mesh_) {
    const vspring::Points N = vspring::vertex_normals(*mesh);
    points->SetNumberOfPoints(mesh->V.rows());
    normals->SetNumberOfTuples(mesh->V.rows());
    for (Eigen::Index i = 0; i < mesh->V.rows(); ++i) {
      points->SetPoint(i, mesh->V(i, 0), mesh->V(i, 1), mesh->V(i, 2));
      normals->SetTuple3(i, N(i, 0), N(i, 1), N(i, 2));
    }
    polys->AllocateExact(mesh->F.rows(), 4 * mesh->F.rows());
    for (Eigen::Index f = 0; f < mesh->F.rows(); ++f) {
      const vtkIdType q[4] = {mesh->F(f, 0), mesh->F(f, 1), mesh->F(f, 2), mesh->F(f, 3)};
      polys->InsertNextCell(4, q);
    }
    if (has_support_) {
      scalars->SetNumberOfTuples(mesh->V.rows());
      for (Eigen::Index i = 0; i < mesh->V.rows(); ++i) scalars->SetValue(i, support[static_cast<size_t>(i)]);
    }
  }
  pd_->Initialize();
  pd_->SetPoints(points);
  pd_->SetPolys(polys);
  pd_->GetPointData()->SetNormals(normals);
  if (has_support_) pd_->GetPointData()->SetScalars(scalars);
  pd_->Modified();
  sync();
}

void SurfaceView3D::setVisible(bool on) {
  visible_ = on;
  sync();
}

void SurfaceView3D::setOpacity(double opacity) {
  opacity_ = std::clamp(opacity, 0.0, 1.0);
  sync();
}

void SurfaceView3D::setSupportColoring(bool on) {
  support_coloring_ = on;
  sync();
}

void SurfaceView3D::sync() {
  const bool show = visible_ && has_mesh_;
  actor_->SetVisibility(show);
  actor_->GetProperty()->SetOpacity(opacity_);
  const bool colored = support_coloring_ && has_support_;
  actor_->GetMapper()->SetScalarVisibility(colored);
  bar_->SetVisibility(show && colored);
}

// ---- 2D outline -----------------------------------------------------------------

SurfaceCut2D::SurfaceCut2D(vtkRenderer* renderer) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd_);
  mapper->ScalarVisibilityOff();
  actor_->SetMapper(mapper);
  actor_->GetProperty()->SetColor(kSurfaceCutColor[0], kSurfaceCutColor[1], kSurfaceCutColor[2]);
  actor_->GetProperty()->SetLineWidth(1.5f);
  actor_->GetProperty()->SetLighting(false);
  actor_->PickableOff();
  renderer->AddActor(actor_);
}

SurfaceCut2D::~SurfaceCut2D() = default;

void SurfaceCut2D::setSlicer(std::shared_ptr<const MeshSlicer> slicer) { slicer_ = std::move(slicer); }

void SurfaceCut2D::update(const SlicePlane& plane) {
  loops_.clear();
  if (slicer_) {
    try {
      loops_ = slicer_->loops(plane.plane());
    } catch (const std::exception&) {
      loops_.clear();
    }
  }
  std::vector<Polyline> lines;
  for (const auto& loop : loops_) {
    Polyline l;
    l.closed = true;
    l.color = kSurfaceCutColor;
    for (Eigen::Index i = 0; i < loop.rows(); ++i) {
      const Eigen::Vector2d uv = plane.to_plane(loop.row(i).transpose());
      l.points.emplace_back(uv.x(), uv.y(), kCutZ);
    }
    lines.push_back(std::move(l));
  }
  set_polylines(pd_, lines);
  actor_->SetVisibility(visible_ && !lines.empty());
}

void SurfaceCut2D::setVisible(bool on) {
  visible_ = on;
  actor_->SetVisibility(visible_ && !loops_.empty());
}

// ---- conflict mark ----------------------------------------------------------------

ConflictMark::ConflictMark(vtkRenderer* slice, vtkRenderer* volume, vtkRenderer* volume_overlay) {
  setup_mark(actor2d_, pd2d_, 5, 1.0);
  setup_mark(actor3d_, pd3d_, 5, 1.0);
  setup_mark(ghost3d_, pd3d_, 4, 0.45);
  if (slice) slice->AddActor(actor2d_);
  if (volume) volume->AddActor(actor3d_);
  if (volume_overlay) volume_overlay->AddActor(ghost3d_);
}

ConflictMark::~ConflictMark() = default;

void ConflictMark::setStretch(std::vector<Eigen::Vector3d> stretch) {
  stretch_ = stretch.size() >= 2 ? std::move(stretch) : std::vector<Eigen::Vector3d>{};
  set_polylines(pd3d_, dashes_of(stretch_));
  actor3d_->SetVisibility(!stretch_.empty());
  ghost3d_->SetVisibility(!stretch_.empty());
  if (stretch_.empty()) {
    on_slice_ = false;
    set_polylines(pd2d_, {});
    actor2d_->SetVisibility(false);
  }
}

void ConflictMark::update(const SlicePlane& plane, double tol_mm) {
  on_slice_ = !stretch_.empty();
  for (const auto& p : stretch_)
    if (std::abs(plane.distance(p)) > tol_mm) {
      on_slice_ = false;
      break;
    }
  std::vector<Eigen::Vector3d> uv;
  if (on_slice_)
    for (const auto& p : stretch_) {
      const Eigen::Vector2d q = plane.to_plane(p);
      uv.emplace_back(q.x(), q.y(), kConflictZ);
    }
  set_polylines(pd2d_, dashes_of(uv));
  actor2d_->SetVisibility(on_slice_);
}

}  // namespace trusmesh::studio
