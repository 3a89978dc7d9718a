// io/mesh/vtk_session.h — running VTK from io/mesh/ (internal): VTK reports
// problems through its global output window and vtkLogger; a VtkSession
// holds one process-wide mutex and a capturing output window while alive,
// so nothing pops up or goes to stderr and the captured text can go into a
// FileError. Also the VTK <-> soup conversions the STL and VTP formats share.
#pragma once

#include "io/mesh/common.h"

#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <mutex>
#include <string>

namespace trusmesh::io::mesh {

class CaptureWindow;

/// While alive: holds the VTK mutex and routes VTK's messages to a capture.
class VtkSession {
 public:
  VtkSession();
  ~VtkSession();
  VtkSession(const VtkSession&) = delete;
  VtkSession& operator=(const VtkSession&) = delete;

  bool has_errors() const;
  /// "; "-joined errors (and warnings if there are no errors), or "".
  std::string details() const;

 private:
  std::lock_guard<std::mutex> lock_;
  vtkSmartPointer<vtkOutputWindow> previous_;
  vtkLogger::Verbosity previous_verbosity_;
  vtkSmartPointer<CaptureWindow> window_;
};

/// "what" plus VTK's error code (if any) and the session's captured text.
std::string vtk_problem(const std::string& what, unsigned long code, const VtkSession& vtk);

/// Double-precision points and the faces as polygons.
vtkSmartPointer<vtkPolyData> to_polydata(const vspring::Points& V, const Faces& F);

/// Polygons and triangle strips of a VTK poly data, cell offsets and ids
/// checked (FileError naming `name`).
Soup soup_of(const std::string& name, vtkPolyData* pd);

}  // namespace trusmesh::io::mesh
