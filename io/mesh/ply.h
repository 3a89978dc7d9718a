// io/mesh/ply.h — PLY, written (binary little endian, double coordinates)
// and read (ascii, binary little/big endian, every scalar type, extra
// elements and properties) by hand; io/mesh/ply.cpp says why not VTK's.
// Internal to io/; callers use io/mesh_io.h.
#pragma once

#include "io/mesh/common.h"

#include <optional>
#include <string>
#include <string_view>

namespace trusmesh::io::mesh {

/// The vertex element's x, y, z and the face element's vertex_indices (or
/// vertex_index) lists. Errors name `name`.
Soup read_ply(const std::string& name, std::string_view data);
/// The file's bytes: header with the header text as comments, then the body.
std::string ply_bytes(const vspring::Points& V, const Faces& F, const std::string& header);
/// SPACE=RAS/LPS in a comment of the header.
std::optional<Space> ply_space(std::string_view data);

}  // namespace trusmesh::io::mesh
