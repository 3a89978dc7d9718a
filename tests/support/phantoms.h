// tests/support/phantoms.h — the phantom as the assisted-contouring tests and
// benchmarks use it (tests/boundary_detector_test.cpp, tests/assist_test.cpp,
// tests/contour_snap_test.cpp, tests/studio_snap_speckle_gui_test.cpp,
// bench/snap_bench.cpp): the options (a seed, a voxel size, a difficulty
// preset or none; 48 mesh steps, 2 threads), one phantom per set of those
// built once per test program, the planes through the gland, and a slice
// sampled with median speckle reduction, then a stroke snapped on it with
// the probe's beam, as the studio does. Header-only; test support, not product code.
#pragma once

#include "core/assist/boundary_detector.h"
#include "core/assist/contour_snap.h"
#include "core/synthetic/phantom.h"
#include "io/speckle.h"

#include <Eigen/Core>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

namespace trusmesh::test {

/// PhantomOptions at `difficulty` (none: the defaults, no preset applied),
/// then seed, voxel size (mm), 48 mesh steps and 2 threads.
inline PhantomOptions test_phantom_options(unsigned seed, double spacing_mm,
                                           std::optional<PhantomDifficulty> difficulty = std::nullopt) {
  PhantomOptions o;
  if (difficulty) apply_difficulty(o, *difficulty);
  o.seed = seed;
  o.spacing_mm = spacing_mm;
  o.mesh_resolution = 48;
  o.threads = 2;
  return o;
}

/// make_phantom(test_phantom_options(...)), made once per test program and
/// set of arguments.
inline const Phantom& cached_phantom(unsigned seed, double spacing_mm,
                                     std::optional<PhantomDifficulty> difficulty = std::nullopt) {
  static std::map<std::tuple<unsigned, double, int>, Phantom> cache;
  const auto key = std::make_tuple(seed, spacing_mm, difficulty ? static_cast<int>(*difficulty) : -1);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, make_phantom(test_phantom_options(seed, spacing_mm, difficulty))).first;
  return it->second;
}

/// Seven planes through the gland (world), in this order: across the probe
/// axis at the centre, 8 mm towards the base, 8 mm towards the apex;
/// sagittal, coronal-like; two oblique ones, all through the centre.
inline std::vector<SlicePlane> gland_planes(const Phantom& ph) {
  const Eigen::Vector3d c = ph.metadata.center, a = ph.metadata.probe_axis;
  std::vector<SlicePlane> out;
  for (const auto& [o, n] : std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>{
           {c, a}, {c + 8.0 * a, a}, {c - 8.0 * a, a}, {c, Eigen::Vector3d::UnitX()}, {c, Eigen::Vector3d::UnitY()},
           {c, Eigen::Vector3d(0.5, 0.2, 1.0)}, {c, Eigen::Vector3d(-0.6, 0.4, 0.7)}})
    out.push_back(SlicePlane::from_plane(Plane{o, n.normalized()}));
  return out;
}

/// The probe's beam, from the phantom's metadata.
inline BeamModel beam_of(const Phantom& ph) { return BeamModel{ph.metadata.probe_origin, ph.metadata.probe_axis}; }

/// The phantom's volume sampled on `grid` of `plane`, median speckle reduction.
inline SliceImage sample_median(const Phantom& ph, const SlicePlane& plane, const SliceGrid& grid) {
  SliceImage im = sample_slice(ph.volume, plane, grid);
  reduce_speckle(SpeckleFilter::median, im.pixels, im.grid.width, im.grid.height, im.grid.spacing);
  return im;
}

/// Samples the stroke's grid (snap_grid), median speckle reduction, snaps with the beam.
inline SnapResult snap_on_phantom(const Phantom& ph, const SlicePlane& plane, const std::vector<Eigen::Vector2d>& stroke,
                                  bool closed, const SnapOptions& opt = {}) {
  const BeamModel beam = beam_of(ph);
  return snap_stroke(sample_median(ph, plane, snap_grid(stroke, opt)), stroke, closed, opt, &beam);
}

}  // namespace trusmesh::test
