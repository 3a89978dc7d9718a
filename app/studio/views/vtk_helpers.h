// app/studio/views/vtk_helpers.h — small builders of VTK poly data for the views'
// overlays (no Qt).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

class vtkPolyData;
class vtkMatrix4x4;

namespace trusmesh::studio {

using Rgb = std::array<double, 3>;

/// One polyline of an overlay, its points in the renderer's coordinates.
struct Polyline {
  std::vector<Eigen::Vector3d> points;
  bool closed = false;
  Rgb color{1, 1, 1};
};

/// Replaces `pd` by the given polylines (one line cell each, RGB cell colours).
void set_polylines(vtkPolyData* pd, const std::vector<Polyline>& lines);

/// Replaces `pd` by points (one vertex cell each, RGB point colours).
void set_points(vtkPolyData* pd, const std::vector<Eigen::Vector3d>& points, const std::vector<Rgb>& colors);

/// Copies an Eigen 4x4 into a vtkMatrix4x4.
void set_matrix(vtkMatrix4x4* m, const Eigen::Matrix4d& e);

}  // namespace trusmesh::studio
