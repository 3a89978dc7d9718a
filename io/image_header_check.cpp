// io/image_header_check.cpp — the header of an image file, checked before
// its pixels are read (io/image_header_check.h): formats, where the data
// are (MetaImage, NRRD and NIfTI headers parsed here for the few fields the
// size check needs: ITK's readers fail on a short file with a generic
// message, and its NIfTI reader zero-fills a cut .nii.gz), and ITK's
// reading of the header with every refusal and note of read_image.
#include "io/image_header_check.h"

#include "core/session/text.h"

#include "io/image_io.h"

#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <Eigen/LU>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>
#include <zlib.h>

namespace trusmesh::io::image {
namespace fs = std::filesystem;

namespace {



std::string format_gb(double bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
  return buf;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::uintmax_t file_size_or_zero(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

}  // namespace

/// The PixelType of an ITK component type (32-bit longs map to the 32-bit
/// types); nullopt for 64-bit integers and unknown types.
std::optional<PixelType> pixel_type_of(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return PixelType::UInt8;
    case C::CHAR: return PixelType::Int8;
    case C::USHORT: return PixelType::UInt16;
    case C::SHORT: return PixelType::Int16;
    case C::UINT: return PixelType::UInt32;
    case C::INT: return PixelType::Int32;
    case C::ULONG:
      if (sizeof(unsigned long) == 4) return PixelType::UInt32;
      return std::nullopt;
    case C::LONG:
      if (sizeof(long) == 4) return PixelType::Int32;
      return std::nullopt;
    case C::FLOAT: return PixelType::Float32;
    case C::DOUBLE: return PixelType::Float64;
    default: return std::nullopt;
  }
}

std::string extension_of(const std::string& path) {
  const std::string name = to_lower(fs::path(path).filename().string());
  if (name.size() > 7 && name.compare(name.size() - 7, 7, ".nii.gz") == 0) return ".nii.gz";
  return fs::path(name).extension().string();
}

std::optional<Format> format_of(const std::string& ext) {
  if (ext == ".mha") return Format::MetaImage;
  if (ext == ".mhd") return Format::MetaHeader;
  if (ext == ".nrrd") return Format::Nrrd;
  if (ext == ".nhdr") return Format::NrrdHeader;
  if (ext == ".nii") return Format::Nifti;
  if (ext == ".nii.gz") return Format::NiftiGz;
  return std::nullopt;
}

const char* format_name(Format f) {
  switch (f) {
    case Format::MetaImage:
    case Format::MetaHeader: return "MetaImage";
    case Format::Nrrd:
    case Format::NrrdHeader: return "NRRD";
    case Format::Nifti:
    case Format::NiftiGz: return "NIfTI";
  }
  return "image";
}

itk::ImageIOBase::Pointer make_io(Format f) {
  switch (f) {
    case Format::MetaImage:
    case Format::MetaHeader: return itk::MetaImageIO::New().GetPointer();
    case Format::Nrrd:
    case Format::NrrdHeader: return itk::NrrdImageIO::New().GetPointer();
    case Format::Nifti:
    case Format::NiftiGz: return itk::NiftiImageIO::New().GetPointer();
  }
  return nullptr;
}

std::string unsupported(const std::string& ext, const char* formats) {
  if (ext.empty()) return std::string("no file extension, so no image format (use ") + formats + ")";
  return "unsupported image format '" + ext + "' (use " + formats + ")";
}

/// ITK's descriptions are multi-line, repeat the file name and name the
/// class and its address; NRRD's (teem) nest every caller's complaint. Keep
/// the gist: one line, without the path, the innermost complaint, at most 200
/// characters.
std::string short_itk_message(const itk::ExceptionObject& e, const std::string& path) {
  std::string d = e.GetDescription();
  for (const std::string& p : {path, fs::absolute(path).string()}) {
    for (size_t at; !p.empty() && (at = d.find(p)) != std::string::npos;) d.replace(at, p.size(), "the file");
  }
  static const std::regex itk_prefix(R"((itk::ERROR: |ITK ERROR: )?[A-Za-z]+\(0x[0-9a-fA-F]+\): )");
  d = std::regex_replace(d, itk_prefix, "");
  const size_t teem = d.rfind("[nrrd] ");
  if (teem != std::string::npos) d = d.substr(teem + 7);
  std::string out;
  bool space = false;
  for (char c : d) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  if (out.size() > 200) out = out.substr(0, 197) + "...";
  return out.empty() ? "unknown ITK error" : out;
}

const char* component_name(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return "uint8";
    case C::CHAR: return "int8";
    case C::USHORT: return "uint16";
    case C::SHORT: return "int16";
    case C::UINT: return "uint32";
    case C::INT: return "int32";
    case C::ULONG: return sizeof(unsigned long) == 8 ? "uint64" : "uint32";
    case C::LONG: return sizeof(long) == 8 ? "int64" : "int32";
    case C::ULONGLONG: return "uint64";
    case C::LONGLONG: return "int64";
    case C::FLOAT: return "float32";
    case C::DOUBLE: return "float64";
    default: return "unknown";
  }
}

std::string format_count(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string describe(const std::array<std::uintmax_t, 3>& n, int n_comp, const char* type) {
  std::string s = std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]);
  if (n_comp == 3) s += " RGB";
  if (n_comp == 4) s += " RGBA";
  return s + " " + type;
}

