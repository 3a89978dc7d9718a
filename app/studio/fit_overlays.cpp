#include "app/studio/fit_overlays.h"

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

namespace trusmesh::studio {

namespace {
constexpr double kCutZ = 0.45;  // in front of the slice image (z = 0), behind the contours (0.5)
}  // namespace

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

}  // namespace trusmesh::studio
