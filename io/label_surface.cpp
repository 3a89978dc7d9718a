// io/label_surface.cpp — label map -> smoothed iso-surface (ITK + VTK).
#include "io/label_surface.h"

#include "io/iso_surface.h"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkIdentityTransform.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>
#include <itkResampleImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>


#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace trusmesh::io {
namespace {

using FloatImage = itk::Image<float, 3>;

void register_image_io() {
  static std::once_flag once;
  std::call_once(once, [] {
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    itk::NrrdImageIOFactory::RegisterOneFactory();
  });
}

/// Reads the image as float (labels are small integers, exact in float).
FloatImage::Pointer read_float_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, not an image file");
  register_image_io();
  auto reader = itk::ImageFileReader<FloatImage>::New();
  reader->SetFileName(path);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    throw FileError(path, std::string("cannot read the image: ") + e.GetDescription());
  }
  FloatImage::Pointer image = reader->GetOutput();
  image->DisconnectPipeline();
  const auto size = image->GetLargestPossibleRegion().GetSize();
  if (size[0] < 1 || size[1] < 1 || size[2] < 1) throw FileError(path, "the image is empty");
  return image;
}

struct LabelBox {
  long count = 0;              ///< voxels with label > 0
  Eigen::Vector3d lo, hi;      ///< their index bounds (absolute ITK index)
};

/// Binarises in place (label > 0 -> 1, else 0) and returns the count and
/// index bounding box of the label.
LabelBox binarise(FloatImage* image) {
  LabelBox box;
  box.lo.setConstant(1e300);
  box.hi.setConstant(-1e300);
  const auto region = image->GetBufferedRegion();
  const auto size = region.GetSize();
  const auto start = region.GetIndex();
  float* p = image->GetBufferPointer();
  for (size_t k = 0; k < size[2]; ++k)
    for (size_t j = 0; j < size[1]; ++j)
      for (size_t i = 0; i < size[0]; ++i, ++p) {
        if (*p > 0.0f) {
          *p = 1.0f;
          ++box.count;
          const Eigen::Vector3d idx(static_cast<double>(start[0]) + static_cast<double>(i),
                                    static_cast<double>(start[1]) + static_cast<double>(j),
                                    static_cast<double>(start[2]) + static_cast<double>(k));
          box.lo = box.lo.cwiseMin(idx);
          box.hi = box.hi.cwiseMax(idx);
        } else {
          *p = 0.0f;  // also NaN
        }
      }
  return box;
}

Eigen::Matrix3d direction_of(const FloatImage* image) {
  Eigen::Matrix3d D;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) D(r, c) = image->GetDirection()[r][c];
  return D;
}

}  // namespace

double label_volume_mm3(const std::string& path) {
  FloatImage::Pointer image = read_float_image(path);
  const LabelBox box = binarise(image.GetPointer());
  const auto s = image->GetSpacing();
  return static_cast<double>(box.count) * s[0] * s[1] * s[2];
}

vspring::TriMesh label_surface(const std::string& path, double sigma, double voxel) {
  if (!(sigma >= 0) || !std::isfinite(sigma)) throw FileError(path, "smoothing sigma must be >= 0 mm");
  if (!(voxel > 0) || !std::isfinite(voxel)) throw FileError(path, "voxel size must be > 0 mm");
  FloatImage::Pointer image = read_float_image(path);
  const LabelBox box = binarise(image.GetPointer());
  if (box.count == 0) throw FileError(path, "the label image has no voxel with label > 0");

  // The isotropic grid, aligned with the image axes: in image-axis
  // coordinates a = D^T (x - origin), it spans the label's box plus a margin
  // covering the linear ramp (one input spacing), the smoothing (3 sigma)
  // and two grid voxels.
  const Eigen::Matrix3d D = direction_of(image.GetPointer());
  const Eigen::Vector3d S(image->GetSpacing()[0], image->GetSpacing()[1], image->GetSpacing()[2]);
  const Eigen::Vector3d O(image->GetOrigin()[0], image->GetOrigin()[1], image->GetOrigin()[2]);
  const double margin = S.maxCoeff() + 3.0 * sigma + 2.0 * voxel;
  const Eigen::Vector3d a_lo = box.lo.cwiseProduct(S).array() - margin;
  const Eigen::Vector3d a_hi = box.hi.cwiseProduct(S).array() + margin;
  const Eigen::Vector3d grid_origin = O + D * a_lo;
  FloatImage::SizeType grid_size;
  for (int k = 0; k < 3; ++k) grid_size[k] = static_cast<size_t>(std::ceil((a_hi(k) - a_lo(k)) / voxel)) + 1;
  if (static_cast<double>(grid_size[0]) * static_cast<double>(grid_size[1]) * static_cast<double>(grid_size[2]) > 4e8)
    throw FileError(path, "the label is too large for a " + std::to_string(voxel) + " mm grid");

  using Resample = itk::ResampleImageFilter<FloatImage, FloatImage, double>;
  auto resample = Resample::New();
  resample->SetInput(image);
  resample->SetTransform(itk::IdentityTransform<double, 3>::New());
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<FloatImage, double>::New());
  resample->SetDefaultPixelValue(0.0f);
  FloatImage::PointType o;
  FloatImage::SpacingType sp;
  for (int k = 0; k < 3; ++k) {
    o[k] = grid_origin(k);
    sp[k] = voxel;
  }
  resample->SetOutputOrigin(o);
  resample->SetOutputSpacing(sp);
  resample->SetOutputDirection(image->GetDirection());
  resample->SetSize(grid_size);
  FloatImage::Pointer field;
  try {
    if (sigma > 0) {
      using Smooth = itk::SmoothingRecursiveGaussianImageFilter<FloatImage, FloatImage>;
      auto smooth = Smooth::New();
      smooth->SetInput(resample->GetOutput());
      smooth->SetSigma(sigma);  // physical units (mm): the filter uses the image spacing
      smooth->Update();
      field = smooth->GetOutput();
    } else {
      resample->Update();
      field = resample->GetOutput();
    }
  } catch (const itk::ExceptionObject& e) {
    throw FileError(path, std::string("cannot resample or smooth the label: ") + e.GetDescription());
  }
  field->DisconnectPipeline();

  // The 0.5 level set of the smoothed label on that grid (io/iso_surface.h:
  // largest component, merged points, outward).
  VoxelGrid grid;
  grid.origin = grid_origin;
  grid.direction = D;
  grid.spacing = Eigen::Vector3d::Constant(voxel);
  for (int k = 0; k < 3; ++k) grid.size[k] = static_cast<int>(grid_size[k]);
  const std::vector<float> values(field->GetBufferPointer(), field->GetBufferPointer() + grid.count());
  try {
    return iso_surface(grid, values, 0.5);
  } catch (const std::invalid_argument&) {
    throw FileError(path, "no surface at level 0.5 after smoothing");
  }
}

}  // namespace trusmesh::io