namespace {
// ---------------------------------------------------------------------------
// What the header says about where the data are, read independently of ITK
// so that a short file gets a message with numbers instead of ITK's generic
// "read failed". Only the fields needed for that are parsed.


/// MetaImage header: "Key = Value" lines up to ElementDataFile.
DataLayout meta_layout(const std::string& path) {
  DataLayout d;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  long header_size = 0;
  std::uintmax_t pos = 0;
  std::set<std::string> frames;
  while (std::getline(in, line)) {
    pos += line.size() + 1;
    if (pos > (64u << 20)) break;  // not a header any more
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    const std::string k = to_lower(key);
    if (k == "compresseddata") d.compressed = to_lower(value) == "true";
    if (k == "compresseddatasize") d.compressed_size = std::strtoull(value.c_str(), nullptr, 10);
    if (k == "headersize") header_size = std::strtol(value.c_str(), nullptr, 10);
    // MetaIO reads "nan" or "1,5" in these fields as the end of the header
    // and then complains "DimSize required and not defined."; say what is
    // wrong instead.
    if (k == "elementspacing" || k == "offset" || k == "origin" || k == "position" || k == "transformmatrix" ||
        k == "rotation" || k == "orientation" || k == "dimsize" || k == "elementsize" || k == "centerofrotation") {
      std::istringstream numbers(value);
      bool ok = true;
      int count = 0;
      for (std::string token; numbers >> token; ++count) {
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        ok = ok && end == token.c_str() + token.size() && std::isfinite(v);
      }
      if (!ok || count == 0)
        throw FileError(path, "invalid MetaImage header: " + key + " = '" + value.substr(0, 60) +
                                  "' is not a list of finite numbers");
    }
    // A PLUS sequence metafile: one Seq_FrameNNNN_* group of fields per
    // tracked 2D frame (its "Kinds = domain domain list" is also written
    // for reconstructed volumes, so it says nothing by itself).
    if (key.rfind("Seq_Frame", 0) == 0) frames.insert(key.substr(0, key.find('_', 9)));
    if (k == "elementdatafile") {
      if (value == "LOCAL") {
        d.data_file = path;
        d.offset = pos;
        d.known = true;
      } else if (value.rfind("LIST", 0) == 0 || value.find('%') != std::string::npos) {
        // a list of slice files or a pattern: not checked here, ITK reports problems
      } else {
        fs::path f(value);
        if (f.is_relative()) f = fs::path(path).parent_path() / f;
        d.data_file = f;
        d.offset = header_size > 0 ? static_cast<std::uintmax_t>(header_size) : 0;
        d.known = header_size >= 0;  // -1: the data are at the end of the file
      }
      break;
    }
  }
  d.frames = static_cast<int>(frames.size());
  return d;
}

/// NRRD header: "field: value" lines up to the first blank line.
DataLayout nrrd_layout(const std::string& path) {
  DataLayout d;
  std::ifstream in(path, std::ios::binary);
  std::string line, encoding = "raw", datafile;
  std::uintmax_t pos = 0;
  bool skips = false, first = true;
  while (std::getline(in, line)) {
    pos += line.size() + 1;
    if (first) {
      first = false;
      if (line.rfind("NRRD", 0) != 0) return d;
      continue;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    if (line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = to_lower(trim(line.substr(0, colon)));
    std::string value = trim(line.substr(colon + 1));
    if (!value.empty() && value[0] == '=') continue;  // key:=value pairs
    if (key == "encoding") encoding = to_lower(value);
    if (key == "data file" || key == "datafile") datafile = value;
    if ((key == "byte skip" || key == "byteskip" || key == "line skip" || key == "lineskip") && value != "0") skips = true;
    if (key == "kinds" && to_lower(value).find("list") != std::string::npos) d.list_kinds = "kinds: " + value;
    if (key == "sizes") {  // teem reads "-5" as a huge unsigned size and then says "size is zero!"
      std::istringstream sizes(value);
      for (std::string token; sizes >> token;)
        if (token.find_first_not_of("0123456789") != std::string::npos || std::strtoull(token.c_str(), nullptr, 10) == 0)
          throw FileError(path, "invalid NRRD header: sizes: '" + value.substr(0, 60) + "': sizes must be positive integers");
    }
    if (pos > (16u << 20)) return d;
  }
  if (!datafile.empty()) {
    // "LIST" or a pattern with a format and numbers: several files
    if (datafile.rfind("LIST", 0) == 0 || datafile.find(' ') != std::string::npos) return d;
    fs::path f(datafile);
    if (f.is_relative()) f = fs::path(path).parent_path() / f;
    d.data_file = f;
    d.offset = 0;
  } else {
    d.data_file = path;
    d.offset = pos;
  }
  d.compressed = encoding != "raw";
  d.known = !skips && (encoding == "raw" || encoding == "gzip" || encoding == "gz" || encoding == "bzip2" ||
                       encoding == "bz2");
  return d;
}

/// NIfTI-1 .nii: 348-byte header, data from vox_offset.
DataLayout nifti_layout(const std::string& path, bool gz) {
  DataLayout d;
  d.data_file = path;
  unsigned char h[348];
  if (gz) {
    gzFile z = gzopen(path.c_str(), "rb");
    if (!z) return d;
    const int got = gzread(z, h, sizeof h);
    gzclose(z);
    if (got != static_cast<int>(sizeof h)) return d;
    d.compressed = true;
    d.gzip_stream = true;
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return d;
  }
  std::int32_t sizeof_hdr;
  std::memcpy(&sizeof_hdr, h, 4);
  bool swap = false;
  if (sizeof_hdr != 348) {
    std::int32_t s = static_cast<std::int32_t>((static_cast<std::uint32_t>(h[0]) << 24) |
                                               (static_cast<std::uint32_t>(h[1]) << 16) |
                                               (static_cast<std::uint32_t>(h[2]) << 8) | h[3]);
    if (s != 348) return d;
    swap = true;
  }
  auto header_float = [&](int at) {
    unsigned char b[4];
    std::memcpy(b, h + at, 4);
    if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
    float f;
    std::memcpy(&f, b, 4);
    return f;
  };
  // ITK turns non-finite geometry into a matrix that VNL aborts on (it calls
  // abort(), not throw): pixdim[1..3], the quaternion and qoffset, and the
  // sform rows must be finite before ITK sees the header.
  const std::pair<int, const char*> geometry[] = {
      {80, "pixdim[1]"},    {84, "pixdim[2]"},    {88, "pixdim[3]"},    {256, "quatern_b"},   {260, "quatern_c"},
      {264, "quatern_d"},   {268, "qoffset_x"},   {272, "qoffset_y"},   {276, "qoffset_z"},   {280, "srow_x[0]"},
      {284, "srow_x[1]"},   {288, "srow_x[2]"},   {292, "srow_x[3]"},   {296, "srow_y[0]"},   {300, "srow_y[1]"},
      {304, "srow_y[2]"},   {308, "srow_y[3]"},   {312, "srow_z[0]"},   {316, "srow_z[1]"},   {320, "srow_z[2]"},
      {324, "srow_z[3]"}};
  for (const auto& [at, name] : geometry)
    if (!std::isfinite(header_float(at)))
      throw FileError(path, std::string("invalid NIfTI header: ") + name + " is not a finite number");
  const float vox_offset = header_float(108);
  if (!(vox_offset >= 0) || !std::isfinite(vox_offset)) return d;
  d.offset = static_cast<std::uintmax_t>(std::max(352.0f, vox_offset));
  d.known = true;
  return d;
}

/// Uncompressed length of a gzip file, and zlib's complaint if the stream
/// is cut or corrupt (empty when it ended cleanly).
std::pair<std::uintmax_t, std::string> gunzipped_size(const std::string& path) {
  gzFile z = gzopen(path.c_str(), "rb");
  if (!z) return {0, "cannot open"};
  gzbuffer(z, 1 << 18);
  std::vector<char> buf(1 << 20);
  std::uintmax_t total = 0;
  std::string problem;
  for (;;) {
    const int got = gzread(z, buf.data(), static_cast<unsigned>(buf.size()));
    if (got < 0) {
      int errnum = 0;
      problem = gzerror(z, &errnum);
      break;
    }
    if (got == 0) break;
    total += static_cast<std::uintmax_t>(got);
  }
  int errnum = 0;
  const char* msg = gzerror(z, &errnum);
  if (problem.empty() && errnum != Z_OK && errnum != Z_STREAM_END) problem = msg ? msg : "zlib error";
  const int rc = gzclose(z);
  if (problem.empty() && rc == Z_BUF_ERROR) problem = "unexpected end of file";
  return {total, problem};
}

/// The gzip trailer's ISIZE (uncompressed length mod 2^32 of the last member).
std::optional<std::uint32_t> gzip_isize(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto n = static_cast<std::streamoff>(in.tellg());
  if (!in || n < 18) return std::nullopt;
  unsigned char t[4];
  in.seekg(n - 4);
  if (!in.read(reinterpret_cast<char*>(t), 4)) return std::nullopt;
  return static_cast<std::uint32_t>(t[0]) | static_cast<std::uint32_t>(t[1]) << 8 |
         static_cast<std::uint32_t>(t[2]) << 16 | static_cast<std::uint32_t>(t[3]) << 24;
}

DataLayout data_layout(const std::string& path, Format f) {
  switch (f) {
    case Format::MetaImage:
    case Format::MetaHeader: return meta_layout(path);
    case Format::Nrrd:
    case Format::NrrdHeader: return nrrd_layout(path);
    case Format::Nifti: return nifti_layout(path, false);
    case Format::NiftiGz: return nifti_layout(path, true);
  }
  return {};
}
}  // namespace

namespace {

// 1. Where the header says the data are (ITK's NRRD reader fails on a
// missing data file with a generic message), then ITK's reading of it.
itk::ImageIOBase::Pointer read_itk_header(const std::string& path, Format format, const DataLayout& layout) {
  std::error_code ec;
  if (!layout.data_file.empty() && layout.data_file != fs::path(path)) {
    if (!fs::exists(layout.data_file, ec))
      throw FileError(path, "the data file " + layout.data_file.string() + " named in the header does not exist");
    if (fs::is_directory(layout.data_file, ec))
      throw FileError(path, "the data file " + layout.data_file.string() + " named in the header is a folder");
  }
  itk::ImageIOBase::Pointer io = make_io(format);
  const char* fname = format_name(format);
  {
    // MetaIO says what is wrong with a header only on std::cerr ("DimSize
    // required and not defined.") and then throws "File cannot be read";
    // catch its words for the message. (Another thread writing to std::cerr
    // during these microseconds would be caught too.)
    const bool meta = format == Format::MetaImage || format == Format::MetaHeader;
    std::ostringstream said;
    std::streambuf* const cerr_buf = meta ? std::cerr.rdbuf(said.rdbuf()) : nullptr;
    auto restore = [&] {
      if (meta) std::cerr.rdbuf(cerr_buf);
    };
    auto first_complaint = [&]() -> std::string {
      std::istringstream lines(said.str());
      std::string l;
      while (std::getline(lines, l))
        if (!trim(l).empty()) return trim(l);
      return "";
    };
    try {
      const bool ok = io->CanReadFile(path.c_str());
      if (ok) {
        io->SetFileName(path);
        io->ReadImageInformation();
      }
      restore();
      if (!ok) {
        const std::string why = first_complaint();
        throw FileError(path, std::string("not a valid ") + fname + " file (the header could not be parsed" +
                                  (why.empty() ? "" : ": " + why) + ")");
      }
    } catch (const itk::ExceptionObject& e) {
      restore();
      const std::string why = first_complaint();
      throw FileError(path, std::string("cannot read the ") + fname +
                                " header: " + (why.empty() ? short_itk_message(e, path) : why));
    } catch (...) {
      restore();
      throw;
    }
  }

  return io;
}

// 2. Dimension, sizes, components and pixel type.
void check_shape(const std::string& path, ImageHeader& h) {
  itk::ImageIOBase* const io = h.io.GetPointer();
  std::vector<std::string>& notes = h.notes;
  const unsigned dim = io->GetNumberOfDimensions();
  std::vector<std::uintmax_t> n(dim);
  for (unsigned d = 0; d < dim; ++d) n[d] = io->GetDimensions(d);
  auto size_text = [&] {
    std::string s;
    for (unsigned d = 0; d < dim; ++d) s += (d ? " x " : "") + std::to_string(n[d]);
    return s;
  };
  if (dim < 3)
    throw FileError(path, "is a " + std::to_string(dim) + "D image (" + size_text() + "); a 3D volume is needed");
  if (dim > 3) {
    bool singleton = true;
    for (unsigned d = 3; d < dim; ++d) singleton = singleton && n[d] == 1;
    if (!singleton)
      throw FileError(path, "is a " + std::to_string(dim) + "D image (" + size_text() +
                                "), a series of volumes; a single 3D volume is needed");
    notes.push_back("the file is " + std::to_string(dim) + "D with a single volume (" + size_text() +
                    "); read as 3D");
  }
  const std::array<std::uintmax_t, 3> n3{n[0], n[1], n[2]};
  for (int d = 0; d < 3; ++d)
    if (n3[d] == 0 || n3[d] > static_cast<std::uintmax_t>(std::numeric_limits<int>::max()))
      throw FileError(path, "invalid size along axis " + std::to_string(d) + " (" + size_text() +
                                "): sizes must be positive");

  const int n_comp = static_cast<int>(io->GetNumberOfComponents());
  const itk::IOPixelEnum ptype = io->GetPixelType();
  const itk::IOComponentEnum ctype = io->GetComponentType();
  if (ptype == itk::IOPixelEnum::COMPLEX)
    throw FileError(path, "has complex pixels; only scalar, RGB and RGBA images are supported");
  if (!(n_comp == 1 || n_comp == 3 || n_comp == 4))
    throw FileError(path, "has " + std::to_string(n_comp) +
                              " components per voxel (a vector image); only scalar, RGB and RGBA images are supported");
  const std::optional<PixelType> type = pixel_type_of(ctype);
  if (!type)
    throw FileError(path, std::string("unsupported pixel type ") + component_name(ctype) +
                              " (use uint8, int8, uint16, int16, uint32, int32, float32 or float64)");

  h.dim = dim;
  h.n = n;
  h.n3 = n3;
  h.n_comp = n_comp;
  h.ptype = ptype;
  h.ctype = ctype;
  h.type = *type;
}

// 3. Geometry a Volume can use.
void check_geometry(const std::string& path, ImageHeader& h) {
  itk::ImageIOBase* const io = h.io.GetPointer();
  const std::array<std::uintmax_t, 3>& n3 = h.n3;
  std::vector<std::string>& notes = h.notes;
  VoxelGrid grid;
  for (int d = 0; d < 3; ++d) {
    grid.size[d] = static_cast<int>(n3[d]);
    grid.spacing(d) = io->GetSpacing(d);
    grid.origin(d) = io->GetOrigin(d);
    const std::vector<double> axis = io->GetDirection(d);
    for (int r = 0; r < 3; ++r) grid.direction(r, d) = r < static_cast<int>(axis.size()) ? axis[r] : 0.0;
  }
  for (int d = 0; d < 3; ++d) {
    const double s = grid.spacing(d);
    if (!std::isfinite(s)) throw FileError(path, "spacing along axis " + std::to_string(d) + " is not a finite number");
    if (s <= 0)
      throw FileError(path, "spacing along axis " + std::to_string(d) + " is " + (s == 0 ? "zero" : "negative") +
                                "; spacings must be positive");
  }
  if (!grid.origin.allFinite()) throw FileError(path, "the origin is not finite");
  if (!grid.direction.allFinite()) throw FileError(path, "the direction matrix is not finite");
  const double det = grid.direction.determinant();
  const double col_scale = grid.direction.colwise().norm().prod();
  if (!(std::abs(det) > 1e-6 * std::max(col_scale, 1e-300)) || col_scale == 0)
    throw FileError(path, "the direction matrix is singular (determinant " + std::to_string(det) + ")");
  check_extent(path, grid);
  const double ortho = (grid.direction.transpose() * grid.direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-4) notes.push_back("the direction matrix is not orthonormal (deviation " + std::to_string(ortho) + ")");

  h.grid = grid;
}

// 4. Does it fit in memory, and is everything there?
void check_data(const std::string& path, ImageHeader& h) {
  itk::ImageIOBase* const io = h.io.GetPointer();
  const DataLayout& layout = h.layout;
  const std::array<std::uintmax_t, 3>& n3 = h.n3;
  const int n_comp = h.n_comp;
  const itk::IOComponentEnum ctype = h.ctype;
  const std::optional<PixelType> type = h.type;
  const std::uintmax_t voxels = n3[0] * n3[1] * n3[2];
  const size_t comp_size = io->GetComponentSize();
  const double native_bytes = static_cast<double>(voxels) * n_comp * static_cast<double>(comp_size);
  const double needed = static_cast<double>(voxels) * sizeof(float) +
                        ((*type == PixelType::Float32 && n_comp == 1) ? 0.0 : native_bytes);
  const double ram = physical_memory_bytes();
  if (ram > 0 && needed > 0.9 * ram)
    throw FileError(path, "too large: header says " + describe(n3, n_comp, component_name(ctype)) + ", which needs " +
                              format_gb(needed) + " of memory to read (this machine has " + format_gb(ram) + ")");

  if (layout.known) {
    const std::uintmax_t total = file_size_or_zero(layout.data_file);
    const std::uintmax_t have = total > layout.offset ? total - layout.offset : 0;
    const std::string where =
        layout.data_file == fs::path(path) ? std::string() : " in " + layout.data_file.string();
    if (!layout.compressed && static_cast<double>(have) < native_bytes)
      throw FileError(path, "truncated: header says " + describe(n3, n_comp, component_name(ctype)) + " (" +
                                format_count(native_bytes) + " bytes) but the data is " + std::to_string(have) +
                                " bytes" + where);
    if (layout.compressed && layout.compressed_size > 0 && have < layout.compressed_size)
      throw FileError(path, "truncated: header says " + std::to_string(layout.compressed_size) +
                                " bytes of compressed data but the file holds " + std::to_string(have) + where);
    if (layout.compressed && have == 0 && !layout.gzip_stream)
      throw FileError(path, "truncated: the header is not followed by any data");
  }
  if (layout.gzip_stream) {
    // ITK's NIfTI reader accepts a cut .nii.gz and returns zeros for the
    // missing part. The gzip trailer says the uncompressed length (mod 2^32):
    // if it matches, the stream is whole; otherwise decompress to count.
    const double need = static_cast<double>(layout.offset) + native_bytes;
    const std::optional<std::uint32_t> isize = gzip_isize(path);
    if (!isize || static_cast<double>(*isize) != std::fmod(need, 4294967296.0)) {
      const auto [total, problem] = gunzipped_size(path);
      const std::uintmax_t have = total > layout.offset ? total - layout.offset : 0;
      if (static_cast<double>(total) < need)
        throw FileError(path, "truncated: header says " + describe(n3, n_comp, component_name(ctype)) + " (" +
                                  format_count(native_bytes) + " bytes) but the data is " + std::to_string(have) +
                                  " bytes after decompression" + (problem.empty() ? "" : " (" + problem + ")"));
      if (!problem.empty()) throw FileError(path, "corrupt compressed data: " + problem);
    }
  }
  h.comp_size = comp_size;
  h.native_bytes = native_bytes;
}

}  // namespace

ImageHeader read_image_header(const std::string& path, Format format) {
  ImageHeader h;
  h.layout = data_layout(path, format);
  h.io = read_itk_header(path, format, h.layout);
  check_shape(path, h);
  check_geometry(path, h);
  check_data(path, h);
  const DataLayout& layout = h.layout;
  const VoxelGrid& grid = h.grid;
  std::vector<std::string>& notes = h.notes;
  char kspacing[32];
  std::snprintf(kspacing, sizeof kspacing, "%g", grid.spacing(2));
  if (layout.frames > 0)
    notes.push_back("a PLUS sequence of " + std::to_string(grid.size[2]) + " tracked 2D frames (" +
                    std::to_string(layout.frames) + " with Seq_Frame fields), read as a 3D volume with the frames along k; their "
                    "tracked poses are not applied and the " + kspacing + " mm between frames is nominal");
  if (!layout.list_kinds.empty())
    notes.push_back("an axis is a list, not space (" + layout.list_kinds + "); read as a 3D volume");
  return h;
}

}  // namespace trusmesh::io::image
