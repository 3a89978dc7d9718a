#include "io/session_json.h"

#include "core/session/text.h"
#include "io/json_util.h"
#include "io/shape_model_io.h"
#include "core/assist/speckle_filter.h"

#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace trusmesh::io {
namespace {

using json_detail::got;
using json_detail::json;
using json_detail::Reader;

constexpr const char* kFormat = "trusmesh.session";

const std::set<std::string> kTopKeys = {"format", "version", "units", "image", "display", "uncertainty_mm", "contours", "fit"};
const std::set<std::string> kImageKeys = {"path", "sha256"};
const std::set<std::string> kDisplayKeys = {"window", "level", "speckle"};
const std::set<std::string> kContourKeys = {"id", "closed", "source", "uncertainty_mm", "plane", "points", "confidence"};
const std::set<std::string> kFitKeys = {"resolution",        "levels",         "normal_spring",  "tangential_spring",
                                        "external_spring",   "sample_spacing_mm", "tolerance_mm", "max_iterations",
                                        "robust",            "robust_scale_mm",
                                        "consensus_window_mm", "prior",           "prior_weight"};

// ---------------------------------------------------------------- reading

void read_fit(const Reader& r, const json& fit, vspring::FitOptions& o) {
  const auto get = [&](const char* key) -> const json* { return fit.contains(key) ? &fit.at(key) : nullptr; };
  const auto path = [](const char* key) { return std::string("fit.") + key; };
  if (auto v = get("resolution")) o.resolution = r.integer(*v, path("resolution"), 1, 64);
  if (auto v = get("levels")) o.levels = r.integer(*v, path("levels"), 0, 3);
  if (auto v = get("normal_spring")) o.normal_spring = r.number_at_least(*v, path("normal_spring"), 0, false);
  if (auto v = get("tangential_spring")) o.tangential_spring = r.number_at_least(*v, path("tangential_spring"), 0, false);
  if (auto v = get("external_spring")) o.external_spring = r.number_at_least(*v, path("external_spring"), 0, false);
  if (auto v = get("sample_spacing_mm")) o.sample_spacing_mm = r.number_at_least(*v, path("sample_spacing_mm"), 0, true);
  if (auto v = get("tolerance_mm")) o.tolerance_mm = r.number_at_least(*v, path("tolerance_mm"), 0, true);
  if (auto v = get("max_iterations")) o.max_iterations = r.integer(*v, path("max_iterations"), 1, INT_MAX);
  if (auto v = get("robust")) o.robust = r.boolean(*v, path("robust"));
  if (auto v = get("robust_scale_mm")) o.robust_scale_mm = r.number_at_least(*v, path("robust_scale_mm"), 0, true);
  if (auto v = get("consensus_window_mm")) o.consensus_window_mm = r.number_at_least(*v, path("consensus_window_mm"), 0, true);
  // The anatomical prior: "shipped" (the model built in) or "none" (absent:
  // none). A model file is a command-line choice (trusmesh fit --prior FILE).
  if (auto v = get("prior")) {
    const std::string name = r.string(*v, path("prior"));
    if (name == "shipped") {
      o.prior = shipped_prior();
      if (!o.prior) r.fail(path("prior"), "\"shipped\": this build of trusmesh has no shipped shape model");
    } else if (name == "none") {
      o.prior = nullptr;
    } else {
      r.fail(path("prior"), "expected \"shipped\" or \"none\", got \"" + name + "\"");
    }
  }
  if (auto v = get("prior_weight")) o.prior_weight = r.number_at_least(*v, path("prior_weight"), 0, false);
}

Contour read_contour(const Reader& r, const json& c, const std::string& path) {
  r.object(c, path);
  Contour out;
  if (c.contains("closed")) out.closed = r.boolean(c.at("closed"), path + ".closed");
  if (c.contains("source")) {
    const std::string name = r.string(c.at("source"), path + ".source");
    ContourSource src;
    if (!parse_contour_source(name, src))
      r.fail(path + ".source", "expected \"hand\", \"snapped\" or \"proposed\", got \"" + name + "\"");
    out.source = src;
  }
  if (c.contains("uncertainty_mm")) out.uncertainty_mm = r.number_at_least(c.at("uncertainty_mm"), path + ".uncertainty_mm", 0, false);
  if (c.contains("plane")) {
    const std::string pp = path + ".plane";
    const json& p = r.object(c.at("plane"), pp);
    if (!p.contains("origin")) r.fail(pp + ".origin", "missing");
    if (!p.contains("normal")) r.fail(pp + ".normal", "missing");
    Plane plane;
    plane.origin = r.point(p.at("origin"), pp + ".origin");
    plane.normal = r.point(p.at("normal"), pp + ".normal");
    const double len = plane.normal.norm();
    if (!(len > 1e-12)) r.fail(pp + ".normal", "zero length (a plane needs a direction)");
    if (std::abs(len - 1.0) > 1e-12) plane.normal /= len;  // keep unit normals bit-exact
    out.plane = plane;
  }
  if (!c.contains("points")) r.fail(path + ".points", "missing");
  const json& pts = r.array(c.at("points"), path + ".points");
  if (pts.size() < 2)
    r.fail(path + ".points", "a contour needs at least 2 points, got " + std::to_string(pts.size()));
  out.points.reserve(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) out.points.push_back(r.point(pts[i], path + ".points[" + std::to_string(i) + "]"));
  if (c.contains("confidence")) {
    const std::string cp = path + ".confidence";
    const json& conf = r.array(c.at("confidence"), cp);
    if (conf.size() != pts.size())
      r.fail(cp, "expected " + std::to_string(pts.size()) + " values (one per point), got " + std::to_string(conf.size()));
    out.confidence.reserve(conf.size());
    for (size_t i = 0; i < conf.size(); ++i) {
      const std::string ip = cp + "[" + std::to_string(i) + "]";
      const double x = r.number(conf[i], ip);
      if (!(x >= 0 && x <= 1)) r.fail(ip, "must be from 0 to 1, got " + json_detail::fmt(x));
      out.confidence.push_back(x);
    }
  }
  out.extra = Reader::extras(c, kContourKeys);
  return out;
}

// ---------------------------------------------------------------- writing

/// Pretty JSON with arrays of scalars on one line ("[x, y, z]"), so a
/// contour's points read one per line.
void pretty(std::ostream& out, const json& v, int indent) {
  const std::string pad(static_cast<size_t>(indent) * 2, ' '), inner(static_cast<size_t>(indent + 1) * 2, ' ');
  if (v.is_object()) {
    if (v.empty()) { out << "{}"; return; }
    out << "{\n";
    size_t i = 0;
    for (const auto& item : v.items()) {
      out << inner << json(item.key()).dump() << ": ";
      pretty(out, item.value(), indent + 1);
      out << (++i < v.size() ? ",\n" : "\n");
    }
    out << pad << "}";
  } else if (v.is_array()) {
    if (v.empty()) { out << "[]"; return; }
    const bool flat = std::none_of(v.begin(), v.end(), [](const json& e) { return e.is_structured(); });
    if (flat) {
      out << "[";
      for (size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i].dump();
      out << "]";
      return;
    }
    out << "[\n";
    for (size_t i = 0; i < v.size(); ++i) {
      out << inner;
      pretty(out, v[i], indent + 1);
      out << (i + 1 < v.size() ? ",\n" : "\n");
    }
    out << pad << "]";
  } else {
    out << v.dump();
  }
}

json point_json(const Eigen::Vector3d& p, const std::string& what) {
  if (!p.allFinite()) throw std::invalid_argument("cannot save the session: " + what + " is not finite");
  return json::array({p.x(), p.y(), p.z()});
}

void add_extras(json& obj, const ExtraFields& extra, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [key, text] : extra) {
    if (known.count(key))
      throw std::invalid_argument("cannot save the session: kept field '" + key + "' of " + where + " is a known field");
    try {
      obj[key] = json::parse(text);
    } catch (const json::exception&) {
      throw std::invalid_argument("cannot save the session: kept field '" + key + "' of " + where + " is not valid JSON");
    }
  }
}

