// io/mesh/vtp.h — VTK XML PolyData through VTK's vtkXMLPolyDataReader and
// vtkXMLPolyDataWriter; the reader sees a file only after the checks of
// io/mesh/vtp_guard.h. Internal to io/; callers use io/mesh_io.h.
#pragma once

#include "io/mesh/common.h"

#include <optional>
#include <string>

namespace trusmesh::io::mesh {

/// Polygons and triangle strips of the bytes of a VTP file. Errors name `name`.
Soup read_vtp(const std::string& name, const std::string& bytes);
/// Writes raw appended, uncompressed VTP (double points, the faces as
/// polygons, field data "comment" and, for a header with SPACE=..., "SPACE")
/// to the file `file`; errors name `name`.
void write_vtp_file(const std::string& name, const std::string& file, const vspring::Points& V, const Faces& F,
                    const std::string& header);
/// The bytes of that file.
std::string vtp_bytes(const std::string& name, const vspring::Points& V, const Faces& F, const std::string& header);
/// The field-data String array "SPACE" (io/mesh/vtp_guard.h, vtp_space_value).
std::optional<Space> vtp_space(const std::string& bytes);

}  // namespace trusmesh::io::mesh
