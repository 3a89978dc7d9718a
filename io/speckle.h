// io/speckle.h — speckle reduction of one 2D slice image (the studio's slice
// on screen, the boundary detector's input; issue 12), through ITK:
// itk::MedianImageFilter, itk::CurvatureFlowImageFilter and
// itk::GradientAnisotropicDiffusionImageFilter. core/ stays ITK-free: it
// hands a float buffer here and gets one back.
//
// Frames: the buffer is a SliceGrid's pixels (core/geometry/slice_plane.h): pixel
// (i, j) at buf[j * width + i], square pixels of `pixel_mm`. Every length
// parameter is in mm and converted to pixels here.
//
// Speed (<= 30 ms per 512^2 slice on 2 cores, bench/speckle_bench.cpp,
// docs/assist.md): ITK's filters cost 7-20 ms per iteration or 3x3 median on
// a 512^2 image, so the filters run at a working pixel of about
// `work_pixel_mm` (0.3 mm, still finer than the speckle's ~0.3 x 0.75 mm
// grain): the slice is bin-averaged (itk::BinShrinkImageFilter) by the
// integer factor closest to work_pixel_mm / pixel_mm, filtered, and brought
// back with linear interpolation (itk::ResampleImageFilter). At pixel_mm >=
// work_pixel_mm nothing is shrunk.
//
// NaN pixels (outside the volume, core/geometry/plane_sampling.h) are treated as 0
// while filtering and are NaN again in the output.
#pragma once

#include "core/assist/speckle_filter.h"  // SpeckleFilter and its names

#include <string>
#include <vector>

namespace trusmesh {

/// full: the setting's filter; cheap: while the plane moves, a 3x3 median at
/// twice the working pixel whatever the filter (off stays off); refine with
/// full when the plane stops.
enum class SpeckleQuality { full, cheap };

/// Parameters; lengths in mm (converted to pixels of the working grid).
struct SpeckleParams {
  double work_pixel_mm = 0.3;        ///< filter at about this pixel size (see above); <= 0: at the slice's own pixels
  double median_radius_mm = 0.35;    ///< median: neighbourhood radius (>= 1 working pixel)
  double flow_length_mm = 0.4;       ///< curvature flow: diffusion length sqrt(2 t n) (working pixels x pixel size)
  int flow_max_iterations = 6;       ///< its cap (time budget)
  double diffusion_length_mm = 0.4;  ///< anisotropic diffusion: the same length
  int diffusion_max_iterations = 3;  ///< its cap (time budget)
  double conductance = 1.5;          ///< anisotropic diffusion: ITK's conductance (relative to the mean gradient)
  double time_step = 0.125;          ///< both diffusions, per working pixel^2 (2D stability limit 0.125)
};

/// Filters `in` (width * height floats, row-major, i fastest) into `out`
/// (same size; may be the same buffer). `off` copies. Throws
/// std::invalid_argument for width or height < 1, a non-positive or
/// non-finite pixel size, a null buffer or bad parameters.
void reduce_speckle(SpeckleFilter filter, const float* in, float* out, int width, int height, double pixel_mm,
                    SpeckleQuality quality = SpeckleQuality::full, const SpeckleParams& params = {});

/// The same in place on a vector of width * height floats (throws
/// std::invalid_argument if its size does not match).
void reduce_speckle(SpeckleFilter filter, std::vector<float>& image, int width, int height, double pixel_mm,
                    SpeckleQuality quality = SpeckleQuality::full, const SpeckleParams& params = {});

/// What a filter would do at this pixel size: the shrink factor, the median
/// radius (working pixels) and the number of diffusion iterations. For the
/// docs, the benchmark and the tests.
struct SpecklePlan {
  int shrink = 1;
  int median_radius = 1;
  int iterations = 0;
};
SpecklePlan speckle_plan(SpeckleFilter filter, double pixel_mm, SpeckleQuality quality = SpeckleQuality::full,
                         const SpeckleParams& params = {});

}  // namespace trusmesh
