// io/iso_surface.cpp — level sets of gridded fields through VTK.
#include "io/iso_surface.h"

#include <vtkCellArray.h>
#include <vtkCleanPolyData.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataConnectivityFilter.h>
#include <vtkTriangleFilter.h>

#include <Eigen/Core>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace trusmesh::io {

vspring::TriMesh iso_surface(const VoxelGrid& grid, const std::vector<float>& values, double level) {
  if (grid.size[0] < 2 || grid.size[1] < 2 || grid.size[2] < 2)
    throw std::invalid_argument("iso_surface: the grid needs at least 2 points along each axis");
  if (static_cast<long>(values.size()) != grid.count()) throw std::invalid_argument("iso_surface: values do not match the grid");
  vtkNew<vtkImageData> image;
  image->SetDimensions(grid.size[0], grid.size[1], grid.size[2]);
  image->SetOrigin(0, 0, 0);
  image->SetSpacing(1, 1, 1);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("field");
  scalars->SetNumberOfTuples(grid.count());
  std::copy(values.begin(), values.end(), scalars->GetPointer(0));
  image->GetPointData()->SetScalars(scalars);

  vtkNew<vtkFlyingEdges3D> iso;
  iso->SetInputData(image);
  iso->SetValue(0, level);
  iso->ComputeNormalsOff();
  iso->ComputeGradientsOff();
  iso->ComputeScalarsOff();
  vtkNew<vtkPolyDataConnectivityFilter> largest;
  largest->SetInputConnection(iso->GetOutputPort());
  largest->SetExtractionModeToLargestRegion();
  vtkNew<vtkCleanPolyData> clean;
  clean->SetInputConnection(largest->GetOutputPort());
  clean->PointMergingOn();
  clean->SetTolerance(0.0);
  clean->ConvertLinesToPointsOff();
  clean->ConvertPolysToLinesOff();
  clean->ConvertStripsToPolysOff();
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputConnection(clean->GetOutputPort());
  tri->PassVertsOff();
  tri->PassLinesOff();
  tri->Update();
  vtkPolyData* poly = tri->GetOutput();
  if (poly->GetNumberOfPolys() == 0) throw std::invalid_argument("iso_surface: no surface at this level");

  const Eigen::Matrix3d M = grid.direction * grid.spacing.asDiagonal();  // index -> world offset
  std::vector<int> remap(static_cast<size_t>(poly->GetNumberOfPoints()), -1);
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(static_cast<size_t>(poly->GetNumberOfPolys()));
  vtkCellArray* polys = poly->GetPolys();
  vtkNew<vtkIdList> ids;
  polys->InitTraversal();
  while (polys->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    const vtkIdType a = ids->GetId(0), b = ids->GetId(1), c = ids->GetId(2);
    if (a == b || b == c || a == c) continue;
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      const vtkIdType id = ids->GetId(k);
      int& r = remap[static_cast<size_t>(id)];
      if (r < 0) {
        double q[3];
        poly->GetPoint(id, q);
        r = static_cast<int>(verts.size());
        verts.push_back(grid.origin + M * Eigen::Vector3d(q[0], q[1], q[2]));
      }
      f(k) = r;
    }
    faces.push_back(f);
  }
  if (faces.empty()) throw std::invalid_argument("iso_surface: no surface at this level");
  vspring::TriMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) mesh.F.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
  double v6 = 0;
  const Eigen::RowVector3d c = mesh.V.colwise().mean();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = (mesh.V.row(mesh.F(f, 0)) - c).transpose(), b = (mesh.V.row(mesh.F(f, 1)) - c).transpose(),
                          d = (mesh.V.row(mesh.F(f, 2)) - c).transpose();
    v6 += a.dot(b.cross(d));
  }
  if (v6 < 0) mesh.F.col(1).swap(mesh.F.col(2));
  return mesh;
}

vspring::TriMesh rbf_surface(const std::vector<Contour>& contours, const RbfOptions& options) {
  const RbfField field = fit_rbf(contours, options);
  const SampledField s = sample_rbf_on_grid(field, options);
  return iso_surface(s.grid, s.values, 0.0);
}

}  // namespace trusmesh::io
