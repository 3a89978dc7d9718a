// io/mesh_io.cpp — mesh files: STL (binary) and VTP through VTK 9.1; OBJ and
// PLY written and read by this file.
//
// Why OBJ and PLY are not VTK's: in VTK 9.1 vtkOBJReader and vtkPLYReader
// always produce float32 points, and vtkPLYWriter always writes float32
// ("property float x"), so a write/read round trip would move every vertex
// by up to ~1e-7 relative. Both formats are trivial (OBJ is text, PLY a text
// header over a fixed-layout body), so they are handled here at full double
// precision: OBJ with shortest round-trip decimals (std::to_chars), PLY as
// binary_little_endian with "property double". The PLY reader accepts any
// PLY a tool may write (ascii, binary little/big endian, every scalar type,
// extra elements and properties), and both readers bound every count by the
// file's size before allocating.
//
// VTK reports problems through its global output window; every VTK call here
// runs under one mutex with a capturing output window installed, so nothing
// pops up or goes to stderr and the captured text goes into the FileError.
#include "io/mesh_io.h"

#include "vspring/mesh.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <new>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace trusmesh::io {
namespace {
namespace fs = std::filesystem;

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

std::mutex& vtk_mutex() {
  static std::mutex m;
  return m;
}

// While alive: holds the VTK mutex and routes VTK's messages to a capture.
class VtkSession {
 public:
  VtkSession()
      : lock_(vtk_mutex()),
        previous_(vtkOutputWindow::GetInstance()),
        previous_verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
    window_ = vtkSmartPointer<CaptureWindow>::New();
    vtkOutputWindow::SetInstance(window_);
    // VTK 9 also logs every error to stderr through vtkLogger, before and
    // apart from the output window.
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  }
  ~VtkSession() {
    vtkLogger::SetStderrVerbosity(previous_verbosity_);
    vtkOutputWindow::SetInstance(previous_);
  }
  VtkSession(const VtkSession&) = delete;
  VtkSession& operator=(const VtkSession&) = delete;

  bool has_errors() const { return !window_->errors().empty(); }
  /// "; "-joined errors (and warnings if there are no errors), or "".
  std::string details() const {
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

 private:
  std::lock_guard<std::mutex> lock_;
  vtkSmartPointer<vtkOutputWindow> previous_;
  vtkLogger::Verbosity previous_verbosity_;
  vtkSmartPointer<CaptureWindow> window_;
};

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

// "what" plus VTK's error code and captured text.
std::string vtk_problem(const std::string& what, unsigned long code, const VtkSession& vtk) {
  std::string s = what;
  if (code != vtkErrorCode::NoError) s += " (" + error_code_text(code) + ")";
  const std::string d = vtk.details();
  if (!d.empty()) s += ": " + d;
  return s;
}

// ---------------------------------------------------------------------------
// Common helpers

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Polygons with K corners each, as written.
struct Faces {
  const int* data = nullptr;
  Eigen::Index rows = 0;
  int corners = 3;
  int at(Eigen::Index f, int k) const { return data[f * corners + k]; }
};

void check_for_writing(const std::string& path, const vspring::Points& V, const Faces& F) {
  if (F.rows == 0) throw FileError(path, "nothing to write: the mesh has no faces");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite())
      throw FileError(path, "cannot write: vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Eigen::Index f = 0; f < F.rows; ++f)
    for (int k = 0; k < F.corners; ++k) {
      const int v = F.at(f, k);
      if (v < 0 || v >= V.rows())
        throw FileError(path, "cannot write: face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                  " of " + std::to_string(V.rows()));
    }
}

// Header text as single lines (for OBJ and PLY comments).
std::vector<std::string> header_lines(const std::string& header) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : header) {
    if (c == '\n' || c == '\r') {
      if (!line.empty()) lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void write_bytes(const std::string& path, const std::string& tmp, const std::string& bytes) {
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw FileError(path, "cannot create a temporary file in its folder");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw FileError(path, "write failed (disk full?)");
}

void append_double(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back exactly
  out.append(buf, r.ptr);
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

// ---------------------------------------------------------------------------
// Writers (each gets the temporary path; errors name the real one)

void write_stl(const std::string& path, const std::string& tmp, const vspring::Points& V, const Faces& tris,
               const std::string& header) {
  // 80-byte binary header: one line of text (VTK pads it). A binary STL
  // must not start with "solid" (readers would take it for ASCII STL, and
  // VTK refuses it): such a header gets a leading '_'.
  std::string h = header;
  for (char& c : h)
    if (c == '\n' || c == '\r' || c == '\0') c = ' ';
  const size_t first = h.find_first_not_of(" \t");
  std::string lead = first == std::string::npos ? "" : h.substr(first, 5);
  for (char& c : lead) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lead == "solid") h = "_" + h;
  if (h.size() > 80) h.resize(80);
  VtkSession vtk;
  auto writer = vtkSmartPointer<vtkSTLWriter>::New();
  writer->SetInputData(to_polydata(V, tris));
  writer->SetFileName(tmp.c_str());
  writer->SetFileTypeToBinary();
  writer->SetHeader(h.c_str());
  const int ok = writer->Write();
  if (ok != 1 || writer->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(path, vtk_problem("cannot write STL", writer->GetErrorCode(), vtk));
}

// OBJ by hand: vtkOBJWriter can write neither a comment nor full-precision
// coordinates (it prints 16 significant digits).
void write_obj(const std::string& path, const std::string& tmp, const vspring::Points& V, const Faces& F,
               const std::string& header) {
  std::string out;
  out.reserve(static_cast<size_t>(V.rows()) * 48 + static_cast<size_t>(F.rows) * 32 + header.size() + 64);
  for (const std::string& line : header_lines(header)) out += "# " + line + "\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out += "v";
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_double(out, V(i, c));
    }
    out += '\n';
  }
  for (Eigen::Index f = 0; f < F.rows; ++f) {
    out += "f";
    for (int k = 0; k < F.corners; ++k) {
      out += ' ';
      out += std::to_string(F.at(f, k) + 1);
    }
    out += '\n';
  }
  write_bytes(path, tmp, out);
}

void put_le32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out += static_cast<char>((v >> (8 * b)) & 0xFF);
}
void put_le_double(std::string& out, double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, 8);
  for (int b = 0; b < 8; ++b) out += static_cast<char>((bits >> (8 * b)) & 0xFF);
}

