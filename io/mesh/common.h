// io/mesh/common.h — what the mesh formats of io/mesh/ share (internal to
// io/; callers use io/mesh_io.h): the polygon soup every reader fills and the
// one finishing step that turns it into a triangle mesh, the face view every
// writer takes, and small text helpers. No VTK here (io/mesh/vtk_session.h).
#pragma once

#include "core/geometry/world_frame.h"
#include "io/atomic_file.h"
#include "io/space.h"
#include "vspring/mesh.h"

#include <array>
#include <charconv>
#include <cstdint>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace trusmesh::io::mesh {

/// Polygons as read: polygon p is indices[offsets[p] .. offsets[p+1]).
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<size_t> offsets{0};
  std::vector<int> indices;
  void add_polygon_end() { offsets.push_back(indices.size()); }
  size_t polygons() const { return offsets.size() - 1; }
};

/// Polygons with `corners` corners each, row-major, as written.
struct Faces {
  const int* data = nullptr;
  Eigen::Index rows = 0;
  int corners = 3;
  int at(Eigen::Index f, int k) const { return data[f * corners + k]; }
};

/// As for contours (core/geometry/world_frame.h: the bound of io/json_util.h and vspring's fit).
constexpr double kAbsurdMm = kMaxCoordinateMm;
/// Bound on every element count before anything is allocated.
constexpr std::uint64_t kMaxCount = static_cast<std::uint64_t>(std::numeric_limits<int>::max()) / 4;

/// Fans each polygon, merges bit-identical vertices (-0 taken as +0), keeps
/// the order of first appearance. Throws FileError(name, ...) for
/// non-finite or absurd coordinates or no polygons.
vspring::TriMesh finish(const std::string& name, const Soup& soup);

/// Throws FileError(name, ...) before anything is written for no faces, a
/// non-finite coordinate or an index out of range.
void check_for_writing(const std::string& name, const vspring::Points& V, const Faces& F);

/// Header text as non-empty single lines (for OBJ and PLY comments).
std::vector<std::string> header_lines(const std::string& header);

/// Writes `bytes` to `out`; throws FileError(name, ...) if the stream fails.
void put_bytes(std::ostream& out, const std::string& name, const std::string& bytes);

/// "SPACE=RAS" / "SPACE=LPS" in text, as Slicer looks for it (RAS first).
std::optional<Space> space_in(std::string_view text);

std::string_view trim(std::string_view s);
/// Next whitespace-separated token of s (advancing s), or "".
std::string_view next_token(std::string_view& s);
/// The whole token as a double (locale-independent; a leading '+' allowed).
bool parse_double(std::string_view t, double& x);

/// The whole token as an integer of type Int (a leading '+' allowed).
template <typename Int>
bool parse_int(std::string_view t, Int& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

}  // namespace trusmesh::io::mesh
