// io/markups_json.cpp — 3D Slicer markups curves <-> trusmesh contours.
//
// What Slicer does (vtkMRMLMarkupsJsonStorageNode, Slicer 5): a file is
// {"@schema": ".../markups-schema-v1.0.3.json#", "markups": [...]}, each
// markup {"type", "coordinateSystem" (default "LPS"), "coordinateUnits"
// ("mm", or a coded entry [value, "UCUM", meaning]), "controlPoints": [{"id",
// "label", "position": [x, y, z], "positionStatus", ...}], ...}. Positions
// are in the named coordinate system; RAS = LPS with x and y negated. Slicer
// accepts any schema v1.x.y; it writes one markup per file but reads files
// with several. A control point whose positionStatus is "undefined",
// "preview" or "missing" has no usable position (Slicer writes "position": ""
// for it).
#include "io/markups_json.h"

#include "core/session/text.h"
#include "io/json_util.h"
#include "io/session_json.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace trusmesh::io {
namespace {

using json_detail::got;
using json_detail::json;
using json_detail::kAbsurdMm;
using json_detail::Reader;

// What Slicer 5 writes (the "master" URL is an identifier, see the header).
constexpr const char* kSchema =
    "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/"
    "markups-schema-v1.0.3.json#";
constexpr int kSchemaMajor = 1;


/// Parses "...markups-schema-vMAJOR.MINOR.PATCH.json#" (case-insensitive, any
/// number of trailing '#'); false if `schema` is not such an identifier.
bool schema_version(const std::string& schema, long& major, std::string& version) {
  const std::string s = to_lower(schema);
  const std::string key = "markups-schema-v";
  const size_t at = s.rfind(key);
  if (at == std::string::npos) return false;
  size_t i = at + key.size();
  std::vector<long> parts;
  while (parts.size() < 3) {
    const size_t start = i;
    long n = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])) && i - start < 9) n = n * 10 + (s[i++] - '0');
    if (i == start) return false;
    parts.push_back(n);
    if (parts.size() < 3) {
      if (i >= s.size() || s[i] != '.') return false;
      ++i;
    }
  }
  if (s.compare(i, 5, ".json") != 0) return false;
  i += 5;
  while (i < s.size() && s[i] == '#') ++i;
  if (i != s.size()) return false;
  major = parts[0];
  version = std::to_string(parts[0]) + "." + std::to_string(parts[1]) + "." + std::to_string(parts[2]);
  return true;
}

/// LPS <-> RAS (the same flip both ways; io/space.h).
Eigen::Vector3d flip(const Eigen::Vector3d& p, Space space) { return in_space(p, space); }

Space read_space(const Reader& r, const json& m, const std::string& path) {
  if (!m.contains("coordinateSystem")) return Space::LPS;  // Slicer's default for files
  const json& v = m.at("coordinateSystem");
  const std::string p = path + ".coordinateSystem";
  if (!v.is_string()) r.fail(p, "expected \"LPS\" or \"RAS\", " + got(v));
  const std::string s = to_lower(v.get<std::string>());
  if (s == "lps") return Space::LPS;
  if (s == "ras") return Space::RAS;
  r.fail(p, "expected \"LPS\" or \"RAS\", " + got(v));
}

void check_units(const Reader& r, const json& m, const std::string& path) {
  if (!m.contains("coordinateUnits")) return;
  const json& v = m.at("coordinateUnits");
  const std::string p = path + ".coordinateUnits";
  // A plain unit ("mm") or a coded entry ["mm", "UCUM", "millimeter"].
  const json* code = &v;
  if (v.is_array() && !v.empty()) code = &v[0];
  if (code->is_string() && code->get<std::string>() == "mm") return;
  r.fail(p, "only \"mm\" is supported, " + got(v));
}

/// The "trusmesh" member written by serialize_markups: {"contour_id",
/// "uncertainty_mm" (only if the contour has one), "plane"}.
void read_trusmesh(const Reader& r, const json& t, const std::string& path, Space space, Contour& c, bool& has_id) {
  r.object(t, path);
  if (t.contains("contour_id")) {
    c.id = r.integer(t.at("contour_id"), path + ".contour_id", 1, INT_MAX);
    has_id = true;
  }
  if (t.contains("uncertainty_mm"))
    c.uncertainty_mm = r.number_at_least(t.at("uncertainty_mm"), path + ".uncertainty_mm", 0, false);
  if (t.contains("plane")) {
    const std::string pp = path + ".plane";
    const json& p = r.object(t.at("plane"), pp);
    if (!p.contains("origin")) r.fail(pp + ".origin", "missing");
    if (!p.contains("normal")) r.fail(pp + ".normal", "missing");
    Plane plane;
    plane.origin = flip(r.point(p.at("origin"), pp + ".origin"), space);
    plane.normal = flip(r.point(p.at("normal"), pp + ".normal"), space);
    const double len = plane.normal.norm();
    if (!(len > 1e-12)) r.fail(pp + ".normal", "zero length (a plane needs a direction)");
    if (std::abs(len - 1.0) > 1e-12) plane.normal /= len;
    c.plane = plane;
  }
}

