// tests/support/proposal_scores.h — how the assisted-contouring tests and
// studies (tests/boundary_detector_test.cpp, tests/assist_test.cpp,
// bench/assist_study.cpp) score proposed points against the truth's cut on
// their plane. Header-only; test support, not product code.
#pragma once

#include "core/assist/assist.h"
#include "core/geometry/mesh_slicer.h"
#include "core/geometry/slice_plane.h"
#include "tests/support/plane_curves.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace trusmesh::test {

/// The visible length of a cut (closed polygon, plane mm) and how much of it
/// is covered: the cut is sampled every 0.5 mm; a sample counts where
/// visible(world point) says so, and is covered where one of `points` (plane
/// mm) lies within 1.5 mm. Returns {visible mm, covered mm}.
template <class Visible>
std::pair<double, double> visible_and_covered(const std::vector<Eigen::Vector2d>& cut, const SlicePlane& plane,
                                              const std::vector<Eigen::Vector2d>& points, Visible visible) {
  double visible_mm = 0, covered_mm = 0;
  for (size_t i = 0; i < cut.size(); ++i) {
    const Eigen::Vector2d p = cut[i], q = cut[(i + 1) % cut.size()];
    const double L = (q - p).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(L / 0.5)));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d x = p + (k + 0.5) / n * (q - p);
      if (!visible(plane.to_world(x))) continue;
      visible_mm += L / n;
      for (const auto& y : points)
        if ((y - x).norm() <= 1.5) {
          covered_mm += L / n;
          break;
        }
    }
  }
  return {visible_mm, covered_mm};
}

/// Mean signed in-plane offset (mm, negative: inside) of the accepted points
/// of an assist run from the truth's cut on their plane, and how many points.
inline std::pair<double, long> signed_offset(const AssistResult& r, const MeshSlicer& truth) {
  double sum = 0;
  long n = 0;
  for (const AssistPlane& p : r.planes) {
    const SlicePlane sp(p.plane.origin, p.e1, p.e2);
    const vspring::Points loop = truth.loop(p.plane);
    std::vector<Eigen::Vector2d> cut;
    for (Eigen::Index k = 0; k < loop.rows(); ++k) cut.push_back(sp.to_plane(loop.row(k).transpose()));
    if (cut.size() < 3) continue;
    for (int id : p.accepted_ids)
      for (const Contour& c : r.session.contours)
        if (c.id == id)
          for (const Eigen::Vector3d& w : c.points) {
            const Eigen::Vector2d x = sp.to_plane(w);
            const double d = to_loop(cut, x);
            sum += inside(cut, x) ? -d : d;
            ++n;
          }
  }
  return {n ? sum / n : 0.0, n};
}

}  // namespace trusmesh::test
