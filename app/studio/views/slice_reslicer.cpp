#include "app/studio/views/slice_reslicer.h"

#include "core/geometry/plane_sampling.h"

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkImageReslice.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkSMPTools.h>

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

void apply_window_level(const WindowLevel& wl, const float* values, std::size_t n, std::uint8_t* out) {
  vtkSMPTools::For(0, static_cast<vtkIdType>(n), 1 << 15, [&](vtkIdType a, vtkIdType b) {
    wl.apply(values + a, static_cast<std::size_t>(b - a), out + a);
  });
}

SliceReslicer::SliceReslicer(Engine engine) : engine_(engine) {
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
  if (volume_ && engine_ == Engine::VtkImageReslice) {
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
  if (engine_ == Engine::Rows) {
    if (!output_) output_ = vtkSmartPointer<vtkImageData>::New();
    int ext[6];
    output_->GetExtent(ext);
    if (!output_->GetPointData()->GetScalars() || ext[1] != grid.width - 1 || ext[3] != grid.height - 1 ||
        ext[4] != 0 || ext[5] != 0) {
      output_->SetExtent(0, grid.width - 1, 0, grid.height - 1, 0, 0);
      output_->AllocateScalars(VTK_FLOAT, 1);
    }
    output_->SetOrigin(grid.origin.x(), grid.origin.y(), 0.0);
    output_->SetSpacing(grid.spacing, grid.spacing, 1.0);
    float* out = static_cast<float*>(output_->GetScalarPointer());
    const Volume& volume = *volume_;
    // Rows are independent; a few rows per task keeps the pool's overhead small.
    vtkSMPTools::For(0, grid.height, 16, [&](vtkIdType j0, vtkIdType j1) {
      sample_plane_rows(volume, plane, grid, static_cast<int>(j0), static_cast<int>(j1), out);
    });
    output_->Modified();
    has_output_ = true;
    last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return output_;
  }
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

vtkImageData* SliceReslicer::output() const {
  if (!has_output_) return nullptr;
  return engine_ == Engine::Rows ? output_.GetPointer() : reslice_->GetOutput();
}

const float* SliceReslicer::values() const {
  vtkImageData* out = output();
  return out ? static_cast<const float*>(out->GetScalarPointer()) : nullptr;
}

}  // namespace trusmesh::studio