/// An uncertainty sigma (mm) as written: finite and >= 0, or the session
/// could not be read back.
double uncertainty_value(double mm, const std::string& what) {
  if (!std::isfinite(mm)) throw std::invalid_argument("cannot save the session: " + what + " is not finite");
  if (mm < 0) throw std::invalid_argument("cannot save the session: " + what + " is " + json_detail::fmt(mm) + " (must be >= 0)");
  return mm;
}

/// Every FitOptions field except the observer and uncertainty_mm (a
/// session's default sigma is the top-level "uncertainty_mm", not part of
/// "fit", so that an old session's "fit" object re-saves unchanged).
json fit_json(const vspring::FitOptions& o) {
  json f = json::object();
  f["resolution"] = o.resolution;
  f["levels"] = o.levels;
  f["normal_spring"] = o.normal_spring;
  f["tangential_spring"] = o.tangential_spring;
  f["external_spring"] = o.external_spring;
  f["sample_spacing_mm"] = o.sample_spacing_mm;
  f["tolerance_mm"] = o.tolerance_mm;
  f["max_iterations"] = o.max_iterations;
  f["robust"] = o.robust;
  f["robust_scale_mm"] = o.robust_scale_mm;
  f["consensus_window_mm"] = o.consensus_window_mm;
  // Only when not the default, so that an older session re-saves unchanged.
  if (o.prior) {
    if (o.prior != shipped_prior())
      throw std::invalid_argument("cannot save the session: its shape prior is not the shipped model (a model file is a "
                                  "command-line choice, not a session setting)");
    f["prior"] = "shipped";
  }
  if (o.prior_weight != vspring::FitOptions{}.prior_weight) f["prior_weight"] = o.prior_weight;
  return f;
}

