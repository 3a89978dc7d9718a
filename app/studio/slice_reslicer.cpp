#include "app/studio/slice_reslicer.h"

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkImageReslice.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>

#include <chrono>
#include <limits>

namespace trusmesh::studio {

vtkSmartPointer<vtkImageData> index_space_image(const Volume& volume) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(volume.grid.size[0], volume.grid.size[1], volume.grid.size[2]);
  image->SetOrigin(0, 0, 0);
  image->SetSpacing(1, 1, 1);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetNumberOfComponents(1);
  // save = 1: VTK never frees or writes the Volume's buffer.
  scalars->SetArray(const_cast<float*>(volume.data.data()), static_cast<vtkIdType>(volume.data.size()), 1);
  scalars->SetName("intensity");
  image->GetPointData()->SetScalars(scalars);
  return image;
}

SliceReslicer::SliceReslicer() {
  reslice_->SetInterpolationModeToLinear();
  reslice_->SetOutputDimensionality(2);
  reslice_->SetResliceAxes(axes_);
  reslice_->SetBackgroundLevel(std::numeric_limits<double>::quiet_NaN());
  reslice_->BorderOff();  // outside the voxel-centre box is outside, as Volume::sample has it
  reslice_->AutoCropOutputOff();
  reslice_->TransformInputSamplingOff();
}

SliceReslicer::~SliceReslicer() = default;

void SliceReslicer::set_volume(std::shared_ptr<const Volume> volume) {
  volume_ = std::move(volume);
  has_output_ = false;
  if (volume_) {
    input_ = index_space_image(*volume_);
    reslice_->SetInputData(input_);
  } else {
    input_ = nullptr;
    reslice_->SetInputData(nullptr);
  }
}

vtkImageData* SliceReslicer::reslice(const SlicePlane& plane, const SliceGrid& grid) {
  if (!volume_) return nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Matrix4d m = plane_to_index(volume_->grid, plane);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) axes_->SetElement(r, c, m(r, c));
  axes_->Modified();
  reslice_->SetOutputOrigin(grid.origin.x(), grid.origin.y(), 0.0);
  reslice_->SetOutputSpacing(grid.spacing, grid.spacing, 1.0);
  reslice_->SetOutputExtent(0, grid.width - 1, 0, grid.height - 1, 0, 0);
  reslice_->Modified();
  reslice_->Update();
  has_output_ = true;
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return reslice_->GetOutput();
}

vtkImageData* SliceReslicer::output() const { return has_output_ ? reslice_->GetOutput() : nullptr; }

const float* SliceReslicer::values() const {
  if (!has_output_) return nullptr;
  return static_cast<const float*>(reslice_->GetOutput()->GetScalarPointer());
}

}  // namespace trusmesh::studio
