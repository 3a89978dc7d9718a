#include "core/session.h"

namespace trusmesh {

std::vector<vspring::Contour> to_fit_input(const Session& session) {
  std::vector<vspring::Contour> out;
  out.reserve(session.contours.size());
  for (const Contour& c : session.contours) {
    vspring::Contour v;
    v.closed = c.closed;
    v.points.resize(static_cast<Eigen::Index>(c.points.size()), 3);
    for (size_t i = 0; i < c.points.size(); ++i) v.points.row(static_cast<Eigen::Index>(i)) = c.points[i].transpose();
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace trusmesh
