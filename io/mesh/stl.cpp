// io/mesh/stl.cpp — STL through VTK 9.1's vtkSTLReader and vtkSTLWriter.
//
// VTK reads and writes STL as well as a hand-written reader would, except
// that it trusts a binary file's triangle count and sniffs binary/ASCII by
// content; so read_stl checks both first: a binary file must be exactly
// 84 + 50 n bytes for the n its header states, an ASCII one must be text
// starting with "solid" (so that VTK cannot send it to the binary parser).
// Both VTK classes take a file name only (no stream or string input in
// 9.1), so the byte/stream versions go through a private temporary file.
#include "io/mesh/stl.h"

#include "core/session/text.h"

#include "io/mesh/vtk_session.h"

#include <vtkErrorCode.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace trusmesh::io::mesh {
namespace {
namespace fs = std::filesystem;

// A private temporary file NAME.stl, removed when this goes.
class TempStl {
 public:
  explicit TempStl(const std::string& name) {
    std::string tmpl = (fs::temp_directory_path() / "trusmesh-stl-XXXXXX.stl").string();
    const int fd = ::mkstemps(tmpl.data(), 4);
    if (fd < 0) throw FileError(name, std::string("cannot create a temporary file: ") + std::strerror(errno));
    ::close(fd);
    path_ = tmpl;
  }
  ~TempStl() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempStl(const TempStl&) = delete;
  TempStl& operator=(const TempStl&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// As kwsys counts text: 0x20..0x7F, \n, \r, \t.
bool is_text_byte(unsigned char c) { return c == '\t' || c == '\n' || c == '\r' || (c >= 0x20 && c <= 0x7F); }

std::uint32_t get_le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// Refuses what VTK would misread (see the file comment): `head` is the
// file's first bytes (up to 256), `size` its size.
void check_stl(const std::string& name, std::string_view head, std::uintmax_t size) {
  const bool got84 = head.size() >= 84;
  const auto* h = reinterpret_cast<const unsigned char*>(head.data());
  const bool binary_ok = got84 && size == 84 + 50 * static_cast<std::uintmax_t>(get_le32(h + 80));
  if (binary_ok) return;
  // Must be ASCII: "solid" after optional blanks, and text as VTK judges it
  // (kwsys DetectFileType: under 5 % of the first 256 bytes outside
  // printable ASCII, \n, \r, \t; here with some margin), so that VTK takes
  // its ASCII parser, which stops at the end of the file.
  const std::string_view text = head.substr(0, 256);
  const size_t n = text.size();
  size_t i = 0;
  while (i < n && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  const bool solid = text.compare(i, 5, "solid") == 0;
  const auto odd = static_cast<size_t>(std::count_if(
      text.begin(), text.end(), [](char c) { return !is_text_byte(static_cast<unsigned char>(c)); }));
  const bool looks_text = n > 0 && static_cast<double>(odd) < 0.04 * static_cast<double>(n);
  if (solid && looks_text) return;
  if (got84) {
    const std::uint32_t count = get_le32(h + 80);
    throw FileError(name, "not a valid STL file: as binary STL its header promises " + std::to_string(count) +
                              " triangles (" + std::to_string(84 + 50 * static_cast<std::uintmax_t>(count)) +
                              " bytes) but the file has " + std::to_string(size) +
                              " bytes (truncated or corrupt), and it is not ASCII STL text");
  }
  throw FileError(name, "not a valid STL file: too short for binary STL (" + std::to_string(size) +
                            " bytes) and not ASCII STL text");
}

Soup vtk_read(const std::string& name, const std::string& file) {
  VtkSession vtk;
  auto reader = vtkSmartPointer<vtkSTLReader>::New();
  reader->SetFileName(file.c_str());
  reader->SetMerging(0);  // VTK's merging drops triangles that become degenerate; merge in finish()
  reader->SetScalarTags(0);
  reader->Update();
  if (reader->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(name, vtk_problem("cannot read STL", reader->GetErrorCode(), vtk));
  return soup_of(name, reader->GetOutput());
}

}  // namespace

Soup read_stl_file(const std::string& name, const std::string& file) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw FileError(name, "cannot read the file size: " + ec.message());
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(name, "cannot open for reading (permissions?)");
  char head[256] = {};
  in.read(head, sizeof head);
  check_stl(name, std::string_view(head, static_cast<size_t>(in.gcount())), size);
  return vtk_read(name, file);
}

Soup read_stl(const std::string& name, const std::string& bytes) {
  check_stl(name, std::string_view(bytes).substr(0, 256), bytes.size());
  TempStl tmp(name);
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    put_bytes(out, name, bytes);
  }
  return vtk_read(name, tmp.path());
}

void write_stl_file(const std::string& name, const std::string& file, const vspring::Points& V, const Faces& tris,
                    const std::string& header) {
  // 80-byte binary header: one line of text (VTK pads it). A binary STL
  // must not start with "solid" (readers would take it for ASCII STL, and
  // VTK refuses it): such a header gets a leading '_'.
  std::string h = header;
  for (char& c : h)
    if (c == '\n' || c == '\r' || c == '\0') c = ' ';
  const size_t first = h.find_first_not_of(" \t");
  const std::string lead = to_lower(first == std::string::npos ? "" : h.substr(first, 5));
  if (lead == "solid") h = "_" + h;
  if (h.size() > 80) h.resize(80);
  VtkSession vtk;
  auto writer = vtkSmartPointer<vtkSTLWriter>::New();
  writer->SetInputData(to_polydata(V, tris));
  writer->SetFileName(file.c_str());
  writer->SetFileTypeToBinary();
  writer->SetHeader(h.c_str());
  const int ok = writer->Write();
  if (ok != 1 || writer->GetErrorCode() != vtkErrorCode::NoError || vtk.has_errors())
    throw FileError(name, vtk_problem("cannot write STL", writer->GetErrorCode(), vtk));
}

std::string stl_bytes(const std::string& name, const vspring::Points& V, const Faces& tris, const std::string& header) {
  TempStl tmp(name);
  write_stl_file(name, tmp.path(), V, tris, header);
  std::ifstream in(tmp.path(), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) throw FileError(name, "cannot read back the temporary STL file");
  return s.str();
}

std::optional<Space> stl_space(std::string_view bytes) {
  // Binary: the 80-byte header; ASCII: the "solid ..." line.
  if (auto s = space_in(bytes.substr(0, 80))) return s;
  return space_in(bytes.substr(0, std::min(bytes.find('\n'), size_t{256})));
}

}  // namespace trusmesh::io::mesh