Contour read_curve(const Reader& r, const json& m, const std::string& path, bool& has_id) {
  r.object(m, path);
  if (!m.contains("type")) r.fail(path + ".type", "missing (expected \"Curve\" or \"ClosedCurve\")");
  const json& type = m.at("type");
  Contour c;
  if (type == "Curve")
    c.closed = false;
  else if (type == "ClosedCurve")
    c.closed = true;
  else if (type.is_string())
    r.fail(path + ".type", "a \"" + type.get<std::string>().substr(0, 40) +
                               "\" markup is not a contour (expected \"Curve\" or \"ClosedCurve\")");
  else
    r.fail(path + ".type", "expected \"Curve\" or \"ClosedCurve\", " + got(type));
  const Space space = read_space(r, m, path);
  check_units(r, m, path);

  const std::string cps = path + ".controlPoints";
  if (!m.contains("controlPoints")) r.fail(cps, "missing (a curve needs its control points)");
  const json& points = r.array(m.at("controlPoints"), cps);
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string cp = cps + "[" + std::to_string(i) + "]";
    const json& point = r.object(points[i], cp);
    if (point.contains("positionStatus")) {
      const std::string ps = cp + ".positionStatus";
      const std::string status = r.string(point.at("positionStatus"), ps);
      if (status == "undefined" || status == "preview" || status == "missing") continue;  // no position to use
      if (status != "defined")
        r.fail(ps, "expected \"defined\", \"preview\", \"undefined\" or \"missing\", " + got(point.at("positionStatus")));
    }
    if (!point.contains("position")) r.fail(cp + ".position", "missing");
    c.points.push_back(flip(r.point(point.at("position"), cp + ".position"), space));
  }
  if (c.points.size() < 2)
    r.fail(cps, "a contour needs at least 2 points with a defined position, got " + std::to_string(c.points.size()));
  if (m.contains("trusmesh")) read_trusmesh(r, m.at("trusmesh"), path + ".trusmesh", space, c, has_id);
  return c;
}

// ---------------------------------------------------------------- writing

/// Pretty JSON where an object or array without nested objects goes on one
/// line, so that a control point reads one per line.
void pretty(std::ostream& out, const json& v, int indent) {
  const auto flat = [](const json& x) {
    if (x.is_array()) return std::none_of(x.begin(), x.end(), [](const json& e) { return e.is_structured(); });
    if (x.is_object())
      return std::none_of(x.begin(), x.end(), [](const json& e) {
        return e.is_object() || (e.is_array() && std::any_of(e.begin(), e.end(), [](const json& f) { return f.is_structured(); }));
      });
    return true;
  };
  const std::string pad(static_cast<size_t>(indent) * 2, ' '), inner(static_cast<size_t>(indent + 1) * 2, ' ');
  if (!v.is_structured() || v.empty()) {
    out << v.dump();
    return;
  }
  const bool object = v.is_object();
  if (flat(v) && (!object || indent >= 3)) {  // control points (depth 3) and coordinate triples
    out << (object ? "{" : "[");
    size_t i = 0;
    for (const auto& item : v.items()) {
      out << (i++ ? ", " : "");
      if (object) out << json(item.key()).dump() << ": ";
      pretty(out, item.value(), indent + 1);
    }
    out << (object ? "}" : "]");
    return;
  }
  out << (object ? "{\n" : "[\n");
  size_t i = 0;
  for (const auto& item : v.items()) {
    out << inner;
    if (object) out << json(item.key()).dump() << ": ";
    pretty(out, item.value(), indent + 1);
    out << (++i < v.size() ? ",\n" : "\n");
  }
  out << pad << (object ? "}" : "]");
}

json point_json(const Eigen::Vector3d& p, Space space, const std::string& what) {
  if (!p.allFinite()) throw std::invalid_argument("cannot save the markups: " + what + " is not finite");
  if (p.cwiseAbs().maxCoeff() > kAbsurdMm)
    throw std::invalid_argument("cannot save the markups: " + what + " is beyond +-1e5 mm");
  const Eigen::Vector3d q = flip(p, space);
  return json::array({q.x(), q.y(), q.z()});
}

