// io/phantom_metadata_json.cpp — a phantom's metadata as JSON, both ways
// (io/phantom_metadata_json.h).
#include "io/phantom_metadata_json.h"

#include "io/json_util.h"
#include "io/session_json.h"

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

/// A number field of the visibility block: its key, where it lives and the
/// range the reader accepts. One table for the writer and the reader.
template <class T>
struct NumberField {
  const char* key;
  double T::*member;
  double lo, hi;
};
using Visibility = PhantomMetadata::Visibility;
const NumberField<PhantomShape> kShapeFields[] = {
    {"semi_lr", &PhantomShape::semi_lr, 1e-3, 1e3},
    {"semi_ap", &PhantomShape::semi_ap, 1e-3, 1e3},
    {"semi_cc", &PhantomShape::semi_cc, 1e-3, 1e3},
    {"posterior_flat", &PhantomShape::posterior_flat, 1e-3, 1e3},
    {"apex_taper", &PhantomShape::apex_taper, -0.9, 0.9},
    {"anterior_narrowing", &PhantomShape::anterior_narrowing, -0.9, 0.9},
    {"asymmetry", &PhantomShape::asymmetry, -0.9, 0.9},
    {"lobe", &PhantomShape::lobe, -0.9, 10.0},
    {"lobe_width", &PhantomShape::lobe_width, 1e-3, 10.0},
    {"scale", &PhantomShape::scale, 1e-3, 1e3},
};
const NumberField<Visibility> kVisibilityFields[] = {
    {"probe_radius_mm", &Visibility::probe_radius_mm, 1e-3, 1e3},
    {"fan_half_angle_deg", &Visibility::fan_half_angle_deg, 0.0, 90.0},
    {"fan_depth_mm", &Visibility::fan_depth_mm, 1e-3, 1e4},
    {"shadow_transmission", &Visibility::shadow_transmission, 0.0, 1.0},
    {"tangential_fade", &Visibility::tangential_fade, 0.0, 1.0},
    {"tangential_cos", &Visibility::tangential_cos, 0.0, 1.0},
    {"display_gamma", &Visibility::display_gamma, 1e-3, 10.0},
};

template <class T, size_t N>
void put_numbers(json& out, const T& from, const NumberField<T> (&fields)[N], const std::string& prefix) {
  for (const NumberField<T>& f : fields) out[f.key] = number(from.*f.member, (prefix + f.key).c_str());
}

json visibility_json(const Visibility& v) {
  json shape = json::object();
  put_numbers(shape, v.shape, kShapeFields, "shape.");
  shape["lobe_direction"] = point(v.shape.lobe_direction, "shape.lobe_direction");
  json grid = json::object();
  grid["origin"] = point(v.grid.origin, "grid.origin");
  grid["spacing"] = point(v.grid.spacing, "grid.spacing");
  grid["size"] = json::array({v.grid.size[0], v.grid.size[1], v.grid.size[2]});
  grid["direction"] = json::array({point(v.grid.direction.col(0), "grid.direction"),
                                   point(v.grid.direction.col(1), "grid.direction"),
                                   point(v.grid.direction.col(2), "grid.direction")});
  json j = json::object();
  j["shape"] = std::move(shape);
  j["grid"] = std::move(grid);
  put_numbers(j, v, kVisibilityFields, "");
  return j;
}

/// Typed access below "phantom" with the checks of parse_phantom_metadata.
struct MetaReader {
  json_detail::Reader r;
  const json& member(const json& obj, const std::string& path, const char* key) const {
    r.object(obj, path);
    const auto it = obj.find(key);
    if (it == obj.end()) r.fail(path.empty() ? key : path, std::string("missing field \"") + key + "\"");
    return *it;
  }
  static std::string at(const std::string& path, const char* key) { return path + "." + key; }
  double num(const json& obj, const std::string& path, const char* key) const {
    return r.number(member(obj, path, key), at(path, key));
  }
  double in_range(const json& obj, const std::string& path, const char* key, double lo, double hi) const {
    const double x = num(obj, path, key);
    if (!(x >= lo && x <= hi))
      r.fail(at(path, key), "must be within [" + json_detail::fmt(lo) + ", " + json_detail::fmt(hi) + "], got " +
                                json_detail::fmt(x));
    return x;
  }
  Eigen::Vector3d pt(const json& obj, const std::string& path, const char* key) const {
    return r.point(member(obj, path, key), at(path, key));
  }
  /// Every field of `fields` from `obj`, each checked against its range.
  template <class T, size_t N>
  void numbers(const json& obj, const std::string& path, const NumberField<T> (&fields)[N], T& to) const {
    for (const NumberField<T>& f : fields) to.*f.member = in_range(obj, path, f.key, f.lo, f.hi);
  }
  Eigen::Vector3d unit(const json& obj, const std::string& path, const char* key) const {
    const Eigen::Vector3d a = pt(obj, path, key);
    if (std::abs(a.norm() - 1.0) > 1e-6) r.fail(at(path, key), "must be a unit vector, has length " + json_detail::fmt(a.norm()));
    return a;
  }
};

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
  if (!m.difficulty.empty()) j["difficulty"] = m.difficulty;
  if (m.visibility) j["visibility"] = visibility_json(*m.visibility);
  return j.dump();
}

