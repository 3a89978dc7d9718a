#include "app/studio/views/vtk_helpers.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>

namespace trusmesh::studio {

namespace {
void push_rgb(vtkUnsignedCharArray* a, const Rgb& c) {
  const unsigned char v[3] = {static_cast<unsigned char>(255 * c[0] + 0.5), static_cast<unsigned char>(255 * c[1] + 0.5),
                              static_cast<unsigned char>(255 * c[2] + 0.5)};
  a->InsertNextTypedTuple(v);
}
}  // namespace

void set_polylines(vtkPolyData* pd, const std::vector<Polyline>& lines) {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> cells;
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(3);
  colors->SetName("colors");
  for (const Polyline& l : lines) {
    if (l.points.size() < 2) continue;
    const vtkIdType first = pts->GetNumberOfPoints();
    for (const auto& p : l.points) pts->InsertNextPoint(p.x(), p.y(), p.z());
    const vtkIdType n = static_cast<vtkIdType>(l.points.size());
    const bool loop = l.closed && n > 2;
    cells->InsertNextCell(n + (loop ? 1 : 0));
    for (vtkIdType i = 0; i < n; ++i) cells->InsertCellPoint(first + i);
    if (loop) cells->InsertCellPoint(first);
    push_rgb(colors, l.color);
  }
  pd->Initialize();
  pd->SetPoints(pts);
  pd->SetLines(cells);
  pd->GetCellData()->SetScalars(colors);
  pd->Modified();
}

void set_points(vtkPolyData* pd, const std::vector<Eigen::Vector3d>& points, const std::vector<Rgb>& colors) {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("colors");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const vtkIdType id = pts->InsertNextPoint(points[i].x(), points[i].y(), points[i].z());
    verts->InsertNextCell(1, &id);
    push_rgb(rgb, i < colors.size() ? colors[i] : Rgb{1, 1, 1});
  }
  pd->Initialize();
  pd->SetPoints(pts);
  pd->SetVerts(verts);
  pd->GetPointData()->SetScalars(rgb);
  pd->Modified();
}

void set_matrix(vtkMatrix4x4* m, const Eigen::Matrix4d& e) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m->SetElement(r, c, e(r, c));
  m->Modified();
}

}  // namespace trusmesh::studio