// PLY by hand: vtkPLYWriter stores float32 only.
void write_ply(const std::string& path, const std::string& tmp, const vspring::Points& V, const Faces& F,
               const std::string& header) {
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& line : header_lines(header)) out += "comment " + line + "\n";
  out += "element vertex " + std::to_string(V.rows()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(F.rows) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + static_cast<size_t>(V.rows()) * 24 + static_cast<size_t>(F.rows) * (1 + 4 * F.corners));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int c = 0; c < 3; ++c) put_le_double(out, V(i, c));
  for (Eigen::Index f = 0; f < F.rows; ++f) {
    out += static_cast<char>(F.corners);
    for (int k = 0; k < F.corners; ++k) put_le32(out, static_cast<std::uint32_t>(F.at(f, k)));
  }
  write_bytes(path, tmp, out);
}

void write_vtp(const std::string& path, const std::string& tmp, const vspring::Points& V, const Faces& F,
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
  writer->SetFileName(tmp.c_str());
  // Raw appended data, uncompressed: compact and fast for doubles, and the
  // comment stays readable in the file.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  const int ok = writer->Write();
  if (ok != 1 || writer->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(path, vtk_problem("cannot write VTP", writer->GetErrorCode(), vtk));
}

void write_any(const std::string& path, const vspring::Points& V, const Faces& F, const Faces& tris,
               const std::string& header) {
  const MeshFormat format = mesh_format_for(path);
  check_for_writing(path, V, F);
  write_atomically(path, [&](const std::string& tmp) {
    switch (format) {
      case MeshFormat::STL: write_stl(path, tmp, V, tris, header); break;
      case MeshFormat::OBJ: write_obj(path, tmp, V, F, header); break;
      case MeshFormat::PLY: write_ply(path, tmp, V, F, header); break;
      case MeshFormat::VTP: write_vtp(path, tmp, V, F, header); break;
    }
  });
}

// ---------------------------------------------------------------------------
// Reading: every reader fills a polygon soup, then one finishing step.

struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<size_t> offsets{0};  // polygon p is indices[offsets[p] .. offsets[p+1])
  std::vector<int> indices;
  void add_polygon_end() { offsets.push_back(indices.size()); }
  size_t polygons() const { return offsets.size() - 1; }
};

constexpr double kAbsurdMm = 1e5;  // as for contours (io/json_util.h, vspring::check_contours)
constexpr std::uint64_t kMaxCount = static_cast<std::uint64_t>(std::numeric_limits<int>::max()) / 4;

// Fans each polygon, merges bit-identical vertices (-0 taken as +0), keeps
// vertex order of first appearance.
vspring::TriMesh finish(const std::string& path, const Soup& soup) {
  const size_t nv = soup.points.size();
  for (size_t i = 0; i < nv; ++i)
    for (double x : soup.points[i])
      if (!std::isfinite(x)) {
        throw FileError(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
      } else if (std::fabs(x) > kAbsurdMm) {
        char value[32];
        std::snprintf(value, sizeof value, "%g", x);
        throw FileError(path, "vertex " + std::to_string(i) + " has an absurd coordinate " + value +
                                  " mm (beyond +-1e5 mm; wrong units?)");
      }
  size_t triangles = 0;
  for (size_t p = 0; p < soup.polygons(); ++p) {
    const size_t n = soup.offsets[p + 1] - soup.offsets[p];
    if (n >= 3) triangles += n - 2;
  }
  if (triangles == 0) throw FileError(path, "no polygons found (not a mesh, or a truncated file)");
  if (triangles > kMaxCount) throw FileError(path, "too many triangles");

  struct KeyHash {
    size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t v : k) h = (h ^ v) * 1099511628211ull ^ (v >> 29);
      return static_cast<size_t>(h);
    }
  };
  std::unordered_map<std::array<std::uint64_t, 3>, int, KeyHash> first;
  first.reserve(nv);
  std::vector<int> remap(nv);
  std::vector<std::array<double, 3>> kept;
  kept.reserve(nv);
  for (size_t i = 0; i < nv; ++i) {
    std::array<std::uint64_t, 3> key;
    for (int c = 0; c < 3; ++c) {
      const double x = soup.points[i][static_cast<size_t>(c)] + 0.0;  // -0 -> +0
      std::memcpy(&key[static_cast<size_t>(c)], &x, 8);
    }
    auto [it, inserted] = first.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(soup.points[i]);
    remap[i] = it->second;
  }
  vspring::TriMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i)
    for (int c = 0; c < 3; ++c) mesh.V(static_cast<Eigen::Index>(i), c) = kept[i][static_cast<size_t>(c)];
  mesh.F.resize(static_cast<Eigen::Index>(triangles), 3);
  Eigen::Index t = 0;
  for (size_t p = 0; p < soup.polygons(); ++p) {
    const size_t b = soup.offsets[p], n = soup.offsets[p + 1] - b;
    for (size_t k = 1; k + 1 < n; ++k) {
      mesh.F(t, 0) = remap[static_cast<size_t>(soup.indices[b])];
      mesh.F(t, 1) = remap[static_cast<size_t>(soup.indices[b + k])];
      mesh.F(t, 2) = remap[static_cast<size_t>(soup.indices[b + k + 1])];
      ++t;
    }
  }
  return mesh;
}

