// io/mesh/vtp.cpp — VTP through VTK 9.1: VTK's reader and writer handle
// every variant of the format (ascii, base64, appended, compressed) at
// double precision, so nothing here reads or writes the format itself; the
// reader only ever sees bytes that io/mesh/vtp_guard.cpp has checked (and
// that file says why that is needed).
#include "io/mesh/vtp.h"

#include "io/mesh/vtk_session.h"
#include "io/mesh/vtp_guard.h"

#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

namespace trusmesh::io::mesh {
namespace {

// Writes to `file`, or to a string if `file` is empty.
std::string write_vtp(const std::string& name, const std::string& file, const vspring::Points& V, const Faces& F,
                      const std::string& header) {
  VtkSession vtk;
  vtkSmartPointer<vtkPolyData> pd = to_polydata(V, F);
  auto comment = vtkSmartPointer<vtkStringArray>::New();
  comment->SetName("comment");
  comment->InsertNextValue(header);
  pd->GetFieldData()->AddArray(comment);
  // 3D Slicer reads a VTP's coordinate system from field data "SPACE".
  const bool ras = header.find("SPACE=RAS") != std::string::npos;
  if (ras || header.find("SPACE=LPS") != std::string::npos) {
    auto space = vtkSmartPointer<vtkStringArray>::New();
    space->SetName("SPACE");
    space->InsertNextValue(ras ? "RAS" : "LPS");
    pd->GetFieldData()->AddArray(space);
  }
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(pd);
  if (file.empty())
    writer->WriteToOutputStringOn();
  else
    writer->SetFileName(file.c_str());
  // Raw appended data, uncompressed: compact and fast for doubles, and the
  // comment stays readable in the file.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  const int ok = writer->Write();
  if (ok != 1 || writer->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(name, vtk_problem("cannot write VTP", writer->GetErrorCode(), vtk));
  return file.empty() ? writer->GetOutputString() : std::string();
}

}  // namespace

Soup read_vtp(const std::string& name, const std::string& bytes) {
  const std::string checked = checked_vtp_bytes(name, bytes);
  VtkSession vtk;
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->ReadFromInputStringOn();
  reader->SetInputString(checked);
  reader->Update();
  if (reader->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(name, vtk_problem("cannot read VTP", reader->GetErrorCode(), vtk));
  return soup_of(name, reader->GetOutput());
}

void write_vtp_file(const std::string& name, const std::string& file, const vspring::Points& V, const Faces& F,
                    const std::string& header) {
  (void)write_vtp(name, file, V, F, header);
}

std::string vtp_bytes(const std::string& name, const vspring::Points& V, const Faces& F, const std::string& header) {
  return write_vtp(name, "", V, F, header);
}

std::optional<Space> vtp_space(const std::string& bytes) {
  const std::string value = vtp_space_value(bytes);
  if (value.find("RAS") != std::string::npos) return Space::RAS;
  if (value.find("LPS") != std::string::npos) return Space::LPS;
  return std::nullopt;
}

}  // namespace trusmesh::io::mesh
