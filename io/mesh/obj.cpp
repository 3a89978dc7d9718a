// io/mesh/obj.cpp — OBJ by hand. In VTK 9.1 vtkOBJReader always produces
// float32 points and vtkOBJWriter prints 16 significant digits and can
// write no comment, so a round trip through VTK would move every vertex by
// up to ~1e-7 relative and lose the header. OBJ is plain text: here it is
// written with shortest round-trip decimals (std::to_chars) and read with
// std::from_chars, every count bounded before it is allocated.
#include "io/mesh/obj.h"

#include <array>
#include <charconv>
#include <vector>

namespace trusmesh::io::mesh {
namespace {
void append_double(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back exactly
  out.append(buf, r.ptr);
}
}  // namespace

std::string obj_bytes(const vspring::Points& V, const Faces& F, const std::string& header) {
  std::string out;
  out.reserve(static_cast<size_t>(V.rows()) * 48 + static_cast<size_t>(F.rows) * 32 + header.size() + 64);
  for (const std::string& line : header_lines(header)) out += "# " + line + "\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out += "v";
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_double(out, V(i, c));
    }
    out += '\n';
  }
  for (Eigen::Index f = 0; f < F.rows; ++f) {
    out += "f";
    for (int k = 0; k < F.corners; ++k) {
      out += ' ';
      out += std::to_string(F.at(f, k) + 1);
    }
    out += '\n';
  }
  return out;
}

Soup read_obj(const std::string& name, std::string_view text) {
  Soup soup;
  std::vector<long long> pending;  // 1-based (positive) or resolved 0-based indices awaiting the range check
  std::vector<long> face_line;     // line of each polygon, for messages
  std::string_view rest(text);
  long line_no = 0;
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    ++line_no;
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    std::string_view cursor = line;
    const std::string_view key = next_token(cursor);
    const auto where = [&](const std::string& what) { return "line " + std::to_string(line_no) + ": " + what; };
    if (key == "v") {
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        const std::string_view t = next_token(cursor);
        if (!parse_double(t, p[static_cast<size_t>(c)]))
          throw FileError(name, where("a vertex needs three numbers, got '" + std::string(line.substr(0, 80)) + "'"));
      }
      if (soup.points.size() >= kMaxCount) throw FileError(name, "too many vertices");
      soup.points.push_back(p);  // a 4th (w) or colour values are ignored
    } else if (key == "f") {
      const size_t start = soup.indices.size();
      for (std::string_view t = next_token(cursor); !t.empty(); t = next_token(cursor)) {
        const std::string_view index = t.substr(0, t.find('/'));  // "v", "v/vt", "v//vn", "v/vt/vn"
        long long i = 0;
        if (!parse_int(index, i) || i == 0)
          throw FileError(name, where("bad face corner '" + std::string(t.substr(0, 40)) + "'"));
        if (i < 0) {  // relative to the vertices read so far
          i += static_cast<long long>(soup.points.size());
          if (i < 0) throw FileError(name, where("face corner '" + std::string(t) + "' points before the first vertex"));
        } else {
          i -= 1;
        }
        pending.push_back(i);
        soup.indices.push_back(0);
      }
      if (soup.indices.size() - start < 3) {  // a point or segment: not a polygon
        soup.indices.resize(start);
        pending.resize(start);
        continue;
      }
      soup.add_polygon_end();
      face_line.push_back(line_no);
    }
    // vt, vn, vp, g, o, s, l, p, usemtl, mtllib, ...: not geometry we keep
  }
  const auto nv = static_cast<long long>(soup.points.size());
  for (size_t p = 0; p < soup.polygons(); ++p)
    for (size_t k = soup.offsets[p]; k < soup.offsets[p + 1]; ++k) {
      const long long i = pending[static_cast<size_t>(k)];
      if (i >= nv)
        throw FileError(name, "line " + std::to_string(face_line[p]) + ": face refers to vertex " +
                                  std::to_string(i + 1) + " but the file has " + std::to_string(nv));
      soup.indices[static_cast<size_t>(k)] = static_cast<int>(i);
    }
  return soup;
}

std::optional<Space> obj_space(std::string_view text) {
  // Comment lines before the first data line (vtkOBJReader's comment).
  std::string_view rest(text);
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    const std::string_view line = trim(rest.substr(0, nl));
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    if (line.empty()) continue;
    if (line.front() != '#') break;
    if (auto s = space_in(line)) return s;
  }
  return std::nullopt;
}

}  // namespace trusmesh::io::mesh