void set_phantom_metadata(Session& session, const PhantomMetadata& metadata) {
  session.extra["phantom"] = phantom_metadata_json(metadata);
}

PhantomMetadata parse_phantom_metadata(const std::string& text, const std::string& source) {
  const json j = json_detail::parse_json(text, source, "the phantom's metadata (a JSON object)");
  const MetaReader in{json_detail::Reader(source)};
  const std::string P = "phantom";
  in.r.object(j, P);
  PhantomMetadata m;
  {
    const json& seed = in.member(j, P, "seed");
    if (!seed.is_number_unsigned() || seed.get<unsigned long long>() > 4294967295ULL)
      in.r.fail(P + ".seed", "expected an integer from 0 to 4294967295, " + json_detail::got(seed));
    m.seed = static_cast<unsigned>(seed.get<unsigned long long>());
  }
  m.volume_ml = in.in_range(j, P, "volume_ml", 0.0, 1e6);
  m.center = in.pt(j, P, "center");
  m.probe_origin = in.pt(j, P, "probe_origin");
  m.probe_axis = in.unit(j, P, "probe_axis");
  const json& sectors = in.r.array(in.member(j, P, "faded_sectors"), P + ".faded_sectors");
  for (size_t k = 0; k < sectors.size(); ++k) {
    const std::string at = P + ".faded_sectors[" + std::to_string(k) + "]";
    PhantomMetadata::Sector s;
    s.name = in.r.string(in.member(sectors[k], at, "name"), at + ".name");
    s.axis = in.unit(sectors[k], at, "axis");
    s.half_angle_deg = in.in_range(sectors[k], at, "half_angle_deg", 0.0, 180.0);
    s.edge_deg = in.in_range(sectors[k], at, "edge_deg", 0.0, 180.0);
    m.faded_sectors.push_back(s);
  }
  const json& spots = in.r.array(in.member(j, P, "calcifications"), P + ".calcifications");
  for (size_t k = 0; k < spots.size(); ++k) {
    const std::string at = P + ".calcifications[" + std::to_string(k) + "]";
    PhantomMetadata::Spot c;
    c.center = in.pt(spots[k], at, "center");
    c.radius_mm = in.in_range(spots[k], at, "radius_mm", 0.0, 1e3);
    m.calcifications.push_back(c);
  }
  if (j.contains("difficulty")) {
    m.difficulty = in.r.string(j["difficulty"], P + ".difficulty");
    if (!parse_difficulty(m.difficulty))
      in.r.fail(P + ".difficulty", "unknown difficulty \"" + m.difficulty + "\" (expected easy, clinical or hard)");
  }
  if (j.contains("visibility")) {
    const std::string V = P + ".visibility";
    const json& v = in.r.object(j["visibility"], V);
    PhantomMetadata::Visibility vis;
    const std::string S = V + ".shape";
    const json& s = in.member(v, V, "shape");
    in.r.object(s, S);
    PhantomShape& sh = vis.shape;
    in.numbers(s, S, kShapeFields, sh);
    sh.lobe_direction = in.unit(s, S, "lobe_direction");
    sh.center = m.center;
    sh.volume_ml = m.volume_ml;
    const std::string G = V + ".grid";
    const json& g = in.member(v, V, "grid");
    in.r.object(g, G);
    vis.grid.origin = in.pt(g, G, "origin");
    vis.grid.spacing = in.pt(g, G, "spacing");
    if (!(vis.grid.spacing.minCoeff() > 0)) in.r.fail(G + ".spacing", "must be > 0 mm on every axis");
    const json& size = in.member(g, G, "size");
    if (!size.is_array() || size.size() != 3) in.r.fail(G + ".size", "expected [ni, nj, nk], " + json_detail::got(size));
    for (size_t a = 0; a < 3; ++a) vis.grid.size[a] = in.r.integer(size[a], G + ".size[" + std::to_string(a) + "]", 1, 100000);
    const json& dir = in.member(g, G, "direction");
    if (!dir.is_array() || dir.size() != 3)
      in.r.fail(G + ".direction", "expected 3 columns [[x, y, z], [x, y, z], [x, y, z]], " + json_detail::got(dir));
    for (size_t a = 0; a < 3; ++a)
      vis.grid.direction.col(static_cast<Eigen::Index>(a)) = in.r.point(dir[a], G + ".direction[" + std::to_string(a) + "]");
    const Eigen::Matrix3d& D = vis.grid.direction;
    if ((D.transpose() * D - Eigen::Matrix3d::Identity()).norm() > 1e-6 || D.determinant() < 0)
      in.r.fail(G + ".direction", "must be a rotation (orthonormal columns, determinant 1)");
    in.numbers(v, V, kVisibilityFields, vis);
    m.visibility = vis;
  }
  return m;
}

PhantomMetadata phantom_metadata_of(const Session& session, const std::string& source) {
  const auto it = session.extra.find("phantom");
  if (it == session.extra.end())
    throw FileError(source, "no \"phantom\" field (not a session written by `trusmesh phantom`)");
  return parse_phantom_metadata(it->second, source);
}

PhantomMetadata read_phantom_metadata(const std::string& path) {
  return phantom_metadata_of(read_session(path), path);
}

}  // namespace trusmesh::io
