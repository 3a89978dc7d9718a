// app/studio/views/slice_reslicer.h — resamples a Volume on a slice plane for the
// studio's views, honouring the volume's direction matrix, spacing and origin
// exactly. Output pixel (i, j) is the volume's trilinear value at the world
// point plane.to_world(grid.point(i, j)); NaN outside the voxel-centre box.
//
// Two engines give the same pixels (tests/slice_reslicer_test.cpp):
// - Engine::Rows (the default): core/geometry/plane_sampling.h row by row, the rows
//   split over VTK's SMP thread pool (vtkSMPTools). 2.6-3.7x faster than
//   vtkImageReslice for oblique planes (bench/reslice_bench.cpp).
// - Engine::VtkImageReslice: vtkImageReslice (linear) fed the voxels in index
//   space (origin 0, spacing 1, identity direction) with the 4x4 map from
//   plane coordinates (u, v, w) mm to the continuous index (core/geometry/slice_plane.h
//   plane_to_index) as reslice axes. Kept as the reference the benchmark and
//   the tests compare against.
// VTK only (no Qt), so tests run it headless.
#pragma once

#include "core/geometry/slice_plane.h"
#include "core/tools/slice_view.h"
#include "core/geometry/volume.h"
#include "core/tools/window_level.h"

#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <memory>

class vtkImageData;
class vtkImageReslice;
class vtkMatrix4x4;

namespace trusmesh::studio {

/// The volume's voxels as a vtkImageData in index space (origin 0, spacing 1,
/// identity direction), sharing the Volume's float buffer (no copy): keep the
/// volume alive while the image is used.
vtkSmartPointer<vtkImageData> index_space_image(const Volume& volume);

/// wl.apply(values, n, out) split over VTK's thread pool (here because
/// vtkSMPTools' TBB headers and Qt's `emit` keyword do not mix).
void apply_window_level(const WindowLevel& wl, const float* values, std::size_t n, std::uint8_t* out);

class SliceReslicer {
 public:
  enum class Engine { Rows, VtkImageReslice };
  explicit SliceReslicer(Engine engine = Engine::Rows);
  ~SliceReslicer();
  SliceReslicer(const SliceReslicer&) = delete;
  SliceReslicer& operator=(const SliceReslicer&) = delete;

  /// The volume to resample (shared; nullptr clears).
  void set_volume(std::shared_ptr<const Volume> volume);
  const std::shared_ptr<const Volume>& volume() const { return volume_; }

  /// Resamples the volume on `grid` of `plane`. The result has origin
  /// (grid.origin, 0), spacing (grid.spacing, grid.spacing, 1), extent
  /// [0, width-1] x [0, height-1] x [0, 0], one float component; so its own
  /// coordinates are plane coordinates (mm). Returns nullptr with no volume.
  vtkImageData* reslice(const SlicePlane& plane, const SliceGrid& grid);
  /// The last result (nullptr before the first).
  vtkImageData* output() const;
  /// Its samples, row by row (j = 0 the bottom row), width * height floats.
  const float* values() const;
  /// Wall time of the last reslice(), ms.
  double last_ms() const { return last_ms_; }

 private:
  Engine engine_;
  std::shared_ptr<const Volume> volume_;
  vtkSmartPointer<vtkImageData> input_;   // Engine::VtkImageReslice
  vtkSmartPointer<vtkImageData> output_;  // Engine::Rows
  vtkNew<vtkImageReslice> reslice_;
  vtkNew<vtkMatrix4x4> axes_;
  bool has_output_ = false;
  double last_ms_ = 0;
};

}  // namespace trusmesh::studio
