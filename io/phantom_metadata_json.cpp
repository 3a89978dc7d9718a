#include "io/phantom_metadata_json.h"

#include "io/json_util.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trusmesh::io {

namespace {

using json_detail::json;

/// v with 10 significant digits, typed as JSON reads that text (an integer
/// where %.10g prints no fraction or exponent).
json number(double v, const char* what) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string("phantom metadata: ") + what + " is not finite");
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", v);
  return json::parse(text);
}

json point(const Eigen::Vector3d& p, const char* what) {
  return json::array({number(p.x(), what), number(p.y(), what), number(p.z(), what)});
}

}  // namespace

std::string phantom_metadata_json(const PhantomMetadata& m) {
  json j = json::object();
  j["seed"] = m.seed;
  j["volume_ml"] = number(m.volume_ml, "volume_ml");
  j["center"] = point(m.center, "center");
  j["probe_origin"] = point(m.probe_origin, "probe_origin");
  j["probe_axis"] = point(m.probe_axis, "probe_axis");
  json sectors = json::array();
  for (const PhantomMetadata::Sector& s : m.faded_sectors) {
    json o = json::object();
    o["name"] = s.name;
    o["axis"] = point(s.axis, "a faded sector's axis");
    o["half_angle_deg"] = number(s.half_angle_deg, "a faded sector's half angle");
    o["edge_deg"] = number(s.edge_deg, "a faded sector's edge");
    sectors.push_back(std::move(o));
  }
  j["faded_sectors"] = std::move(sectors);
  json spots = json::array();
  for (const PhantomMetadata::Spot& c : m.calcifications) {
    json o = json::object();
    o["center"] = point(c.center, "a calcification's centre");
    o["radius_mm"] = number(c.radius_mm, "a calcification's radius");
    spots.push_back(std::move(o));
  }
  j["calcifications"] = std::move(spots);
  return j.dump();
}

void set_phantom_metadata(Session& session, const PhantomMetadata& metadata) {
  session.extra["phantom"] = phantom_metadata_json(metadata);
}

}  // namespace trusmesh::io
