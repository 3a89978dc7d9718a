// io/mesh_io.h — mesh files: STL (binary) and VTP through VTK; OBJ and PLY
// by hand, because VTK 9.1's OBJ/PLY readers and writers keep float32 only
// (no exact round trip of double coordinates) and its OBJ writer has no
// comment line. One file per format under io/mesh/ (stl, obj, ply, vtp and
// the VTP guard); io/mesh_io.cpp only dispatches by format.
// Coordinates are written and read as given (world mm, LPS unless a caller
// converts). Every function has a file and a stream form; the stream forms
// take the format explicitly and name `name` in their errors.
#pragma once

#include "io/atomic_file.h"
#include "io/space.h"
#include "vspring/mesh.h"

#include <iosfwd>
#include <optional>
#include <string>

namespace trusmesh::io {

enum class MeshFormat { STL, OBJ, PLY, VTP };

/// The format for a file name's extension (.stl .obj .ply .vtp, any case).
/// Throws FileError("PATH: unsupported mesh format '.xyz' (use .stl, .obj, .ply or .vtp)").
MeshFormat mesh_format_for(const std::string& path);

/// Writes a quad mesh atomically. STL (binary) is triangulated along each
/// quad's shorter diagonal; OBJ, PLY and VTP keep the quads. `header` goes
/// into the file's header/comment where the format has one (STL header,
/// OBJ/PLY comment, VTP field data "comment"). A header containing
/// "SPACE=LPS" or "SPACE=RAS" states the coordinate system the way 3D Slicer
/// reads it; for VTP that also writes Slicer's field-data array "SPACE".
/// Throws FileError; on failure an existing file at `path` is untouched.
void write_mesh(const std::string& path, const vspring::QuadMesh& mesh, const std::string& header = "trusmesh");
/// Same for a triangle mesh.
void write_mesh(const std::string& path, const vspring::TriMesh& mesh, const std::string& header = "trusmesh");
/// The same bytes to a stream (nothing atomic about it); FileError names `name`.
void write_mesh(std::ostream& out, MeshFormat format, const vspring::QuadMesh& mesh,
                const std::string& header = "trusmesh", const std::string& name = "(stream)");
void write_mesh(std::ostream& out, MeshFormat format, const vspring::TriMesh& mesh,
                const std::string& header = "trusmesh", const std::string& name = "(stream)");

/// Reads a polygon mesh and triangulates it (polygons fanned); vertices at
/// bit-identical positions are merged (STL stores none shared). Throws
/// FileError naming the file for a missing, empty, truncated or unreadable
/// file, a file with no polygons, or non-finite coordinates.
vspring::TriMesh read_mesh(const std::string& path);
/// The same from the bytes of a stream (read to its end); FileError names `name`.
vspring::TriMesh read_mesh(std::istream& in, MeshFormat format, const std::string& name = "(stream)");

/// The coordinate system a mesh file states, as 3D Slicer reads it:
/// "SPACE=RAS" or "SPACE=LPS" in the STL header (binary) or solid line
/// (ASCII), in an OBJ comment before the data, in a PLY comment; for VTP a
/// field-data string array "SPACE" (ASCII or raw appended data; compressed
/// or base64 field data is not looked into). std::nullopt if the file
/// states none (Slicer then assumes LPS). Throws FileError only if the file
/// cannot be read.
std::optional<Space> read_mesh_space(const std::string& path);
/// The same for the bytes of a stream.
std::optional<Space> read_mesh_space(std::istream& in, MeshFormat format, const std::string& name = "(stream)");

/// The header text `text` with the coordinate system stated for Slicer
/// ("text, SPACE=LPS").
std::string header_with_space(const std::string& text, Space space);

}  // namespace trusmesh::io
