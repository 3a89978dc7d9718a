// core/geometry/plane_sampling.h — the volume resampled on a grid of a slice plane:
// the studio's 2D and 3D slice images. Output pixel (i, j) is exactly what
// Volume::sample gives at the world point plane.to_world(grid.point(i, j))
// (trilinear, NaN outside the voxel-centre box), computed row by row from the
// plane-to-index map: each row's clearly-outside ends are filled with NaN,
// its interior runs in fixed point without bounds checks, and only the few
// pixels near the box's faces take Volume::sample's careful path.
//
// Hand-written rather than vtkImageReslice because the latter is measurably
// slower for this one case (oblique plane, linear interpolation, float
// volume): for a 750 x 916 slice of a 256^3 volume, 5.5-7.6 ms against
// 1.9-3.2 ms on two threads, 13.5-15.4 ms against 3.7-4.4 ms on one
// (build/bench/reslice_bench; docs/performance.md). Its general path goes
// through the interpolator per pixel with bounds checks and float-to-int
// conversions. tests/plane_sampling_test.cpp checks this against
// Volume::sample, tests/slice_reslicer_test.cpp against vtkImageReslice.
#pragma once

#include "core/geometry/slice_plane.h"
#include "core/geometry/volume.h"

namespace trusmesh {

/// Rows [row_begin, row_end) of `grid` on `plane` (plane mm) sampled from
/// `volume` (world mm) into out[j * grid.width + i] (row j = 0 at the bottom,
/// as SliceGrid has it). NaN where the point lies outside the voxel-centre
/// box (with Volume::sample's 1e-6 voxel allowance). Rows are independent, so
/// callers may split them across threads.
void sample_plane_rows(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid, int row_begin,
                       int row_end, float* out);

/// All rows: width * height floats.
void sample_plane(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid, float* out);

}  // namespace trusmesh
