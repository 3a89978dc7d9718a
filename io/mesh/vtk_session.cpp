// io/mesh/vtk_session.cpp — VTK message capture and the VTK <-> soup
// conversions (io/mesh/vtk_session.h).
#include "io/mesh/vtk_session.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkObjectFactory.h>
#include <vtkPoints.h>

#include <array>
#include <cctype>
#include <cstring>
#include <vector>

namespace trusmesh::io::mesh {

// ---------------------------------------------------------------------------
// VTK message capture

// An output window that keeps errors and warnings instead of showing them.
class CaptureWindow : public vtkOutputWindow {
 public:
  static CaptureWindow* New();
  vtkTypeMacro(CaptureWindow, vtkOutputWindow);
  void DisplayText(const char* t) override { other_ += t ? t : ""; }
  void DisplayErrorText(const char* t) override {
    std::string s = condense(t);
    // The executive's follow-up ("Algorithm X returned failure for request:
    // <dump>") repeats the reader's own error.
    if (s.rfind("Algorithm ", 0) == 0 && s.find("returned failure for request") != std::string::npos)
      s = "(the pipeline stopped)";
    errors_.push_back(s);
  }
  void DisplayWarningText(const char* t) override { warnings_.push_back(condense(t)); }
  void DisplayGenericWarningText(const char* t) override { warnings_.push_back(condense(t)); }
  void DisplayDebugText(const char*) override {}
  const std::vector<std::string>& errors() const { return errors_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  CaptureWindow() = default;
  // VTK's text is "ERROR: In FILE, line N\nClass (0x...): message\n\n":
  // keep the message.
  static std::string condense(const char* t) {
    std::string s = t ? t : "";
    if (s.rfind("ERROR: In ", 0) == 0 || s.rfind("Warning: In ", 0) == 0 || s.rfind("Generic Warning: In ", 0) == 0) {
      const size_t nl = s.find('\n');
      if (nl != std::string::npos) s = s.substr(nl + 1);
    }
    const size_t tag = s.find("): ");
    if (tag != std::string::npos && tag < 80 && s.find(" (0x") < tag) s = s.substr(tag + 3);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    for (char& c : s)
      if (c == '\n') c = ' ';
    return s;
  }
  std::vector<std::string> errors_, warnings_;
  std::string other_;
};
vtkStandardNewMacro(CaptureWindow);


namespace {
std::mutex& vtk_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

VtkSession::VtkSession()
    : lock_(vtk_mutex()),
      previous_(vtkOutputWindow::GetInstance()),
      previous_verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
  window_ = vtkSmartPointer<CaptureWindow>::New();
  vtkOutputWindow::SetInstance(window_);
  // VTK 9 also logs every error to stderr through vtkLogger, before and
  // apart from the output window.
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

VtkSession::~VtkSession() {
  vtkLogger::SetStderrVerbosity(previous_verbosity_);
  vtkOutputWindow::SetInstance(previous_);
}

bool VtkSession::has_errors() const { return !window_->errors().empty(); }

std::string VtkSession::details() const {
  const auto& list = window_->errors().empty() ? window_->warnings() : window_->errors();
  std::string out;
  for (const std::string& s : list) {
    if (s.empty() || (s == "(the pipeline stopped)" && list.size() > 1)) continue;
    if (!out.empty()) out += "; ";
    out += s;
    if (out.size() > 600) {
      out += " ...";
      break;
    }
  }
  return out;
}

namespace {
// Text for a vtkErrorCode (vtkErrorCode::GetStringFromErrorCode lives in
// VTK::CommonMisc, which trusmesh_io does not link).
std::string error_code_text(unsigned long code) {
  switch (code) {
    case vtkErrorCode::FileNotFoundError: return "file not found";
    case vtkErrorCode::CannotOpenFileError: return "cannot open the file";
    case vtkErrorCode::UnrecognizedFileTypeError: return "unrecognized file type";
    case vtkErrorCode::PrematureEndOfFileError: return "premature end of file";
    case vtkErrorCode::FileFormatError: return "file format error";
    case vtkErrorCode::NoFileNameError: return "no file name";
    case vtkErrorCode::OutOfDiskSpaceError: return "out of disk space";
    default: break;
  }
  if (code > 0 && code < vtkErrorCode::FirstVTKErrorCode) return std::strerror(static_cast<int>(code));
  return "VTK error " + std::to_string(code);
}

}  // namespace

// "what" plus VTK's error code and captured text.
std::string vtk_problem(const std::string& what, unsigned long code, const VtkSession& vtk) {
  std::string s = what;
  if (code != vtkErrorCode::NoError) s += " (" + error_code_text(code) + ")";
  const std::string d = vtk.details();
  if (!d.empty()) s += ": " + d;
  return s;
}

vtkSmartPointer<vtkPolyData> to_polydata(const vspring::Points& V, const Faces& F) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) points->SetPoint(i, V(i, 0), V(i, 1), V(i, 2));
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->AllocateExact(F.rows, F.rows * F.corners);
  std::array<vtkIdType, 4> ids{};
  for (Eigen::Index f = 0; f < F.rows; ++f) {
    for (int k = 0; k < F.corners; ++k) ids[static_cast<size_t>(k)] = F.at(f, k);
    polys->InsertNextCell(F.corners, ids.data());
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetPolys(polys);
  return pd;
}

// Polygons and triangle strips of a VTK poly data, ids checked.
Soup soup_of(const std::string& name, vtkPolyData* pd) {
  Soup soup;
  if (!pd || !pd->GetPoints()) return soup;
  const vtkIdType np = pd->GetNumberOfPoints();
  if (static_cast<std::uint64_t>(np) > kMaxCount) throw FileError(name, "too many vertices");
  soup.points.resize(static_cast<size_t>(np));
  for (vtkIdType i = 0; i < np; ++i) pd->GetPoint(i, soup.points[static_cast<size_t>(i)].data());
  auto check = [&](vtkIdType id) {
    if (id < 0 || id >= np)
      throw FileError(name, "a polygon refers to vertex " + std::to_string(id) + " but the file has " +
                                std::to_string(np));
    return static_cast<int>(id);
  };
  // A damaged file can leave offsets that run backwards or past the
  // connectivity: check them before walking the cells.
  auto check_cells = [&](vtkCellArray* cells) {
    vtkDataArray* offsets = cells->GetOffsetsArray();
    const vtkIdType n_offsets = cells->GetNumberOfOffsets();
    if (n_offsets == 0) return;
    if (!offsets) throw FileError(name, "damaged cell offsets");
    double previous = 0;
    for (vtkIdType i = 0; i < n_offsets; ++i) {
      const double o = offsets->GetComponent(i, 0);
      if (!(o >= previous) || (i == 0 && o != 0)) throw FileError(name, "damaged cell offsets");
      previous = o;
    }
    if (previous != static_cast<double>(cells->GetNumberOfConnectivityIds()))
      throw FileError(name, "damaged cell offsets");
  };
  if (vtkCellArray* polys = pd->GetPolys()) {
    check_cells(polys);
    for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c) {
      vtkIdType n = 0;
      const vtkIdType* ids = nullptr;
      polys->GetCellAtId(c, n, ids);
      for (vtkIdType k = 0; k < n; ++k) soup.indices.push_back(check(ids[k]));
      soup.add_polygon_end();
    }
  }
  if (vtkCellArray* strips = pd->GetStrips()) {
    check_cells(strips);
    for (vtkIdType c = 0; c < strips->GetNumberOfCells(); ++c) {
      vtkIdType n = 0;
      const vtkIdType* ids = nullptr;
      strips->GetCellAtId(c, n, ids);
      for (vtkIdType k = 0; k + 2 < n; ++k) {  // alternate orientation along the strip
        const bool odd = (k % 2) == 1;
        soup.indices.push_back(check(ids[k]));
        soup.indices.push_back(check(ids[odd ? k + 2 : k + 1]));
        soup.indices.push_back(check(ids[odd ? k + 1 : k + 2]));
        soup.add_polygon_end();
      }
    }
  }
  return soup;
}

}  // namespace trusmesh::io::mesh