json session_json(const Session& s) {
  json root = json::object();
  root["format"] = kFormat;
  root["version"] = Session::kFormatVersion;
  root["units"] = "mm";
  if (s.image) {
    json img = json::object();
    img["path"] = s.image->path;
    if (!s.image->sha256.empty()) img["sha256"] = s.image->sha256;
    add_extras(img, s.image->extra, kImageKeys, "image");
    root["image"] = img;
  }
  if (s.display) {
    if (!std::isfinite(s.display->window) || !std::isfinite(s.display->level))
      throw std::invalid_argument("cannot save the session: display window/level is not finite");
    json d = json::object();
    d["window"] = s.display->window;
    d["level"] = s.display->level;
    if (s.display->speckle) {  // only when set, so that an older session re-saves unchanged
      try {
        d["speckle"] = speckle_filter_name(parse_speckle_filter(*s.display->speckle));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("cannot save the session: display.speckle: ") + e.what());
      }
    }
    add_extras(d, s.display->extra, kDisplayKeys, "display");
    root["display"] = d;
  }
  if (s.uncertainty_mm) root["uncertainty_mm"] = uncertainty_value(*s.uncertainty_mm, "uncertainty_mm");
  json contours = json::array();
  std::set<int> ids;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    const Contour& c = s.contours[i];
    const std::string name = "contours[" + std::to_string(i) + "]";
    if (c.id <= 0) throw std::invalid_argument("cannot save the session: " + name + " has id " + std::to_string(c.id) + " (must be > 0)");
    if (!ids.insert(c.id).second) throw std::invalid_argument("cannot save the session: " + name + " repeats id " + std::to_string(c.id));
    json cj = json::object();
    cj["id"] = c.id;
    cj["closed"] = c.closed;
    if (c.source) cj["source"] = contour_source_name(*c.source);
    if (c.uncertainty_mm) cj["uncertainty_mm"] = uncertainty_value(*c.uncertainty_mm, name + ".uncertainty_mm");
    if (c.plane) {
      json p = json::object();
      p["origin"] = point_json(c.plane->origin, name + ".plane.origin");
      p["normal"] = point_json(c.plane->normal, name + ".plane.normal");
      cj["plane"] = p;
    }
    json pts = json::array();
    for (size_t k = 0; k < c.points.size(); ++k) pts.push_back(point_json(c.points[k], name + ".points[" + std::to_string(k) + "]"));
    cj["points"] = pts;
    if (!c.confidence.empty()) {
      if (c.confidence.size() != c.points.size())
        throw std::invalid_argument("cannot save the session: " + name + ".confidence has " + std::to_string(c.confidence.size()) +
                                    " values for " + std::to_string(c.points.size()) + " points");
      json conf = json::array();
      for (size_t k = 0; k < c.confidence.size(); ++k) {
        const double x = c.confidence[k];
        if (!(x >= 0 && x <= 1))  // also NaN
          throw std::invalid_argument("cannot save the session: " + name + ".confidence[" + std::to_string(k) + "] is " +
                                      (std::isfinite(x) ? json_detail::fmt(x) : std::string("not finite")) +
                                      " (must be from 0 to 1)");
        conf.push_back(x);
      }
      cj["confidence"] = conf;
    }
    add_extras(cj, c.extra, kContourKeys, name);
    contours.push_back(cj);
  }
  root["contours"] = contours;
  if (s.has_fit) {
    json f = fit_json(s.fit);
    add_extras(f, s.fit_extra, kFitKeys, "fit");
    root["fit"] = f;
  }
  add_extras(root, s.extra, kTopKeys, "the session");
  return root;
}

}  // namespace

