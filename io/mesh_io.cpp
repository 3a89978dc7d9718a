// io/mesh_io.cpp — the mesh formats' dispatcher: the format from a file's
// extension, the file and stream forms of reading and writing, and the one
// finishing step (io/mesh/common.h) every reader's polygons go through.
// The formats themselves live under io/mesh/, one file each (stl, obj, ply,
// vtp, and vtp_guard for what VTK's VTP reader must not see); their header
// comments say which library does the work and, where none does, why.
#include "io/mesh_io.h"

#include "io/mesh/common.h"
#include "io/mesh/obj.h"
#include "io/mesh/ply.h"
#include "io/mesh/stl.h"
#include "io/mesh/vtp.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <istream>
#include <iterator>
#include <new>
#include <ostream>
#include <sstream>

namespace trusmesh::io {
namespace {
namespace fs = std::filesystem;
using mesh::Faces;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The bytes of a file in `format` (STL: `tris`, the others `F`).
std::string mesh_bytes(const std::string& name, MeshFormat format, const vspring::Points& V, const Faces& F,
                       const Faces& tris, const std::string& header) {
  switch (format) {
    case MeshFormat::STL: return mesh::stl_bytes(name, V, tris, header);
    case MeshFormat::OBJ: return mesh::obj_bytes(V, F, header);
    case MeshFormat::PLY: return mesh::ply_bytes(V, F, header);
    case MeshFormat::VTP: return mesh::vtp_bytes(name, V, F, header);
  }
  return {};
}

void write_any(const std::string& path, const vspring::Points& V, const Faces& F, const Faces& tris,
               const std::string& header) {
  const MeshFormat format = mesh_format_for(path);
  mesh::check_for_writing(path, V, F);
  write_atomically(path, [&](const std::string& tmp) {
    // VTK's writers write the temporary file themselves; OBJ and PLY bytes
    // are made here. Errors name the real path.
    if (format == MeshFormat::STL) return mesh::write_stl_file(path, tmp, V, tris, header);
    if (format == MeshFormat::VTP) return mesh::write_vtp_file(path, tmp, V, F, header);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(path, "cannot create a temporary file in its folder");
    mesh::put_bytes(out, path, mesh_bytes(path, format, V, F, tris, header));
  });
}

void write_any(std::ostream& out, MeshFormat format, const std::string& name, const vspring::Points& V,
               const Faces& F, const Faces& tris, const std::string& header) {
  mesh::check_for_writing(name, V, F);
  mesh::put_bytes(out, name, mesh_bytes(name, format, V, F, tris, header));
}

// For the quad writers: STL gets the shorter-diagonal triangulation.
vspring::TriMesh triangles_for(MeshFormat format, const vspring::QuadMesh& mesh) {
  return format == MeshFormat::STL ? vspring::triangulate(mesh) : vspring::TriMesh{};
}

// Runs a reader; turns what is not already a FileError into one.
template <typename Read>
vspring::TriMesh guarded_read(const std::string& name, Read read) {
  try {
    return mesh::finish(name, read());
  } catch (const FileError&) {
    throw;
  } catch (const std::bad_alloc&) {
    // VTK's XML reader allocates what a (corrupt) size field claims.
    throw FileError(name, "corrupt file: reading it would need more memory than there is (a damaged size field?)");
  } catch (const std::exception& e) {
    throw FileError(name, std::string("cannot read: ") + e.what());
  }
}

mesh::Soup read_bytes(const std::string& name, MeshFormat format, const std::string& bytes) {
  switch (format) {
    case MeshFormat::STL: return mesh::read_stl(name, bytes);
    case MeshFormat::OBJ: return mesh::read_obj(name, bytes);
    case MeshFormat::PLY: return mesh::read_ply(name, bytes);
    case MeshFormat::VTP: return mesh::read_vtp(name, bytes);
  }
  return {};
}

std::string read_stream(std::istream& in, const std::string& name) {
  std::ostringstream s;
  if (in.peek() != std::char_traits<char>::eof()) s << in.rdbuf();
  if (in.bad()) throw FileError(name, "read failed");
  return s.str();
}

std::optional<Space> space_of(MeshFormat format, const std::string& bytes) {
  switch (format) {
    case MeshFormat::STL: return mesh::stl_space(bytes);
    case MeshFormat::OBJ: return mesh::obj_space(bytes);
    case MeshFormat::PLY: return mesh::ply_space(bytes);
    case MeshFormat::VTP: return mesh::vtp_space(bytes);
  }
  return std::nullopt;
}

}  // namespace

/// The format for a file name's extension (.stl .obj .ply .vtp, any case).
MeshFormat mesh_format_for(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".stl") return MeshFormat::STL;
  if (ext == ".obj") return MeshFormat::OBJ;
  if (ext == ".ply") return MeshFormat::PLY;
  if (ext == ".vtp") return MeshFormat::VTP;
  throw FileError(path, "unsupported mesh format '" + fs::path(path).extension().string() +
                            "' (use .stl, .obj, .ply or .vtp)");
}

