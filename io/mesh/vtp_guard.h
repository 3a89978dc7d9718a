// io/mesh/vtp_guard.h — what a VTK XML PolyData file must satisfy before
// vtkXMLPolyDataReader (VTK 9.1) may see it, and the one field-data value
// trusmesh reads itself (SPACE). Internal to io/; io/mesh/vtp.cpp uses it.
#pragma once

#include <string>

namespace trusmesh::io::mesh {

/// Checks the bytes of a VTP file (io/mesh/vtp_guard.cpp lists what) and
/// returns the bytes to hand to VTK: the same, with <FieldData> and every
/// String array blanked out (byte positions, and so appended offsets, stay).
/// Throws FileError(name, "not a VTK XML file ..." / "not a VTK PolyData
/// file" / "damaged VTP file: ...").
std::string checked_vtp_bytes(const std::string& name, std::string data);

/// The value of the field-data String array "SPACE" when it is ASCII or raw
/// appended, uncompressed data (as trusmesh and 3D Slicer write it); "" if
/// there is none or it cannot be decoded. Never throws.
std::string vtp_space_value(const std::string& data);

}  // namespace trusmesh::io::mesh
