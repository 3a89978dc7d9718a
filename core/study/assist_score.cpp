// core/study/assist_score.cpp — the assist loop's result scored against a truth
// (core/study/assist_score.h).
#include "core/study/assist_score.h"

#include "core/geometry/mesh_slicer.h"
#include "core/synthetic/phantom_visibility.h"
#include "core/geometry/slice_plane.h"
#include "core/geometry/surface_distance.h"

#include <algorithm>
#include <cmath>

namespace trusmesh {

AssistScore score_assist(const AssistResult& result, const vspring::TriMesh& truth, const PhantomVisibility* visibility) {
  AssistScore out;
  const SurfaceDistance dist(truth);
  const MeshSlicer slicer(truth);
  for (const AssistPlane& rec : result.planes) {
    AssistPlaneScore ps;
    const SlicePlane plane(rec.plane.origin, rec.e1, rec.e2);
    std::vector<Eigen::Vector2d> accepted;
    for (int id : rec.accepted_ids) {
      const auto it = std::find_if(result.session.contours.begin(), result.session.contours.end(),
                                   [id](const Contour& c) { return c.id == id; });
      if (it == result.session.contours.end()) continue;
      AssistRunScore rs;
      rs.id = id;
      long within = 0, hidden = 0;
      for (const Eigen::Vector3d& p : it->points) {
        ++rs.points;
        if (dist.distance(p) <= 1.0) ++within;
        if (visibility && !visibility->visible(p)) ++hidden;
        accepted.push_back(plane.to_plane(p));
      }
      rs.within_1mm = rs.points ? double(within) / rs.points : 0.0;
      rs.hidden = rs.points ? double(hidden) / rs.points : 0.0;
      out.points += rs.points, out.within_1mm += within, out.hidden += hidden;
      ps.runs.push_back(rs);
    }
    const vspring::Points loop = slicer.loop(rec.plane);
    const long n = loop.rows();
    for (long i = 0; i < n; ++i) {
      const Eigen::Vector3d a = loop.row(i).transpose(), b = loop.row((i + 1) % n).transpose();
      const double L = (b - a).norm();
      const int m = std::max(1, static_cast<int>(std::ceil(L / 0.5)));
      for (int k = 0; k < m; ++k) {
        const Eigen::Vector3d w = a + (k + 0.5) / m * (b - a);
        if (visibility && !visibility->visible(w)) continue;
        ps.visible_mm += L / m;
        const Eigen::Vector2d x = plane.to_plane(w);
        for (const auto& y : accepted)
          if ((y - x).norm() <= 1.5) {
            ps.covered_mm += L / m;
            break;
          }
      }
    }
    out.visible_mm += ps.visible_mm, out.covered_mm += ps.covered_mm;
    out.planes.push_back(std::move(ps));
  }
  return out;
}

}  // namespace trusmesh
