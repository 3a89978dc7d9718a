// io/mesh_io.h — mesh files: STL (binary) and VTP through VTK; OBJ and PLY
// by hand, because VTK 9.1's OBJ/PLY readers and writers keep float32 only
// (no exact round trip of double coordinates) and its OBJ writer has no
// comment line (io/mesh_io.cpp).
// Coordinates are written and read as given (world mm, LPS unless a caller
// converts).
#pragma once

#include "io/atomic_file.h"
#include "vspring/mesh.h"

#include <string>

namespace trusmesh::io {

enum class MeshFormat { STL, OBJ, PLY, VTP };

/// The format for a file name's extension (.stl .obj .ply .vtp, any case).
/// Throws FileError("PATH: unsupported mesh format '.xyz' (use .stl, .obj, .ply or .vtp)").
MeshFormat mesh_format_for(const std::string& path);

/// Writes a quad mesh atomically. STL (binary) is triangulated along each
/// quad's shorter diagonal; OBJ, PLY and VTP keep the quads. `header` goes
/// into the file's header/comment where the format has one (STL header,
/// OBJ/PLY comment, VTP field data "comment"). Throws FileError; on failure
/// an existing file at `path` is untouched.
void write_mesh(const std::string& path, const vspring::QuadMesh& mesh, const std::string& header = "trusmesh");
/// Same for a triangle mesh.
void write_mesh(const std::string& path, const vspring::TriMesh& mesh, const std::string& header = "trusmesh");

/// Reads a polygon mesh and triangulates it (polygons fanned); vertices at
/// bit-identical positions are merged (STL stores none shared). Throws
/// FileError naming the file for a missing, empty, truncated or unreadable
/// file, a file with no polygons, or non-finite coordinates.
vspring::TriMesh read_mesh(const std::string& path);

}  // namespace trusmesh::io