// Polygons and triangle strips of a VTK poly data, ids checked.
Soup soup_of(const std::string& path, vtkPolyData* pd) {
  Soup soup;
  if (!pd || !pd->GetPoints()) return soup;
  const vtkIdType np = pd->GetNumberOfPoints();
  if (static_cast<std::uint64_t>(np) > kMaxCount) throw FileError(path, "too many vertices");
  soup.points.resize(static_cast<size_t>(np));
  for (vtkIdType i = 0; i < np; ++i) pd->GetPoint(i, soup.points[static_cast<size_t>(i)].data());
  auto check = [&](vtkIdType id) {
    if (id < 0 || id >= np)
      throw FileError(path, "a polygon refers to vertex " + std::to_string(id) + " but the file has " +
                                std::to_string(np));
    return static_cast<int>(id);
  };
  // A damaged file can leave offsets that run backwards or past the
  // connectivity: check them before walking the cells.
  auto check_cells = [&](vtkCellArray* cells) {
    vtkDataArray* offsets = cells->GetOffsetsArray();
    const vtkIdType n_offsets = cells->GetNumberOfOffsets();
    if (n_offsets == 0) return;
    if (!offsets) throw FileError(path, "damaged cell offsets");
    double previous = 0;
    for (vtkIdType i = 0; i < n_offsets; ++i) {
      const double o = offsets->GetComponent(i, 0);
      if (!(o >= previous) || (i == 0 && o != 0)) throw FileError(path, "damaged cell offsets");
      previous = o;
    }
    if (previous != static_cast<double>(cells->GetNumberOfConnectivityIds()))
      throw FileError(path, "damaged cell offsets");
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

// --- text helpers ------------------------------------------------------------

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Next whitespace-separated token of s (advancing s), or "".
std::string_view next_token(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  size_t j = i;
  while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
  std::string_view t = s.substr(i, j - i);
  s.remove_prefix(j);
  return t;
}

bool parse_double(std::string_view t, double& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), x);  // locale-independent
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

template <typename Int>
bool parse_int(std::string_view t, Int& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

// As kwsys counts text: 0x20..0x7F, \n, \r, \t.
bool is_text_byte(unsigned char c) { return c == '\t' || c == '\n' || c == '\r' || (c >= 0x20 && c <= 0x7F); }

std::uint32_t get_le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// STL through vtkSTLReader, after checking what VTK would not: a binary
// file must be exactly 84 + 50 n bytes for the n its header states (VTK
// would otherwise trust a huge n), an ASCII one must be text starting with
// "solid" (so that VTK's content sniffing cannot send it to the binary
// reader).
Soup read_stl(const std::string& path, std::uintmax_t size) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open for reading (permissions?)");
    unsigned char head[84] = {};
    in.read(reinterpret_cast<char*>(head), 84);
    const auto got = static_cast<std::uintmax_t>(in.gcount());
    const bool binary_ok = got == 84 && size == 84 + 50 * static_cast<std::uintmax_t>(get_le32(head + 80));
    if (!binary_ok) {
      // Must be ASCII: "solid" after optional blanks, and text as VTK
      // judges it (kwsys DetectFileType: under 5 % of the first 256 bytes
      // outside printable ASCII, \n, \r, \t; here with some margin), so that
      // VTK takes its ASCII parser, which stops at the end of the file.
      std::ifstream again(path, std::ios::binary);
      char first[256] = {};
      again.read(first, sizeof first);
      const auto n = static_cast<size_t>(again.gcount());
      const std::string_view text(first, n);
      size_t i = 0;
      while (i < n && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      const bool solid = text.compare(i, 5, "solid") == 0;
      const auto odd = static_cast<size_t>(std::count_if(text.begin(), text.end(), [](char c) { return !is_text_byte(static_cast<unsigned char>(c)); }));
      const bool looks_text = n > 0 && static_cast<double>(odd) < 0.04 * static_cast<double>(n);
      if (!solid || !looks_text) {
        if (got == 84) {
          const std::uint32_t n = get_le32(head + 80);
          throw FileError(path, "not a valid STL file: as binary STL its header promises " + std::to_string(n) +
                                    " triangles (" + std::to_string(84 + 50 * static_cast<std::uintmax_t>(n)) +
                                    " bytes) but the file has " + std::to_string(size) +
                                    " bytes (truncated or corrupt), and it is not ASCII STL text");
        }
        throw FileError(path, "not a valid STL file: too short for binary STL (" + std::to_string(size) +
                                  " bytes) and not ASCII STL text");
      }
    }
  }
  VtkSession vtk;
  auto reader = vtkSmartPointer<vtkSTLReader>::New();
  reader->SetFileName(path.c_str());
  reader->SetMerging(0);  // VTK's merging drops triangles that become degenerate; merge in finish()
  reader->SetScalarTags(0);
  reader->Update();
  if (reader->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(path, vtk_problem("cannot read STL", reader->GetErrorCode(), vtk));
  return soup_of(path, reader->GetOutput());
}

// The value of attribute `name` in the XML tag text `tag`, or "".
std::string xml_attribute(std::string_view tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  size_t p = tag.find(key);
  if (p == std::string_view::npos) return "";
  p += key.size();
  const size_t q = tag.find('"', p);
  if (q == std::string_view::npos) return "";
  return std::string(tag.substr(p, q - p));
}

// Replaces data[from, to) by blanks: XML positions and appended offsets stay.
void blank(std::string& data, size_t from, size_t to);

// Blanks <FieldData>...</FieldData> and every type="String" array element
// in the XML part (before `xml_end`).
std::string blank_string_arrays(const std::string& path, std::string data, size_t xml_end) {
  if (xml_end == std::string::npos) xml_end = data.size();
  const size_t fd = data.find("<FieldData");
  if (fd < xml_end) {
    const size_t close = data.find("</FieldData>", fd);
    const size_t self = data.find("/>", fd);
    const size_t gt = data.find('>', fd);
    if (gt != std::string::npos && self != std::string::npos && self + 1 == gt)
      blank(data, fd, gt + 1);  // <FieldData/>
    else if (close != std::string::npos && close < xml_end)
      blank(data, fd, close + 12);
    else
      throw FileError(path, "damaged VTP file: unterminated <FieldData>");
  }
  for (const char* element : {"<DataArray", "<Array"}) {
    const std::string closing = std::string("</") + (element + 1) + ">";
    for (size_t p = data.find(element); p < xml_end; p = data.find(element, p + 1)) {
      const size_t gt = data.find('>', p);
      if (gt == std::string::npos || gt >= xml_end) break;
      if (xml_attribute(std::string_view(data).substr(p, gt - p), "type") != "String") continue;
      size_t end = gt + 1;
      if (data[gt - 1] != '/') {
        const size_t c = data.find(closing, gt);
        if (c == std::string::npos || c >= xml_end) throw FileError(path, "damaged VTP file: unterminated array");
        end = c + closing.size();
      }
      blank(data, p, end);
    }
  }
  return data;
}

void blank(std::string& data, size_t from, size_t to) {
  std::fill(data.begin() + static_cast<std::ptrdiff_t>(from), data.begin() + static_cast<std::ptrdiff_t>(to), ' ');
}

// The first `bytes` bytes of base64 text (no whitespace in it), or fewer if
// the text ends (or pads, or stops being base64) before.
std::vector<unsigned char> base64_prefix(const std::string& text, size_t bytes) {
  const auto digit = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (size_t i = 0; i < text.size() && out.size() < bytes; ++i) {
    const int d = digit(text[i]);
    if (d < 0) break;
    acc = (acc << 6) | static_cast<std::uint32_t>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// vtkXMLPolyDataReader (VTK 9.1) trusts a file: a damaged size field makes
// it allocate whatever it says, an unknown array type or a string array
// whose content does not match its tuple count makes it dereference null.
// So VTK gets the file's bytes only after this check of what it would
// allocate (every Number...="N" attribute; each raw appended array's block
// header), with every string array blanked out (FieldData, where our
// "comment" lives, and any type="String" array): the mesh needs none.
// Returns the bytes to hand to VTK.
std::string checked_vtp_bytes(const std::string& path) {
  std::string data = read_text_file(path);
  const size_t appended = data.find("<AppendedData");
  const std::string_view xml = std::string_view(data).substr(0, appended);
  const size_t root = xml.find("<VTKFile");
  if (root == std::string_view::npos) throw FileError(path, "not a VTK XML file (no <VTKFile> element)");
  const std::string_view root_tag = xml.substr(root, xml.find('>', root) - root);
  if (xml_attribute(root_tag, "type") != "PolyData") throw FileError(path, "not a VTK PolyData file");
  const std::string header_type = xml_attribute(root_tag, "header_type");
  const std::string byte_order = xml_attribute(root_tag, "byte_order");
  if (!header_type.empty() && header_type != "UInt32" && header_type != "UInt64")
    throw FileError(path, "damaged VTP file: header_type '" + header_type.substr(0, 40) + "'");
  if (!byte_order.empty() && byte_order != "LittleEndian" && byte_order != "BigEndian")
    throw FileError(path, "damaged VTP file: byte_order '" + byte_order.substr(0, 40) + "'");
  const bool compressed = !xml_attribute(root_tag, "compressor").empty();
  const bool big_endian = byte_order == "BigEndian";
  const size_t header_size = header_type == "UInt64" ? 8 : 4;
  // Compression can shrink data; zlib by at most ~1032 : 1.
  const double capacity = static_cast<double>(data.size()) * (compressed ? 1100.0 : 1.0) + 1024;
  const auto bad = [&](const std::string& what) {
    return FileError(path, "damaged VTP file: " + what);
  };

  // Every element count must fit in the file.
  for (size_t p = xml.find(" Number"); p != std::string_view::npos; p = xml.find(" Number", p + 7)) {
    const size_t eq = xml.find("=\"", p);
    const size_t end = eq == std::string_view::npos ? eq : xml.find('"', eq + 2);
    if (end == std::string_view::npos) break;
    std::uint64_t n = 0;
    const std::string_view value = xml.substr(eq + 2, end - eq - 2);
    std::int64_t signed_n = 0;
    if (parse_int(value, signed_n) && signed_n < 0)  // VTK 9.1 dereferences null on NumberOfPoints="-4" (fuzz_mesh_vtp)
      throw bad(std::string(xml.substr(p + 1, eq - p - 1)) + "=" + std::string(value) + " is negative");
    if (!parse_int(value, n)) continue;  // not a count
    if (static_cast<double>(n) > capacity)
      throw bad(std::string(xml.substr(p + 1, eq - p - 1)) + "=" + std::string(value) + " cannot fit in " +
                std::to_string(data.size()) + " bytes");
  }
  // VTK 9.1 leaks an array iterator (vtkXMLReader::ReadArrayValues) for an
  // array it cannot decode, and an unknown "format" is the simplest such
  // array (found by tests/fuzz/fuzz_mesh.cpp): refuse it here.
  for (const char* element : {"<DataArray", "<Array"}) {
    for (size_t p = xml.find(element); p != std::string_view::npos; p = xml.find(element, p + 1)) {
      const std::string_view tag = xml.substr(p, xml.find('>', p) - p);
      const std::string format = xml_attribute(tag, "format");
      const std::string name = xml_attribute(tag, "Name").substr(0, 40);
      if (format != "ascii" && format != "binary" && format != "appended")
        throw bad((name.empty() ? std::string("an array") : "array '" + name + "'") +
                  (format.empty() ? " has no format" : " has format '" + format.substr(0, 40) + "'") +
                  " (expected ascii, binary or appended)");
      if (format != "binary" || xml_attribute(tag, "type") == "String" || tag.empty() || tag.back() == '/') continue;
      // Inline base64: VTK allocates what the decoded block header says
      // (found by the fuzzer: a 3 GB block size in a 600-byte file).
      const size_t body = p + tag.size() + 1;
      const size_t close = xml.find('<', body);
      if (close == std::string_view::npos) throw bad("unterminated array '" + name + "'");
      std::string digits;
      for (char c : xml.substr(body, close - body))
        if (!std::isspace(static_cast<unsigned char>(c))) digits += c;
      const auto header_word = [&](size_t words, size_t i) {  // word i of a header of `words` words
        const std::vector<unsigned char> h = base64_prefix(digits, words * header_size);
        if (h.size() < words * header_size) throw bad("array '" + name + "' is truncated (its header is incomplete)");
        std::uint64_t v = 0;
        for (size_t b = 0; b < header_size; ++b)
          v |= static_cast<std::uint64_t>(h[i * header_size + b]) << (8 * (big_endian ? header_size - 1 - b : b));
        return v;
      };
      const double decoded = static_cast<double>(digits.size()) * 3.0 / 4.0;  // bytes, at most
      if (!compressed) {
        if (static_cast<double>(header_word(1, 0)) > decoded)
          throw bad("array '" + name + "' claims more data than it holds (truncated?)");
        continue;
      }
      // [#blocks, block size, last block size, compressed sizes...], base64 of its own.
      const std::uint64_t blocks = header_word(3, 0);
      if (static_cast<double>(blocks) * static_cast<double>(header_size) > decoded)
        throw bad("array '" + name + "' has an impossible block count");
      const double unpacked = std::max(static_cast<double>(header_word(3, 1)), static_cast<double>(header_word(3, 2)));
      if (unpacked > 1100.0 * decoded + 1e6) throw bad("array '" + name + "' claims an impossible uncompressed size");
      const std::vector<unsigned char> h = base64_prefix(digits, static_cast<size_t>(3 + blocks) * header_size);
      if (h.size() < (3 + blocks) * header_size) throw bad("array '" + name + "' is truncated (its header is incomplete)");
      double packed = 0;
      for (std::uint64_t b = 0; b < blocks; ++b) {
        std::uint64_t v = 0;
        for (size_t k = 0; k < header_size; ++k)
          v |= static_cast<std::uint64_t>(h[(3 + b) * header_size + k]) << (8 * (big_endian ? header_size - 1 - k : k));
        packed += static_cast<double>(v);
      }
      if (packed > decoded) throw bad("array '" + name + "' runs past its end (truncated?)");
    }
  }
  if (appended == std::string::npos) return blank_string_arrays(path, std::move(data), appended);
  const size_t tag_end = data.find('>', appended);
  if (tag_end == std::string::npos) throw bad("unterminated <AppendedData>");
  if (xml_attribute(std::string_view(data).substr(appended, tag_end - appended), "encoding") != "raw")
    return blank_string_arrays(path, std::move(data), appended);
  // As VTK finds it: blanks after the tag, then '_' (VTK would take any
  // other byte as the start of the data).
  size_t start = tag_end + 1;
  while (start < data.size() && std::strchr(" \t\r\n", data[start]) != nullptr && data[start] != '\0') ++start;
  if (start >= data.size() || data[start] != '_') throw bad("the appended data does not start with '_'");
  const size_t base = start + 1;
  const size_t length = data.size() - base;
  auto read_header = [&](size_t at) {
    std::uint64_t v = 0;
    for (size_t b = 0; b < header_size; ++b) {
      const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(data[base + at + b]));
      v |= byte << (8 * (big_endian ? header_size - 1 - b : b));
    }
    return v;
  };
  static const char* const kTypes[] = {"Int8",  "UInt8",   "Int16",   "UInt16", "Int32", "UInt32",
                                       "Int64", "UInt64",  "Float32", "Float64", "String", "Bit"};
  for (const char* element : {"<DataArray", "<Array"}) {
    for (size_t p = xml.find(element); p != std::string_view::npos; p = xml.find(element, p + 1)) {
      const std::string_view tag = xml.substr(p, xml.find('>', p) - p);
      // VTK dereferences the array it could not create for an unknown type.
      const std::string type = xml_attribute(tag, "type");
      if (std::none_of(std::begin(kTypes), std::end(kTypes), [&](const char* t) { return type == t; }))
        throw bad("unknown array type '" + type.substr(0, 40) + "'");
      const std::string components = xml_attribute(tag, "NumberOfComponents");
      int nc = 1;
      if (!components.empty() && (!parse_int(std::string_view(components), nc) || nc < 1 || nc > 1024))
        throw bad("bad NumberOfComponents '" + components.substr(0, 40) + "'");
      if (xml_attribute(tag, "format") != "appended") continue;
      std::uint64_t offset = 0;
      if (!parse_int(std::string_view(xml_attribute(tag, "offset")), offset) || offset > length)
        throw bad("an array's offset lies beyond the end of the file");
      const std::string name = xml_attribute(tag, "Name");
      const auto need = [&](std::uint64_t bytes) {
        if (bytes > length - offset) throw bad("array '" + name + "' runs past the end of the file (truncated?)");
      };
      need(header_size);
      if (!compressed) {
        need(header_size + read_header(static_cast<size_t>(offset)));
        continue;
      }
      // Compressed: [#blocks, block size, last block size, compressed sizes...].
      need(3 * header_size);
      const std::uint64_t blocks = read_header(static_cast<size_t>(offset));
      if (blocks > length / header_size) throw bad("array '" + name + "' has an impossible block count");
      need((3 + blocks) * header_size);
      std::uint64_t packed = 0;
      for (std::uint64_t b = 0; b < blocks; ++b) {
        packed += read_header(static_cast<size_t>(offset + (3 + b) * header_size));
        if (packed > length) throw bad("array '" + name + "' runs past the end of the file (truncated?)");
      }
      need((3 + blocks) * header_size + packed);
      const double unpacked = static_cast<double>(read_header(static_cast<size_t>(offset + header_size))) *
                              static_cast<double>(blocks);
      if (unpacked > 1100.0 * static_cast<double>(packed) + 1e6)
        throw bad("array '" + name + "' claims an impossible uncompressed size");
    }
  }
  return blank_string_arrays(path, std::move(data), appended);
}

Soup read_vtp(const std::string& path) {
  const std::string bytes = checked_vtp_bytes(path);
  VtkSession vtk;
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->ReadFromInputStringOn();
  reader->SetInputString(bytes);
  reader->Update();
  if (reader->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(path, vtk_problem("cannot read VTP", reader->GetErrorCode(), vtk));
  return soup_of(path, reader->GetOutput());
}

// --- OBJ -------------------------------------------------------------------

Soup read_obj(const std::string& path) {
  const std::string text = read_text_file(path);
  Soup soup;
  std::vector<long long> pending;  // 1-based (positive) or resolved 0-based indices awaiting the range check
  std::vector<long> face_line;     // line of each polygon, for messages
  std::string_view rest(text);
  long line_no = 0;
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    ++line_no;
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    std::string_view cursor = line;
    const std::string_view key = next_token(cursor);
    const auto where = [&](const std::string& what) { return "line " + std::to_string(line_no) + ": " + what; };
    if (key == "v") {
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        const std::string_view t = next_token(cursor);
        if (!parse_double(t, p[static_cast<size_t>(c)]))
          throw FileError(path, where("a vertex needs three numbers, got '" + std::string(line.substr(0, 80)) + "'"));
      }
      if (soup.points.size() >= kMaxCount) throw FileError(path, "too many vertices");
      soup.points.push_back(p);  // a 4th (w) or colour values are ignored
    } else if (key == "f") {
      const size_t start = soup.indices.size();
      for (std::string_view t = next_token(cursor); !t.empty(); t = next_token(cursor)) {
        const std::string_view index = t.substr(0, t.find('/'));  // "v", "v/vt", "v//vn", "v/vt/vn"
        long long i = 0;
        if (!parse_int(index, i) || i == 0)
          throw FileError(path, where("bad face corner '" + std::string(t.substr(0, 40)) + "'"));
        if (i < 0) {  // relative to the vertices read so far
          i += static_cast<long long>(soup.points.size());
          if (i < 0) throw FileError(path, where("face corner '" + std::string(t) + "' points before the first vertex"));
        } else {
          i -= 1;
        }
        pending.push_back(i);
        soup.indices.push_back(0);
      }
      if (soup.indices.size() - start < 3) {  // a point or segment: not a polygon
        soup.indices.resize(start);
        pending.resize(start);
        continue;
      }
      soup.add_polygon_end();
      face_line.push_back(line_no);
    }
    // vt, vn, vp, g, o, s, l, p, usemtl, mtllib, ...: not geometry we keep
  }
  const auto nv = static_cast<long long>(soup.points.size());
  for (size_t p = 0; p < soup.polygons(); ++p)
    for (size_t k = soup.offsets[p]; k < soup.offsets[p + 1]; ++k) {
      const long long i = pending[static_cast<size_t>(k)];
      if (i >= nv)
        throw FileError(path, "line " + std::to_string(face_line[p]) + ": face refers to vertex " +
                                  std::to_string(i + 1) + " but the file has " + std::to_string(nv));
      soup.indices[static_cast<size_t>(k)] = static_cast<int>(i);
    }
  return soup;
}

// --- PLY -------------------------------------------------------------------

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type(std::string_view name, PlyType& t) {
  static const std::pair<const char*, PlyType> table[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, v] : table)
    if (name == n) {
      t = v;
      return true;
    }
  return false;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8;  // lists only
  PlyType type = PlyType::Float32;      // scalar type, or the list's item type
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Reads the values of a PLY body, binary or ASCII, with bounds checks.
class PlyBody {
 public:
  PlyBody(const std::string& path, std::string_view data, int format) : path_(path), data_(data), format_(format) {}

  bool ascii() const { return format_ == 0; }
  size_t remaining() const { return data_.size() - pos_; }

  double value(PlyType t) {
    if (ascii()) return ascii_value(t);
    const size_t n = ply_size(t);
    if (remaining() < n) truncated();
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (format_ == 2) std::reverse(b, b + n);  // big endian -> host (little endian assumed below)
    return decode_le(b, t);
  }

  [[noreturn]] void truncated() const {
    throw FileError(path_, "PLY data ends early (truncated file?)");
  }

 private:
  static double decode_le(const unsigned char* b, PlyType t) {
    std::uint64_t u = 0;
    for (size_t i = 0; i < ply_size(t); ++i) u |= static_cast<std::uint64_t>(b[i]) << (8 * i);
    switch (t) {
      case PlyType::Int8: return static_cast<std::int8_t>(u);
      case PlyType::UInt8: return static_cast<std::uint8_t>(u);
      case PlyType::Int16: return static_cast<std::int16_t>(u);
      case PlyType::UInt16: return static_cast<std::uint16_t>(u);
      case PlyType::Int32: return static_cast<std::int32_t>(u);
      case PlyType::UInt32: return static_cast<std::uint32_t>(u);
      case PlyType::Float32: {
        const auto bits = static_cast<std::uint32_t>(u);
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
      }
      case PlyType::Float64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0;
  }

  double ascii_value(PlyType t) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    if (end == pos_) truncated();
    const std::string_view tok = data_.substr(pos_, end - pos_);
    pos_ = end;
    double x = 0;
    if (t == PlyType::Float32 || t == PlyType::Float64) {
      if (!parse_double(tok, x)) bad(tok);  // kept as written, even for "float"
    } else {
      long long i = 0;
      if (!parse_int(tok, i)) bad(tok);
      x = static_cast<double>(i);
    }
    return x;
  }

  [[noreturn]] void bad(std::string_view tok) const {
    throw FileError(path_, "PLY data: '" + std::string(tok.substr(0, 40)) + "' is not a number of the declared type");
  }

  std::string path_;
  std::string_view data_;
  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
  size_t pos_ = 0;
};

Soup read_ply(const std::string& path) {
  const std::string data = read_text_file(path);
  if (data.compare(0, 4, "ply\n") != 0 && data.compare(0, 5, "ply\r\n") != 0)
    throw FileError(path, "not a PLY file (it does not start with 'ply')");
  int format = -1;
  std::vector<PlyElement> elements;
  size_t pos = 0;
  bool ended = false;
  while (pos < data.size()) {
    const size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string_view line = trim(std::string_view(data).substr(pos, nl - pos));
    pos = nl + 1;
    std::string_view cursor = line;
    const std::string_view key = next_token(cursor);
    const auto bad_header = [&](const std::string& what) {
      return FileError(path, "PLY header: " + what + " in '" + std::string(line.substr(0, 80)) + "'");
    };
    if (key == "ply" || key == "comment" || key == "obj_info" || key.empty()) continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      const std::string_view f = next_token(cursor);
      if (f == "ascii") format = 0;
      else if (f == "binary_little_endian") format = 1;
      else if (f == "binary_big_endian") format = 2;
      else throw bad_header("unknown format");
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(next_token(cursor));
      if (e.name.empty() || !parse_int(next_token(cursor), e.count)) throw bad_header("bad element");
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) throw bad_header("property before any element");
      PlyProperty p;
      std::string_view t = next_token(cursor);
      if (t == "list") {
        p.list = true;
        if (!ply_type(next_token(cursor), p.count_type) || !ply_type(next_token(cursor), p.type))
          throw bad_header("unknown type");
      } else if (!ply_type(t, p.type)) {
        throw bad_header("unknown type");
      }
      p.name = std::string(next_token(cursor));
      if (p.name.empty()) throw bad_header("property without a name");
      elements.back().properties.push_back(p);
    } else {
      throw bad_header("unexpected keyword");
    }
  }
  if (!ended) throw FileError(path, "PLY header has no end_header line (truncated or not a PLY file)");
  if (format < 0) throw FileError(path, "PLY header has no format line");

  PlyBody body(path, std::string_view(data).substr(pos), format);
  Soup soup;
  bool have_vertices = false;
  for (const PlyElement& e : elements) {
    // The smallest a record can be: bounds the count before anything is allocated.
    size_t min_record = 0;
    for (const PlyProperty& p : e.properties) min_record += body.ascii() ? 1 : ply_size(p.list ? p.count_type : p.type);
    if (min_record > 0 && e.count > body.remaining() / min_record) body.truncated();
    if (e.count > kMaxCount) throw FileError(path, "PLY element '" + e.name + "' is too large");
    const bool is_vertex = e.name == "vertex" && !have_vertices;
    const bool is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int corners = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (is_vertex && !p.list) {
        if (p.name == "x") xyz[0] = static_cast<int>(k);
        if (p.name == "y") xyz[1] = static_cast<int>(k);
        if (p.name == "z") xyz[2] = static_cast<int>(k);
      }
      if (is_face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index") && corners < 0)
        corners = static_cast<int>(k);
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        throw FileError(path, "PLY vertex element has no x, y and z properties");
      have_vertices = true;
      soup.points.resize(static_cast<size_t>(e.count));
    }
    if (e.properties.empty()) continue;  // nothing to read
    for (std::uint64_t r = 0; r < e.count; ++r) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        if (!p.list) {
          const double v = body.value(p.type);
          if (is_vertex)
            for (int c = 0; c < 3; ++c)
              if (xyz[c] == static_cast<int>(k)) soup.points[static_cast<size_t>(r)][static_cast<size_t>(c)] = v;
          continue;
        }
        const double n = body.value(p.count_type);
        if (!(n >= 0) || n > static_cast<double>(body.remaining()))
          body.truncated();  // a negative or impossible list length
        const auto count = static_cast<size_t>(n);
        const bool keep = is_face && corners == static_cast<int>(k);
        const size_t start = soup.indices.size();
        for (size_t i = 0; i < count; ++i) {
          const double v = body.value(p.type);
          if (!keep) continue;
          if (!have_vertices || !(v >= 0) || v >= static_cast<double>(soup.points.size()) || v != std::floor(v))
            throw FileError(path, "PLY face " + std::to_string(r) + " refers to vertex " +
                                      (std::isfinite(v) && std::fabs(v) < 1e18 && v == std::floor(v)
                                           ? std::to_string(static_cast<long long>(v))
                                           : std::to_string(v)) +
                                      " but the file has " + std::to_string(soup.points.size()) +
                                      " vertices before it");
          soup.indices.push_back(static_cast<int>(v));
        }
        if (keep) {
          if (count < 3)
            soup.indices.resize(start);  // not a polygon
          else
            soup.add_polygon_end();
        }
      }
    }
  }
  if (!have_vertices) throw FileError(path, "no polygons found (the PLY file has no vertex element)");
  return soup;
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
  check_for_writing(path, mesh.V, quads);  // before triangulate sees bad indices
  vspring::TriMesh tri;
  if (format == MeshFormat::STL) tri = vspring::triangulate(mesh);
  const Faces tris{tri.F.data(), tri.F.rows(), 3};
  write_any(path, mesh.V, quads, tris, header);
}