Session parse_session(const std::string& json_text, const std::string& source_name) {
  const Reader r(source_name);
  const json root = json_detail::parse_json(json_text, source_name, "a trusmesh session, JSON");
  if (!root.is_object()) r.fail("", "expected a JSON object at the top level, " + got(root));

  if (!root.contains("format")) r.fail("format", "missing; expected \"trusmesh.session\" (is this a trusmesh session file?)");
  if (!root.at("format").is_string() || root.at("format").get<std::string>() != kFormat)
    r.fail("format", "expected \"trusmesh.session\", " + got(root.at("format")));

  if (!root.contains("version")) r.fail("version", "missing (expected 1)");
  const json& version = root.at("version");
  if (!version.is_number_integer()) r.fail("version", "expected an integer, " + got(version));
  if (version.is_number_unsigned() ? version.get<unsigned long long>() > static_cast<unsigned long long>(Session::kFormatVersion)
                                   : version.get<long long>() > Session::kFormatVersion)
    r.fail("version", "this file is version " + version.dump() + ", newer than this program understands (" +
                          std::to_string(Session::kFormatVersion) + "); update trusmesh");
  if (version.get<long long>() < 1) r.fail("version", "expected 1, " + got(version));

  if (root.contains("units")) {
    const json& u = root.at("units");
    if (!u.is_string() || u.get<std::string>() != "mm") r.fail("units", "only \"mm\" is supported, " + got(u));
  }

  Session s;
  if (root.contains("image")) {
    const json& img = r.object(root.at("image"), "image");
    ImageRef ref;
    if (!img.contains("path")) r.fail("image.path", "missing");
    ref.path = r.string(img.at("path"), "image.path");
    if (ref.path.empty()) r.fail("image.path", "empty");
    if (img.contains("sha256")) {
      ref.sha256 = r.string(img.at("sha256"), "image.sha256");
      ref.sha256 = to_lower(ref.sha256);
      const bool hex = std::all_of(ref.sha256.begin(), ref.sha256.end(), [](unsigned char c) { return std::isxdigit(c); });
      if (!ref.sha256.empty() && (ref.sha256.size() != 64 || !hex))
        r.fail("image.sha256", "expected 64 hexadecimal digits, " + got(img.at("sha256")));
    }
    ref.extra = Reader::extras(img, kImageKeys);
    s.image = ref;
  }
  if (root.contains("display")) {
    const json& d = r.object(root.at("display"), "display");
    Display disp;
    if (d.contains("window")) disp.window = r.number_at_least(d.at("window"), "display.window", 0, true);
    if (d.contains("level")) disp.level = r.number(d.at("level"), "display.level");
    if (d.contains("speckle")) {
      const std::string name = r.string(d.at("speckle"), "display.speckle");
      try {
        disp.speckle = speckle_filter_name(parse_speckle_filter(name));
      } catch (const std::invalid_argument&) {
        r.fail("display.speckle", "expected \"off\", \"median\", \"curvature-flow\" or \"anisotropic-diffusion\", got \"" +
                                      name + "\"");
      }
    }
    disp.extra = Reader::extras(d, kDisplayKeys);
    s.display = disp;
  }
  if (root.contains("uncertainty_mm")) s.uncertainty_mm = r.number_at_least(root.at("uncertainty_mm"), "uncertainty_mm", 0, false);

  if (!root.contains("contours")) r.fail("contours", "missing (a session without contours has \"contours\": [])");
  const json& contours = r.array(root.at("contours"), "contours");
  std::map<int, size_t> owner;  // id -> index of the contour that has it
  std::vector<bool> has_id;
  for (size_t i = 0; i < contours.size(); ++i) {
    const std::string path = "contours[" + std::to_string(i) + "]";
    Contour c = read_contour(r, contours[i], path);
    has_id.push_back(contours[i].contains("id"));
    if (has_id.back()) {
      c.id = r.integer(contours[i].at("id"), path + ".id", 1, INT_MAX);
      auto [it, fresh] = owner.emplace(c.id, i);
      if (!fresh)
        r.fail(path + ".id", "duplicate id " + std::to_string(c.id) + " (also contours[" + std::to_string(it->second) + "])");
    }
    s.contours.push_back(std::move(c));
  }
  int next_id = owner.empty() ? 1 : owner.rbegin()->first + 1;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    if (has_id[i]) continue;
    if (next_id == INT_MAX) r.fail("contours[" + std::to_string(i) + "].id", "no free id left");
    s.contours[i].id = next_id++;
  }

  if (root.contains("fit")) {
    const json& fit = r.object(root.at("fit"), "fit");
    read_fit(r, fit, s.fit);
    s.has_fit = true;
    s.fit_extra = Reader::extras(fit, kFitKeys);
  }
  s.extra = Reader::extras(root, kTopKeys);
  return s;
}

