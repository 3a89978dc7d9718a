// io/mesh/ply.cpp — PLY by hand. In VTK 9.1 vtkPLYReader always produces
// float32 points and vtkPLYWriter always writes "property float x", so a
// round trip through VTK would move every vertex by up to ~1e-7 relative.
// PLY is a text header over a fixed-layout body: written here as
// binary_little_endian with "property double", read in any variant a tool
// may write, every count bounded by the data's size before allocating.
#include "io/mesh/ply.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

namespace trusmesh::io::mesh {
namespace {

void put_le32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out += static_cast<char>((v >> (8 * b)) & 0xFF);
}
void put_le_double(std::string& out, double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, 8);
  for (int b = 0; b < 8; ++b) out += static_cast<char>((bits >> (8 * b)) & 0xFF);
}

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type(std::string_view name, PlyType& t) {
  static const std::pair<const char*, PlyType> table[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, v] : table)
    if (name == n) {
      t = v;
      return true;
    }
  return false;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8;  // lists only
  PlyType type = PlyType::Float32;      // scalar type, or the list's item type
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Reads the values of a PLY body, binary or ASCII, with bounds checks.
class PlyBody {
 public:
  PlyBody(const std::string& name, std::string_view data, int format) : path_(name), data_(data), format_(format) {}

  bool ascii() const { return format_ == 0; }
  size_t remaining() const { return data_.size() - pos_; }

  double value(PlyType t) {
    if (ascii()) return ascii_value(t);
    const size_t n = ply_size(t);
    if (remaining() < n) truncated();
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (format_ == 2) std::reverse(b, b + n);  // big endian -> host (little endian assumed below)
    return decode_le(b, t);
  }

  [[noreturn]] void truncated() const {
    throw FileError(path_, "PLY data ends early (truncated file?)");
  }

 private:
  static double decode_le(const unsigned char* b, PlyType t) {
    std::uint64_t u = 0;
    for (size_t i = 0; i < ply_size(t); ++i) u |= static_cast<std::uint64_t>(b[i]) << (8 * i);
    switch (t) {
      case PlyType::Int8: return static_cast<std::int8_t>(u);
      case PlyType::UInt8: return static_cast<std::uint8_t>(u);
      case PlyType::Int16: return static_cast<std::int16_t>(u);
      case PlyType::UInt16: return static_cast<std::uint16_t>(u);
      case PlyType::Int32: return static_cast<std::int32_t>(u);
      case PlyType::UInt32: return static_cast<std::uint32_t>(u);
      case PlyType::Float32: {
        const auto bits = static_cast<std::uint32_t>(u);
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
      }
      case PlyType::Float64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0;
  }

  double ascii_value(PlyType t) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    if (end == pos_) truncated();
    const std::string_view tok = data_.substr(pos_, end - pos_);
    pos_ = end;
    double x = 0;
    if (t == PlyType::Float32 || t == PlyType::Float64) {
      if (!parse_double(tok, x)) bad(tok);  // kept as written, even for "float"
    } else {
      long long i = 0;
      if (!parse_int(tok, i)) bad(tok);
      x = static_cast<double>(i);
    }
    return x;
  }

  [[noreturn]] void bad(std::string_view tok) const {
    throw FileError(path_, "PLY data: '" + std::string(tok.substr(0, 40)) + "' is not a number of the declared type");
  }

  std::string path_;
  std::string_view data_;
  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
  size_t pos_ = 0;
};
}  // namespace

std::string ply_bytes(const vspring::Points& V, const Faces& F, const std::string& header) {
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& line : header_lines(header)) out += "comment " + line + "\n";
  out += "element vertex " + std::to_string(V.rows()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(F.rows) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + static_cast<size_t>(V.rows()) * 24 + static_cast<size_t>(F.rows) * (1 + 4 * F.corners));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int c = 0; c < 3; ++c) put_le_double(out, V(i, c));
  for (Eigen::Index f = 0; f < F.rows; ++f) {
    out += static_cast<char>(F.corners);
    for (int k = 0; k < F.corners; ++k) put_le32(out, static_cast<std::uint32_t>(F.at(f, k)));
  }
  return out;
}