json markups_json(const Session& s, Space space) {
  json markups = json::array();
  std::set<int> ids;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    const Contour& c = s.contours[i];
    const std::string name = "contours[" + std::to_string(i) + "]";
    if (c.id <= 0)
      throw std::invalid_argument("cannot save the markups: " + name + " has id " + std::to_string(c.id) + " (must be > 0)");
    if (!ids.insert(c.id).second)
      throw std::invalid_argument("cannot save the markups: " + name + " repeats id " + std::to_string(c.id));
    if (c.points.size() < 2)
      throw std::invalid_argument("cannot save the markups: " + name + " has " + std::to_string(c.points.size()) +
                                  " point(s); a curve needs at least 2");
    const std::string label = "contour-" + std::to_string(c.id);
    json m = json::object();
    m["type"] = c.closed ? "ClosedCurve" : "Curve";
    m["name"] = label;
    m["coordinateSystem"] = space_name(space);
    m["coordinateUnits"] = "mm";
    m["locked"] = false;
    m["fixedNumberOfControlPoints"] = false;
    m["labelFormat"] = "%N-%d";
    m["lastUsedControlPointNumber"] = c.points.size();
    json points = json::array();
    for (size_t k = 0; k < c.points.size(); ++k) {
      json cp = json::object();
      cp["id"] = std::to_string(k + 1);
      cp["label"] = label + "-" + std::to_string(k + 1);
      cp["position"] = point_json(c.points[k], space, name + ".points[" + std::to_string(k) + "]");
      cp["positionStatus"] = "defined";
      points.push_back(cp);
    }
    m["controlPoints"] = points;
    m["measurements"] = json::array();
    json t = json::object();
    t["contour_id"] = c.id;
    if (c.uncertainty_mm) {
      if (!std::isfinite(*c.uncertainty_mm) || !(*c.uncertainty_mm >= 0))
        throw std::invalid_argument("cannot save the markups: " + name + ".uncertainty_mm is negative or not finite");
      t["uncertainty_mm"] = *c.uncertainty_mm;
    }
    if (c.plane) {
      if (!c.plane->normal.allFinite() || !(c.plane->normal.norm() > 1e-12))
        throw std::invalid_argument("cannot save the markups: " + name + ".plane.normal is zero or not finite");
      json p = json::object();
      p["origin"] = point_json(c.plane->origin, space, name + ".plane.origin");
      p["normal"] = point_json(c.plane->normal, space, name + ".plane.normal");
      t["plane"] = p;
    }
    m["trusmesh"] = t;
    markups.push_back(m);
  }
  json root = json::object();
  root["@schema"] = kSchema;
  root["markups"] = markups;
  return root;
}

}  // namespace

bool is_markups_path(const std::string& path) { return ends_with_lower(path, ".mrk.json"); }

bool looks_like_markups(const std::string& text) {
  try {
    // Cheap refusals first: not JSON-looking, or too deep to be either.
    const size_t first = text.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || text[first] != '{') return false;
    const json root = json_detail::parse_json(text, "", "JSON");
    return root.is_object() && root.contains("markups") && !root.contains("format");
  } catch (const std::exception&) {
    return false;
  }
}

Session parse_markups(const std::string& json_text, const std::string& source_name) {
  const Reader r(source_name);
  const json root = json_detail::parse_json(json_text, source_name, "3D Slicer markups, JSON");
  if (!root.is_object()) r.fail("", "expected a JSON object at the top level, " + got(root));
  if (root.contains("@schema")) {
    const json& schema = root.at("@schema");
    long major = 0;
    std::string version;
    if (!schema.is_string() || !schema_version(schema.get<std::string>(), major, version))
      r.fail("@schema", "expected a 3D Slicer markups schema (\"...markups-schema-v1.x.y.json#\"), " + got(schema));
    if (major > kSchemaMajor)
      r.fail("@schema", "markups schema version " + version + " is newer than this program understands (1.x); update trusmesh");
    if (major < 1) r.fail("@schema", "unknown markups schema version " + version + " (expected 1.x)");
  }
  if (!root.contains("markups")) r.fail("markups", "missing (is this a 3D Slicer markups file?)");
  const json& markups = r.array(root.at("markups"), "markups");

  Session s;
  std::map<int, size_t> owner;
  std::vector<bool> has_id;
  for (size_t i = 0; i < markups.size(); ++i) {
    const std::string path = "markups[" + std::to_string(i) + "]";
    bool id = false;
    Contour c = read_curve(r, markups[i], path, id);
    has_id.push_back(id);
    if (id) {
      auto [it, fresh] = owner.emplace(c.id, i);
      if (!fresh)
        r.fail(path + ".trusmesh.contour_id",
               "duplicate id " + std::to_string(c.id) + " (also markups[" + std::to_string(it->second) + "])");
    }
    s.contours.push_back(std::move(c));
  }
  int next_id = owner.empty() ? 1 : owner.rbegin()->first + 1;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    if (has_id[i]) continue;
    if (next_id == INT_MAX) r.fail("markups[" + std::to_string(i) + "]", "no free contour id left");
    s.contours[i].id = next_id++;
  }
  return s;
}

Session read_markups(const std::string& path) { return parse_markups(read_text_file(path), path); }

std::string serialize_markups(const Session& session, Space space) {
  std::ostringstream out;
  pretty(out, markups_json(session, space), 0);
  out << "\n";
  return out.str();
}

void write_markups(const std::string& path, const Session& session, Space space) {
  const std::string text = serialize_markups(session, space);  // before touching the file
  write_text_atomically(path, text);
}

Session read_contours(const std::string& path) {
  if (is_markups_path(path)) return read_markups(path);
  const std::string text = read_text_file(path);
  if (looks_like_markups(text)) return parse_markups(text, path);
  return parse_session(text, path);
}

}  // namespace trusmesh::io
