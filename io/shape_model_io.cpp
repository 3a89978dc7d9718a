// io/shape_model_io.cpp — see shape_model_io.h.
#include "io/shape_model_io.h"

#include "io/json_util.h"

#include <cmath>
#include <mutex>

namespace trusmesh::io {

namespace {

using json_detail::json;

constexpr const char* kFormat = "trusmesh.shape-model";

double round_to(double x, double step) {
  const double r = std::round(x / step) * step;
  return r == 0 ? 0.0 : r;  // no "-0"
}

}  // namespace

std::string shape_model_to_json(const ShapeModelFile& f) {
  const vspring::ShapeModel& m = f.model;
  m.validate();
  json j;
  j["format"] = kFormat;
  j["version"] = ShapeModelFile::kFormatVersion;
  j["name"] = f.name;
  j["licence"] = f.licence;
  j["attribution"] = f.attribution;
  j["training"] = f.training;
  json src = json::array();
  for (const ModelSource& s : f.sources) src.push_back({{"name", s.name}, {"sha256", s.sha256}});
  j["sources"] = src;
  j["resolution"] = m.resolution;
  j["training_shapes"] = m.training_shapes;
  j["log_size_mean"] = round_to(m.log_size_mean, 1e-9);
  j["log_size_sd"] = round_to(m.log_size_sd, 1e-9);
  j["residual_variance_mm2"] = round_to(m.residual_variance, 1e-9);
  json var = json::array();
  for (Eigen::Index k = 0; k < m.variances.size(); ++k) var.push_back(round_to(m.variances(k), 1e-9));
  j["variances_mm2"] = var;
  json faces = json::array();
  for (Eigen::Index f2 = 0; f2 < m.F.rows(); ++f2) faces.push_back({m.F(f2, 0), m.F(f2, 1), m.F(f2, 2), m.F(f2, 3)});
  j["faces"] = faces;
  json mean = json::array();
  for (Eigen::Index i = 0; i < m.mean.rows(); ++i)
    mean.push_back({round_to(m.mean(i, 0), 1e-6), round_to(m.mean(i, 1), 1e-6), round_to(m.mean(i, 2), 1e-6)});
  j["mean_mm"] = mean;
  json modes = json::array();
  for (Eigen::Index k = 0; k < m.modes.cols(); ++k) {
    json col = json::array();
    for (Eigen::Index r = 0; r < m.modes.rows(); ++r) col.push_back(round_to(m.modes(r, k), 1e-6));
    modes.push_back(col);
  }
  j["modes"] = modes;
  return j.dump(1) + "\n";
}

void write_shape_model(const std::string& path, const ShapeModelFile& file) {
  write_text_atomically(path, shape_model_to_json(file));
}

ShapeModelFile shape_model_from_json(const std::string& text, const std::string& source) {
  const json j = json_detail::parse_json(text, source, "a trusmesh shape model (JSON)");
  const json_detail::Reader rd(source);
  rd.object(j, "");
  auto need = [&](const char* key) -> const json& {
    if (!j.contains(key)) rd.fail("", std::string("missing \"") + key + "\"");
    return j.at(key);
  };
  const std::string format = rd.string(need("format"), "format");
  if (format != kFormat) rd.fail("format", "expected \"" + std::string(kFormat) + "\", got \"" + format + "\"");
  const int version = rd.integer(need("version"), "version", 1, INT_MAX);
  if (version > ShapeModelFile::kFormatVersion)
    rd.fail("version", "version " + std::to_string(version) + " is newer than this trusmesh reads (" +
                           std::to_string(ShapeModelFile::kFormatVersion) + ")");
  ShapeModelFile f;
  f.name = j.contains("name") ? rd.string(j.at("name"), "name") : "";
  f.licence = j.contains("licence") ? rd.string(j.at("licence"), "licence") : "";
  f.attribution = j.contains("attribution") ? rd.string(j.at("attribution"), "attribution") : "";
  f.training = j.contains("training") ? rd.string(j.at("training"), "training") : "";
  if (j.contains("sources")) {
    const json& s = rd.array(j.at("sources"), "sources");
    for (size_t i = 0; i < s.size(); ++i) {
      const std::string p = "sources[" + std::to_string(i) + "]";
      rd.object(s[i], p);
      ModelSource ms;
      if (s[i].contains("name")) ms.name = rd.string(s[i].at("name"), p + ".name");
      if (s[i].contains("sha256")) ms.sha256 = rd.string(s[i].at("sha256"), p + ".sha256");
      f.sources.push_back(ms);
    }
  }
  vspring::ShapeModel& m = f.model;
  m.resolution = rd.integer(need("resolution"), "resolution", 1, 64);
  m.training_shapes = j.contains("training_shapes") ? rd.integer(j.at("training_shapes"), "training_shapes", 1, INT_MAX) : 0;
  m.log_size_mean = rd.number(need("log_size_mean"), "log_size_mean");
  m.log_size_sd = rd.number_at_least(need("log_size_sd"), "log_size_sd", 0, false);
  m.residual_variance = j.contains("residual_variance_mm2") ? rd.number_at_least(j.at("residual_variance_mm2"), "residual_variance_mm2", 0, false) : 0;
  const long long nv = 6LL * m.resolution * m.resolution + 2, nf = 6LL * m.resolution * m.resolution;
  const json& mean = rd.array(need("mean_mm"), "mean_mm");
  if (static_cast<long long>(mean.size()) != nv)
    rd.fail("mean_mm", std::to_string(mean.size()) + " vertices; resolution " + std::to_string(m.resolution) + " needs " + std::to_string(nv));
  m.mean.resize(static_cast<Eigen::Index>(nv), 3);
  for (size_t i = 0; i < mean.size(); ++i) m.mean.row(static_cast<Eigen::Index>(i)) = rd.point(mean[i], "mean_mm[" + std::to_string(i) + "]").transpose();
  const json& faces = rd.array(need("faces"), "faces");
  if (static_cast<long long>(faces.size()) != nf)
    rd.fail("faces", std::to_string(faces.size()) + " faces; resolution " + std::to_string(m.resolution) + " needs " + std::to_string(nf));
  m.F.resize(static_cast<Eigen::Index>(nf), 4);
  for (size_t i = 0; i < faces.size(); ++i) {
    const std::string p = "faces[" + std::to_string(i) + "]";
    if (!faces[i].is_array() || faces[i].size() != 4) rd.fail(p, "expected 4 vertex indices, " + json_detail::got(faces[i]));
    for (int k = 0; k < 4; ++k)
      m.F(static_cast<Eigen::Index>(i), k) = rd.integer(faces[i][static_cast<size_t>(k)], p + "[" + std::to_string(k) + "]", 0, nv - 1);
  }
  const json& var = rd.array(need("variances_mm2"), "variances_mm2");
  const json& modes = rd.array(need("modes"), "modes");
  if (modes.size() != var.size())
    rd.fail("modes", std::to_string(modes.size()) + " modes for " + std::to_string(var.size()) + " variances");
  m.variances.resize(static_cast<Eigen::Index>(var.size()));
  for (size_t k = 0; k < var.size(); ++k)
    m.variances(static_cast<Eigen::Index>(k)) = rd.number_at_least(var[k], "variances_mm2[" + std::to_string(k) + "]", 0, true);
  m.modes.resize(static_cast<Eigen::Index>(3 * nv), static_cast<Eigen::Index>(modes.size()));
  for (size_t k = 0; k < modes.size(); ++k) {
    const std::string p = "modes[" + std::to_string(k) + "]";
    const json& col = rd.array(modes[k], p);
    if (static_cast<long long>(col.size()) != 3 * nv)
      rd.fail(p, std::to_string(col.size()) + " numbers; 3 x " + std::to_string(nv) + " vertices = " + std::to_string(3 * nv));
    for (size_t r = 0; r < col.size(); ++r) m.modes(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = rd.number(col[r], p + "[" + std::to_string(r) + "]");
  }
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    rd.fail("", e.what());
  }
  return f;
}

ShapeModelFile read_shape_model(const std::string& path) { return shape_model_from_json(read_text_file(path), path); }

// The compiled-in copy (generated by io/CMakeLists.txt from data/models/).
extern const char* const kShippedShapeModelJson;

std::shared_ptr<const ShapeModelFile> shipped_shape_model() {
  static std::once_flag once;
  static std::shared_ptr<const ShapeModelFile> model;
  std::call_once(once, [] {
    if (kShippedShapeModelJson[0] != '\0')
      model = std::make_shared<const ShapeModelFile>(shape_model_from_json(kShippedShapeModelJson, "data/models/prostate-msd16.json (shipped)"));
  });
  return model;
}

std::shared_ptr<const vspring::ShapeModel> shipped_prior() {
  static const std::shared_ptr<const vspring::ShapeModel> p = [] {
    const auto f = shipped_shape_model();
    return f ? std::shared_ptr<const vspring::ShapeModel>(f, &f->model) : nullptr;
  }();
  return p;
}

std::string shipped_shape_model_label() { return "prostate-msd16 (shipped)"; }

}  // namespace trusmesh::io
