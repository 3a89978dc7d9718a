// io/speckle.cpp — speckle reduction of a 2D slice through ITK (io/speckle.h):
// bin-shrink to the working pixel, the ITK filter, linear resampling back.
#include "io/speckle.h"

// GCC 12+ reports a false -Warray-bounds inside ITK 5.2's DerivativeOperator
// (itkSize.h) when the diffusion filters are instantiated in 2D.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#include <itkBinShrinkImageFilter.h>
#include <itkCurvatureFlowImageFilter.h>
#include <itkGradientAnisotropicDiffusionImageFilter.h>
#include <itkImage.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkMedianImageFilter.h>
#include <itkNearestNeighborExtrapolateImageFunction.h>
#include <itkResampleImageFilter.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace trusmesh {

namespace {

using Image2 = itk::Image<float, 2>;

void check_params(const SpeckleParams& p) {
  auto bad = [](const char* what) { throw std::invalid_argument(std::string("speckle: ") + what); };
  if (!std::isfinite(p.work_pixel_mm)) bad("work_pixel_mm must be finite");
  if (!(p.median_radius_mm > 0) || !std::isfinite(p.median_radius_mm)) bad("median_radius_mm must be > 0");
  if (!(p.flow_length_mm > 0) || !std::isfinite(p.flow_length_mm)) bad("flow_length_mm must be > 0");
  if (!(p.diffusion_length_mm > 0) || !std::isfinite(p.diffusion_length_mm)) bad("diffusion_length_mm must be > 0");
  if (p.flow_max_iterations < 1 || p.diffusion_max_iterations < 1) bad("max iterations must be >= 1");
  if (!(p.conductance > 0) || !std::isfinite(p.conductance)) bad("conductance must be > 0");
  if (!(p.time_step > 0) || !(p.time_step <= 0.125)) bad("time_step must be in (0, 0.125]");
}

int iterations_for(double length_mm, double work_px_mm, double dt, int cap) {
  // Linear diffusion for time T = n dt spreads like a Gaussian of sigma sqrt(2 T) (pixels).
  const double sigma_px = length_mm / work_px_mm;
  const int n = static_cast<int>(std::ceil(sigma_px * sigma_px / (2.0 * dt) - 1e-9));
  return std::clamp(n, 1, cap);
}

}  // namespace

SpecklePlan speckle_plan(SpeckleFilter filter, double pixel_mm, SpeckleQuality quality, const SpeckleParams& p) {
  if (!(pixel_mm > 0) || !std::isfinite(pixel_mm))
    throw std::invalid_argument("speckle: pixel size must be a positive number of mm");
  check_params(p);
  SpecklePlan plan;
  if (filter == SpeckleFilter::off) return plan;
  // cheap: twice the working pixel (a quarter of the pixels).
  const double work = quality == SpeckleQuality::cheap ? 2 * p.work_pixel_mm : p.work_pixel_mm;
  if (p.work_pixel_mm > 0) plan.shrink = std::max(1, static_cast<int>(std::lround(work / pixel_mm)));
  const double work_mm = pixel_mm * plan.shrink;
  if (quality == SpeckleQuality::cheap || filter == SpeckleFilter::median) {
    plan.median_radius =
        quality == SpeckleQuality::cheap ? 1 : std::max(1, static_cast<int>(std::lround(p.median_radius_mm / work_mm)));
    return plan;
  }
  if (filter == SpeckleFilter::curvature_flow)
    plan.iterations = iterations_for(p.flow_length_mm, work_mm, p.time_step, p.flow_max_iterations);
  else
    plan.iterations = iterations_for(p.diffusion_length_mm, work_mm, p.time_step, p.diffusion_max_iterations);
  return plan;
}

