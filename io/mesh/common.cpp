// io/mesh/common.cpp — the finishing step of every mesh reader and the small
// helpers the formats share (io/mesh/common.h).
#include "io/mesh/common.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unordered_map>

namespace trusmesh::io::mesh {

vspring::TriMesh finish(const std::string& name, const Soup& soup) {
  const size_t nv = soup.points.size();
  for (size_t i = 0; i < nv; ++i)
    for (double x : soup.points[i])
      if (!std::isfinite(x)) {
        throw FileError(name, "vertex " + std::to_string(i) + " has a non-finite coordinate");
      } else if (std::fabs(x) > kAbsurdMm) {
        char value[32];
        std::snprintf(value, sizeof value, "%g", x);
        throw FileError(name, "vertex " + std::to_string(i) + " has an absurd coordinate " + value +
                                  " mm (beyond +-1e5 mm; wrong units?)");
      }
  size_t triangles = 0;
  for (size_t p = 0; p < soup.polygons(); ++p) {
    const size_t n = soup.offsets[p + 1] - soup.offsets[p];
    if (n >= 3) triangles += n - 2;
  }
  if (triangles == 0) throw FileError(name, "no polygons found (not a mesh, or a truncated file)");
  if (triangles > kMaxCount) throw FileError(name, "too many triangles");

  struct KeyHash {
    size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t v : k) h = (h ^ v) * 1099511628211ull ^ (v >> 29);
      return static_cast<size_t>(h);
    }
  };
  std::unordered_map<std::array<std::uint64_t, 3>, int, KeyHash> first;
  first.reserve(nv);
  std::vector<int> remap(nv);
  std::vector<std::array<double, 3>> kept;
  kept.reserve(nv);
  for (size_t i = 0; i < nv; ++i) {
    std::array<std::uint64_t, 3> key;
    for (int c = 0; c < 3; ++c) {
      const double x = soup.points[i][static_cast<size_t>(c)] + 0.0;  // -0 -> +0
      std::memcpy(&key[static_cast<size_t>(c)], &x, 8);
    }
    auto [it, inserted] = first.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(soup.points[i]);
    remap[i] = it->second;
  }
  vspring::TriMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i)
    for (int c = 0; c < 3; ++c) mesh.V(static_cast<Eigen::Index>(i), c) = kept[i][static_cast<size_t>(c)];
  mesh.F.resize(static_cast<Eigen::Index>(triangles), 3);
  Eigen::Index t = 0;
  for (size_t p = 0; p < soup.polygons(); ++p) {
    const size_t b = soup.offsets[p], n = soup.offsets[p + 1] - b;
    for (size_t k = 1; k + 1 < n; ++k) {
      mesh.F(t, 0) = remap[static_cast<size_t>(soup.indices[b])];
      mesh.F(t, 1) = remap[static_cast<size_t>(soup.indices[b + k])];
      mesh.F(t, 2) = remap[static_cast<size_t>(soup.indices[b + k + 1])];
      ++t;
    }
  }
  return mesh;
}

void check_for_writing(const std::string& name, const vspring::Points& V, const Faces& F) {
  if (F.rows == 0) throw FileError(name, "nothing to write: the mesh has no faces");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite())
      throw FileError(name, "cannot write: vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Eigen::Index f = 0; f < F.rows; ++f)
    for (int k = 0; k < F.corners; ++k) {
      const int v = F.at(f, k);
      if (v < 0 || v >= V.rows())
        throw FileError(name, "cannot write: face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                  " of " + std::to_string(V.rows()));
    }
}

// Header text as single lines (for OBJ and PLY comments).
std::vector<std::string> header_lines(const std::string& header) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : header) {
    if (c == '\n' || c == '\r') {
      if (!line.empty()) lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void put_bytes(std::ostream& out, const std::string& name, const std::string& bytes) {
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw FileError(name, "write failed (disk full?)");
}

std::optional<Space> space_in(std::string_view text) {
  if (text.find("SPACE=RAS") != std::string_view::npos) return Space::RAS;
  if (text.find("SPACE=LPS") != std::string_view::npos) return Space::LPS;
  return std::nullopt;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Next whitespace-separated token of s (advancing s), or "".
std::string_view next_token(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  size_t j = i;
  while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
  std::string_view t = s.substr(i, j - i);
  s.remove_prefix(j);
  return t;
}

bool parse_double(std::string_view t, double& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), x);  // locale-independent
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

}  // namespace trusmesh::io::mesh