/// Writes a quad mesh (world mm) atomically; STL gets the shorter-diagonal
/// triangulation (vspring::triangulate). Also throws FileError, before
/// touching the file, for a mesh without faces, a non-finite coordinate or
/// a vertex index out of range.
void write_mesh(const std::string& path, const vspring::QuadMesh& mesh, const std::string& header) {
  const MeshFormat format = mesh_format_for(path);
  const Faces quads{mesh.F.data(), mesh.F.rows(), 4};
  mesh::check_for_writing(path, mesh.V, quads);  // before triangulate sees bad indices
  const vspring::TriMesh tri = triangles_for(format, mesh);
  write_any(path, mesh.V, quads, Faces{tri.F.data(), tri.F.rows(), 3}, header);
}

/// Writes a triangle mesh (world mm) atomically; see the quad version.
void write_mesh(const std::string& path, const vspring::TriMesh& mesh, const std::string& header) {
  const Faces tris{mesh.F.data(), mesh.F.rows(), 3};
  write_any(path, mesh.V, tris, tris, header);
}

void write_mesh(std::ostream& out, MeshFormat format, const vspring::QuadMesh& mesh, const std::string& header,
                const std::string& name) {
  const Faces quads{mesh.F.data(), mesh.F.rows(), 4};
  mesh::check_for_writing(name, mesh.V, quads);
  const vspring::TriMesh tri = triangles_for(format, mesh);
  write_any(out, format, name, mesh.V, quads, Faces{tri.F.data(), tri.F.rows(), 3}, header);
}

void write_mesh(std::ostream& out, MeshFormat format, const vspring::TriMesh& mesh, const std::string& header,
                const std::string& name) {
  const Faces tris{mesh.F.data(), mesh.F.rows(), 3};
  write_any(out, format, name, mesh.V, tris, tris, header);
}

/// Reads any of the four formats (by extension), fans polygons into
/// triangles and merges vertices at bit-identical positions (the first
/// occurrence keeps its place, so a file without duplicates keeps its vertex
/// order and indices). World mm, as stored.
vspring::TriMesh read_mesh(const std::string& path) {
  const MeshFormat format = mesh_format_for(path);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileError(path, "no such file");
  if (fs::is_directory(path, ec)) throw FileError(path, "is a folder, not a file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw FileError(path, "cannot read the file size: " + ec.message());
  if (size == 0) throw FileError(path, "empty file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw FileError(path, "cannot open for reading (permissions?)");
  }
  return guarded_read(path, [&] {
    // VTK's STL reader reads the file itself; the others get its bytes.
    if (format == MeshFormat::STL) return mesh::read_stl_file(path, path);
    return read_bytes(path, format, read_text_file(path));
  });
}

vspring::TriMesh read_mesh(std::istream& in, MeshFormat format, const std::string& name) {
  const std::string bytes = read_stream(in, name);
  if (bytes.empty()) throw FileError(name, "empty file");
  return guarded_read(name, [&] { return read_bytes(name, format, bytes); });
}

std::optional<Space> read_mesh_space(const std::string& path) {
  const MeshFormat format = mesh_format_for(path);
  return space_of(format, read_text_file(path));
}

std::optional<Space> read_mesh_space(std::istream& in, MeshFormat format, const std::string& name) {
  return space_of(format, read_stream(in, name));
}

std::string header_with_space(const std::string& text, Space space) {
  const std::string tag = std::string("SPACE=") + space_name(space);
  return text.empty() ? tag : text + ", " + tag;
}

}  // namespace trusmesh::io