void reduce_speckle(SpeckleFilter filter, const float* in, float* out, int width, int height, double pixel_mm,
                    SpeckleQuality quality, const SpeckleParams& params) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("speckle: the slice is " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels; both must be >= 1");
  if (!in || !out) throw std::invalid_argument("speckle: null image buffer");
  const SpecklePlan plan = speckle_plan(filter, pixel_mm, quality, params);
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (filter == SpeckleFilter::off) {
    if (in != out) std::memmove(out, in, n * sizeof(float));
    return;
  }

  // The slice as an ITK image, spacing 1 (the parameters are in pixels), NaN -> 0.
  Image2::Pointer image = Image2::New();
  Image2::RegionType region;
  region.SetSize({{static_cast<itk::SizeValueType>(width), static_cast<itk::SizeValueType>(height)}});
  image->SetRegions(region);
  image->Allocate();
  float* buf = image->GetBufferPointer();
  std::vector<unsigned char> nan_mask(n, 0);
  bool any_nan = false;
  for (size_t k = 0; k < n; ++k) {
    const float v = in[k];
    if (std::isfinite(v)) {
      buf[k] = v;
    } else {
      buf[k] = 0.0f;
      nan_mask[k] = 1;
      any_nan = true;
    }
  }

  // Shrink to the working pixel (only when the slice is big enough for it).
  const int shrink = std::min({plan.shrink, width, height});
  Image2::Pointer work = image;
  if (shrink > 1) {
    auto s = itk::BinShrinkImageFilter<Image2, Image2>::New();
    s->SetInput(image);
    s->SetShrinkFactors(static_cast<unsigned>(shrink));
    s->Update();
    work = s->GetOutput();
    work->DisconnectPipeline();
  }
  // Filter in working pixels: spacing 1, origin 0 (the diffusions' time step
  // and ITK's stability check are then per working pixel); the shrunk
  // geometry goes back on the result for the resampling.
  const Image2::SpacingType work_spacing = work->GetSpacing();
  const Image2::PointType work_origin = work->GetOrigin();
  {
    Image2::SpacingType one;
    one.Fill(1.0);
    Image2::PointType zero;
    zero.Fill(0.0);
    work->SetSpacing(one);
    work->SetOrigin(zero);
  }

  Image2::Pointer filtered;
  if (quality == SpeckleQuality::cheap || filter == SpeckleFilter::median) {
    auto f = itk::MedianImageFilter<Image2, Image2>::New();
    f->SetInput(work);
    Image2::SizeType r;
    r.Fill(static_cast<itk::SizeValueType>(plan.median_radius));
    f->SetRadius(r);
    f->Update();
    filtered = f->GetOutput();
  } else if (filter == SpeckleFilter::curvature_flow) {
    auto f = itk::CurvatureFlowImageFilter<Image2, Image2>::New();
    f->SetInput(work);
    f->SetNumberOfIterations(static_cast<unsigned>(plan.iterations));
    f->SetTimeStep(params.time_step);
    f->Update();
    filtered = f->GetOutput();
  } else {
    auto f = itk::GradientAnisotropicDiffusionImageFilter<Image2, Image2>::New();
    f->SetInput(work);
    f->SetNumberOfIterations(static_cast<unsigned>(plan.iterations));
    f->SetTimeStep(params.time_step);
    f->SetConductanceParameter(params.conductance);
    f->Update();
    filtered = f->GetOutput();
  }
  filtered->DisconnectPipeline();
  filtered->SetSpacing(work_spacing);
  filtered->SetOrigin(work_origin);

  const float* result = filtered->GetBufferPointer();
  Image2::Pointer up;
  if (shrink > 1) {
    auto r = itk::ResampleImageFilter<Image2, Image2>::New();
    r->SetInput(filtered);
    r->SetReferenceImage(image);
    r->UseReferenceImageOn();
    r->SetInterpolator(itk::LinearInterpolateImageFunction<Image2, double>::New());
    r->SetExtrapolator(itk::NearestNeighborExtrapolateImageFunction<Image2, double>::New());
    r->Update();
    up = r->GetOutput();
    result = up->GetBufferPointer();
  }
  std::memcpy(out, result, n * sizeof(float));
  if (any_nan)
    for (size_t k = 0; k < n; ++k)
      if (nan_mask[k]) out[k] = std::numeric_limits<float>::quiet_NaN();
}

void reduce_speckle(SpeckleFilter filter, std::vector<float>& image, int width, int height, double pixel_mm,
                    SpeckleQuality quality, const SpeckleParams& params) {
  if (width < 1 || height < 1 || image.size() != static_cast<size_t>(width) * static_cast<size_t>(height))
    throw std::invalid_argument("speckle: the buffer holds " + std::to_string(image.size()) + " pixels, not " +
                                std::to_string(width) + " x " + std::to_string(height));
  reduce_speckle(filter, image.data(), image.data(), width, height, pixel_mm, quality, params);
}

}  // namespace trusmesh