/// Writes a triangle mesh (world mm) atomically; see the quad version.
void write_mesh(const std::string& path, const vspring::TriMesh& mesh, const std::string& header) {
  const Faces tris{mesh.F.data(), mesh.F.rows(), 3};
  write_any(path, mesh.V, tris, tris, header);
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
  try {
    Soup soup;
    switch (format) {
      case MeshFormat::STL: soup = read_stl(path, size); break;
      case MeshFormat::OBJ: soup = read_obj(path); break;
      case MeshFormat::PLY: soup = read_ply(path); break;
      case MeshFormat::VTP: soup = read_vtp(path); break;
    }
    return finish(path, soup);
  } catch (const FileError&) {
    throw;
  } catch (const std::bad_alloc&) {
    // VTK's XML reader allocates what a (corrupt) size field claims.
    throw FileError(path, "corrupt file: reading it would need more memory than there is (a damaged size field?)");
  } catch (const std::exception& e) {
    throw FileError(path, std::string("cannot read: ") + e.what());
  }
}

namespace {

// "SPACE=RAS" / "SPACE=LPS" in text, as Slicer looks for it (RAS first).
std::optional<Space> space_in(std::string_view text) {
  if (text.find("SPACE=RAS") != std::string_view::npos) return Space::RAS;
  if (text.find("SPACE=LPS") != std::string_view::npos) return Space::LPS;
  return std::nullopt;
}

// The value of a VTP's field-data string array "SPACE": ASCII (character
// codes) or raw appended data; "" where it cannot be found or decoded.
std::string vtp_space_value(const std::string& data) {
  const size_t appended = data.find("<AppendedData");
  const std::string_view xml = std::string_view(data).substr(0, appended);
  const size_t fd = xml.find("<FieldData");
  if (fd == std::string_view::npos) return "";
  const size_t fd_end = std::min(xml.find("</FieldData>", fd), xml.size());
  size_t p = xml.find("Name=\"SPACE\"", fd);
  if (p >= fd_end) return "";
  const size_t start = xml.rfind('<', p);
  const size_t gt = xml.find('>', p);
  if (start == std::string_view::npos || gt >= fd_end) return "";
  const std::string_view tag = xml.substr(start, gt - start);
  if (xml_attribute(tag, "type") != "String") return "";
  const std::string format = xml_attribute(tag, "format");
  std::string value;
  if (format == "ascii") {
    const size_t close = xml.find('<', gt);
    std::string_view body = xml.substr(gt + 1, std::min(close, fd_end) - gt - 1);
    for (std::string_view tok = next_token(body); !tok.empty() && value.size() < 64; tok = next_token(body)) {
      int code = 0;
      if (!parse_int(tok, code) || code <= 0 || code > 127) break;
      value += static_cast<char>(code);
    }
    return value;
  }
  if (format != "appended" || appended == std::string::npos) return "";
  const size_t root = xml.find("<VTKFile");
  if (root == std::string_view::npos) return "";
  const std::string_view root_tag = xml.substr(root, xml.find('>', root) - root);
  if (!xml_attribute(root_tag, "compressor").empty()) return "";
  const size_t tag_end = data.find('>', appended);
  if (tag_end == std::string::npos ||
      xml_attribute(std::string_view(data).substr(appended, tag_end - appended), "encoding") != "raw")
    return "";
  size_t base = data.find('_', tag_end);
  if (base == std::string::npos) return "";
  ++base;
  std::uint64_t offset = 0;
  if (!parse_int(std::string_view(xml_attribute(tag, "offset")), offset)) return "";
  const size_t header_size = xml_attribute(root_tag, "header_type") == "UInt64" ? 8 : 4;
  const bool big_endian = xml_attribute(root_tag, "byte_order") == "BigEndian";
  if (offset > data.size() - base || data.size() - base - offset < header_size) return "";
  std::uint64_t length = 0;
  for (size_t b = 0; b < header_size; ++b) {
    const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(data[base + offset + b]));
    length |= byte << (8 * (big_endian ? header_size - 1 - b : b));
  }
  const size_t from = base + static_cast<size_t>(offset) + header_size;
  const size_t n = static_cast<size_t>(std::min<std::uint64_t>({length, 64, data.size() - from}));
  for (size_t i = 0; i < n && data[from + i] != '\0'; ++i) value += data[from + i];
  return value;
}

}  // namespace