Soup read_ply(const std::string& name, std::string_view data) {
  if (data.compare(0, 4, "ply\n") != 0 && data.compare(0, 5, "ply\r\n") != 0)
    throw FileError(name, "not a PLY file (it does not start with 'ply')");
  int format = -1;
  std::vector<PlyElement> elements;
  size_t pos = 0;
  bool ended = false;
  while (pos < data.size()) {
    const size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string_view line = trim(std::string_view(data).substr(pos, nl - pos));
    pos = nl + 1;
    std::string_view cursor = line;
    const std::string_view key = next_token(cursor);
    const auto bad_header = [&](const std::string& what) {
      return FileError(name, "PLY header: " + what + " in '" + std::string(line.substr(0, 80)) + "'");
    };
    if (key == "ply" || key == "comment" || key == "obj_info" || key.empty()) continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      const std::string_view f = next_token(cursor);
      if (f == "ascii") format = 0;
      else if (f == "binary_little_endian") format = 1;
      else if (f == "binary_big_endian") format = 2;
      else throw bad_header("unknown format");
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(next_token(cursor));
      if (e.name.empty() || !parse_int(next_token(cursor), e.count)) throw bad_header("bad element");
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) throw bad_header("property before any element");
      PlyProperty p;
      std::string_view t = next_token(cursor);
      if (t == "list") {
        p.list = true;
        if (!ply_type(next_token(cursor), p.count_type) || !ply_type(next_token(cursor), p.type))
          throw bad_header("unknown type");
      } else if (!ply_type(t, p.type)) {
        throw bad_header("unknown type");
      }
      p.name = std::string(next_token(cursor));
      if (p.name.empty()) throw bad_header("property without a name");
      elements.back().properties.push_back(p);
    } else {
      throw bad_header("unexpected keyword");
    }
  }
  if (!ended) throw FileError(name, "PLY header has no end_header line (truncated or not a PLY file)");
  if (format < 0) throw FileError(name, "PLY header has no format line");

  PlyBody body(name, data.substr(pos), format);
  Soup soup;
  bool have_vertices = false;
  for (const PlyElement& e : elements) {
    // The smallest a record can be: bounds the count before anything is allocated.
    size_t min_record = 0;
    for (const PlyProperty& p : e.properties) min_record += body.ascii() ? 1 : ply_size(p.list ? p.count_type : p.type);
    if (min_record > 0 && e.count > body.remaining() / min_record) body.truncated();
    if (e.count > kMaxCount) throw FileError(name, "PLY element '" + e.name + "' is too large");
    const bool is_vertex = e.name == "vertex" && !have_vertices;
    const bool is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int corners = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (is_vertex && !p.list) {
        if (p.name == "x") xyz[0] = static_cast<int>(k);
        if (p.name == "y") xyz[1] = static_cast<int>(k);
        if (p.name == "z") xyz[2] = static_cast<int>(k);
      }
      if (is_face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index") && corners < 0)
        corners = static_cast<int>(k);
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        throw FileError(name, "PLY vertex element has no x, y and z properties");
      have_vertices = true;
      soup.points.resize(static_cast<size_t>(e.count));
    }
    if (e.properties.empty()) continue;  // nothing to read
    for (std::uint64_t r = 0; r < e.count; ++r) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        if (!p.list) {
          const double v = body.value(p.type);
          if (is_vertex)
            for (int c = 0; c < 3; ++c)
              if (xyz[c] == static_cast<int>(k)) soup.points[static_cast<size_t>(r)][static_cast<size_t>(c)] = v;
          continue;
        }
        const double n = body.value(p.count_type);
        if (!(n >= 0) || n > static_cast<double>(body.remaining()))
          body.truncated();  // a negative or impossible list length
        const auto count = static_cast<size_t>(n);
        const bool keep = is_face && corners == static_cast<int>(k);
        const size_t start = soup.indices.size();
        for (size_t i = 0; i < count; ++i) {
          const double v = body.value(p.type);
          if (!keep) continue;
          if (!have_vertices || !(v >= 0) || v >= static_cast<double>(soup.points.size()) || v != std::floor(v))
            throw FileError(name, "PLY face " + std::to_string(r) + " refers to vertex " +
                                      (std::isfinite(v) && std::fabs(v) < 1e18 && v == std::floor(v)
                                           ? std::to_string(static_cast<long long>(v))
                                           : std::to_string(v)) +
                                      " but the file has " + std::to_string(soup.points.size()) +
                                      " vertices before it");
          soup.indices.push_back(static_cast<int>(v));
        }
        if (keep) {
          if (count < 3)
            soup.indices.resize(start);  // not a polygon
          else
            soup.add_polygon_end();
        }
      }
    }
  }
  if (!have_vertices) throw FileError(name, "no polygons found (the PLY file has no vertex element)");
  return soup;
}

std::optional<Space> ply_space(std::string_view data) {
  const size_t end = data.find("end_header");
  std::string_view header = data.substr(0, end);
  while (!header.empty()) {
    const size_t nl = header.find('\n');
    std::string_view line = trim(header.substr(0, nl));
    header.remove_prefix(nl == std::string_view::npos ? header.size() : nl + 1);
    std::string_view cursor = line;
    if (next_token(cursor) != "comment") continue;
    if (auto s = space_in(cursor)) return s;
  }
  return std::nullopt;
}

}  // namespace trusmesh::io::mesh
