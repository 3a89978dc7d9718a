// io/mesh/stl.h — STL (binary written; binary and ASCII read), through VTK's
// vtkSTLReader / vtkSTLWriter after checks of our own (io/mesh/stl.cpp).
// Internal to io/; callers use io/mesh_io.h.
#pragma once

#include "io/mesh/common.h"

#include <optional>
#include <string>
#include <string_view>

namespace trusmesh::io::mesh {

/// Reads the STL file `file`; errors name `name` (the caller's name for it).
Soup read_stl_file(const std::string& name, const std::string& file);
/// The same for the bytes of an STL file (VTK's reader reads only files:
/// they go through a private temporary file).
Soup read_stl(const std::string& name, const std::string& bytes);

/// Writes a binary STL of the triangles `tris` to the file `file`.
void write_stl_file(const std::string& name, const std::string& file, const vspring::Points& V, const Faces& tris,
                    const std::string& header);
/// The bytes of that file (through a private temporary file, as above).
std::string stl_bytes(const std::string& name, const vspring::Points& V, const Faces& tris, const std::string& header);

/// SPACE=RAS/LPS in the binary header or the ASCII "solid" line.
std::optional<Space> stl_space(std::string_view bytes);

}  // namespace trusmesh::io::mesh