std::optional<Space> read_mesh_space(const std::string& path) {
  const MeshFormat format = mesh_format_for(path);
  const std::string data = read_text_file(path);
  switch (format) {
    case MeshFormat::STL: {
      // Binary: the 80-byte header; ASCII: the "solid ..." line.
      const std::string_view head = std::string_view(data).substr(0, 80);
      if (auto s = space_in(head)) return s;
      return space_in(std::string_view(data).substr(0, std::min(data.find('\n'), size_t{256})));
    }
    case MeshFormat::OBJ: {
      // Comment lines before the first data line (vtkOBJReader's comment).
      std::string_view rest(data);
      while (!rest.empty()) {
        const size_t nl = rest.find('\n');
        const std::string_view line = trim(rest.substr(0, nl));
        rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
        if (line.empty()) continue;
        if (line.front() != '#') break;
        if (auto s = space_in(line)) return s;
      }
      return std::nullopt;
    }
    case MeshFormat::PLY: {
      const size_t end = data.find("end_header");
      std::string_view header = std::string_view(data).substr(0, end);
      while (!header.empty()) {
        const size_t nl = header.find('\n');
        std::string_view line = trim(header.substr(0, nl));
        header.remove_prefix(nl == std::string_view::npos ? header.size() : nl + 1);
        std::string_view cursor = line;
        if (next_token(cursor) != "comment") continue;
        if (auto s = space_in(cursor)) return s;
      }
      return std::nullopt;
    }
    case MeshFormat::VTP: {
      const std::string value = vtp_space_value(data);
      if (value.find("RAS") != std::string::npos) return Space::RAS;
      if (value.find("LPS") != std::string::npos) return Space::LPS;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::string header_with_space(const std::string& text, Space space) {
  const std::string tag = std::string("SPACE=") + space_name(space);
  return text.empty() ? tag : text + ", " + tag;
}

}  // namespace trusmesh::io
