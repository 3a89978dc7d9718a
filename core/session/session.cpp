#include "core/session/session.h"

#include <limits>

namespace trusmesh {

const char* contour_source_name(ContourSource source) {
  switch (source) {
    case ContourSource::Hand: return "hand";
    case ContourSource::Snapped: return "snapped";
    case ContourSource::Proposed: return "proposed";
  }
  return "hand";
}

bool parse_contour_source(const std::string& name, ContourSource& out) {
  for (ContourSource s : {ContourSource::Hand, ContourSource::Snapped, ContourSource::Proposed})
    if (name == contour_source_name(s)) {
      out = s;
      return true;
    }
  return false;
}

double effective_uncertainty(const Session& session, size_t i, double fallback) {
  const Contour& c = session.contours.at(i);
  if (c.uncertainty_mm) return *c.uncertainty_mm;
  if (session.uncertainty_mm) return *session.uncertainty_mm;
  return fallback;
}

std::vector<vspring::Contour> to_fit_input(const Session& session) {
  std::vector<vspring::Contour> out;
  out.reserve(session.contours.size());
  for (size_t k = 0; k < session.contours.size(); ++k) {
    const Contour& c = session.contours[k];
    vspring::Contour v;
    v.closed = c.closed;
    v.id = c.id;
    // NaN: neither the contour nor the session states one; the fit's
    // FitOptions::uncertainty_mm applies.
    v.uncertainty_mm = effective_uncertainty(session, k, std::numeric_limits<double>::quiet_NaN());
    v.points.resize(static_cast<Eigen::Index>(c.points.size()), 3);
    for (size_t i = 0; i < c.points.size(); ++i) v.points.row(static_cast<Eigen::Index>(i)) = c.points[i].transpose();
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace trusmesh
