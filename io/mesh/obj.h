// io/mesh/obj.h — Wavefront OBJ, written and read by hand at full double
// precision (io/mesh/obj.cpp says why not VTK's). Internal to io/; callers
// use io/mesh_io.h.
#pragma once

#include "io/mesh/common.h"

#include <optional>
#include <string>
#include <string_view>

namespace trusmesh::io::mesh {

/// Vertices ("v"), polygons ("f", 1-based or negative relative corners,
/// "v/vt/vn" forms); everything else is skipped. Errors name `name`.
Soup read_obj(const std::string& name, std::string_view text);
/// The file's text: the header as "# " comment lines, then v and f lines.
std::string obj_bytes(const vspring::Points& V, const Faces& F, const std::string& header);
/// SPACE=RAS/LPS in a comment line before the first data line.
std::optional<Space> obj_space(std::string_view text);

}  // namespace trusmesh::io::mesh