Session read_session(std::istream& in, const std::string& source_name) {
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw FileError(source_name, "read failed");
  return parse_session(text.str(), source_name);
}

Session read_session(const std::string& path) { return parse_session(read_text_file(path), path); }

std::string serialize_session(const Session& session) {
  std::ostringstream out;
  try {
    pretty(out, session_json(session), 0);
  } catch (const json::exception& e) {  // e.g. a string that is not UTF-8
    throw std::invalid_argument(std::string("cannot save the session: ") + e.what());
  }
  out << "\n";
  return out.str();
}

void write_session(std::ostream& out, const Session& session) {
  out << serialize_session(session);
  if (!out) throw std::runtime_error("cannot write the session to the stream");
}

void write_session(const std::string& path, const Session& session) {
  const std::string text = serialize_session(session);  // before touching the file
  write_text_atomically(path, text);
}

std::string serialize_fit_options(const vspring::FitOptions& options) { return fit_json(options).dump(); }

// ---------------------------------------------------------------- SHA-256

namespace {
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) throw std::runtime_error("SHA-256 unavailable");
  }
  void update(const char* data, size_t n) {
    if (n && EVP_DigestUpdate(ctx_.get(), data, n) != 1) throw std::runtime_error("SHA-256 failed");
  }
  std::string hex() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), md.data(), &len) != 1) throw std::runtime_error("SHA-256 failed");
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < len; ++i) {
      out += digits[md[i] >> 4];
      out += digits[md[i] & 15];
    }
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};
}  // namespace

std::string sha256_hex(const std::string& bytes) {
  Sha256 h;
  h.update(bytes.data(), bytes.size());
  return h.hex();
}

std::string sha256_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading (permissions?)");
  Sha256 h;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.update(buf.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw FileError(path, "read failed");
  return h.hex();
}

}  // namespace trusmesh::io
