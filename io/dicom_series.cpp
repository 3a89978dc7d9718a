// io/dicom_series.cpp — see io/dicom_series.h. The folder is scanned with
// gdcm::Scanner (it reads each file only up to the tags asked for, not the
// pixel data); the slices of the chosen series are checked and sorted here,
// then read one at a time through itk::GDCMImageIO (which applies Rescale
// Slope/Intercept and decompresses) and converted straight into the
// Volume's float samples: memory is the float volume plus one slice.
#include "io/dicom_series.h"

#include "io/image_header_check.h"

#include <gdcmDirectory.h>
#include <gdcmScanner.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>
#include <itkGDCMImageIO.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>
#include <unistd.h>

namespace trusmesh::io {
namespace {
namespace fs = std::filesystem;

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kSeriesDescription(0x0008, 0x103e), kSeriesNumber(0x0020, 0x0011),
    kModality(0x0008, 0x0060), kRows(0x0028, 0x0010), kColumns(0x0028, 0x0011), kFrames(0x0028, 0x0008),
    kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kImageType(0x0008, 0x0008), kInstance(0x0020, 0x0013);

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  auto blank = [](char c) { return c == '\0' || std::isspace(static_cast<unsigned char>(c)); };
  while (a < b && blank(s[a])) ++a;
  while (b > a && blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, '\\');) {
    part = trim(part);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) return {};
    out.push_back(v);
  }
  return out;
}

int integer_or(const std::string& text, int fallback) {
  const std::vector<double> v = numbers(text);
  return v.size() == 1 ? static_cast<int>(v[0]) : fallback;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// The tags of one DICOM image file.
struct Slice {
  std::string file;
  std::string uid, description, modality, number;
  int rows = 0, columns = 0, frames = 1, instance = 0;
  std::optional<Eigen::Vector3d> position;
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> orientation;  ///< row (i) and column (j) directions
  bool localizer = false;
  double along = 0;  ///< position along the slice normal (set when sorting)
};

/// Every DICOM image file directly in `dir`, grouped by series UID.
std::map<std::string, std::vector<Slice>> scan(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw FileError(dir, "no such folder");
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "not a folder (a DICOM series is read from a folder)");
  std::vector<std::string> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && it->file_size(ec) > 132) files.push_back(it->path().string());
  if (ec) throw FileError(dir, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  // GDCM prints its warnings on std::cerr ("No PhotometricInterpretation
  // found, ..."); the command line promises one line of output per error.
  gdcm::Trace::WarningOff();
  gdcm::Trace::DebugOff();
  gdcm::Scanner scanner;
  for (const gdcm::Tag& t : {kSeriesUid, kSeriesDescription, kSeriesNumber, kModality, kRows, kColumns, kFrames,
                             kPosition, kOrientation, kImageType, kInstance})
    scanner.AddTag(t);
  if (!files.empty() && !scanner.Scan(files)) throw FileError(dir, "cannot scan the folder for DICOM files");
  std::map<std::string, std::vector<Slice>> series;
  for (const std::string& f : files) {
    if (!scanner.IsKey(f.c_str())) continue;  // not DICOM
    auto value = [&](const gdcm::Tag& t) {
      const char* v = scanner.GetValue(f.c_str(), t);
      return v ? trim(v) : std::string();
    };
    Slice s;
    s.file = f;
    s.uid = value(kSeriesUid);
    s.rows = integer_or(value(kRows), 0);
    s.columns = integer_or(value(kColumns), 0);
    if (s.uid.empty() || s.rows <= 0 || s.columns <= 0) continue;  // not an image (a DICOMDIR, a report, ...)
    s.description = value(kSeriesDescription);
    s.modality = value(kModality);
    s.number = value(kSeriesNumber);
    s.frames = std::max(1, integer_or(value(kFrames), 1));
    s.instance = integer_or(value(kInstance), 0);
    const std::vector<double> p = numbers(value(kPosition)), o = numbers(value(kOrientation));
    if (p.size() == 3) s.position = Eigen::Vector3d(p[0], p[1], p[2]);
    if (o.size() == 6) s.orientation = std::make_pair(Eigen::Vector3d(o[0], o[1], o[2]), Eigen::Vector3d(o[3], o[4], o[5]));
    s.localizer = upper(value(kImageType)).find("LOCALIZER") != std::string::npos;
    series[s.uid].push_back(std::move(s));
  }
  return series;
}

DicomSeriesInfo info_of(const std::vector<Slice>& slices) {
  DicomSeriesInfo i;
  const Slice& s = slices.front();
  i.uid = s.uid;
  i.description = s.description;
  i.modality = s.modality;
  i.number = s.number;
  i.files = static_cast<int>(slices.size());
  i.columns = s.columns;
  i.rows = s.rows;
  for (const Slice& x : slices) i.slices += x.frames;
  i.localizer = std::all_of(slices.begin(), slices.end(), [](const Slice& x) { return x.localizer; });
  return i;
}

std::vector<DicomSeriesInfo> infos(const std::map<std::string, std::vector<Slice>>& series) {
  std::vector<DicomSeriesInfo> out;
  for (const auto& [uid, slices] : series) out.push_back(info_of(slices));
  std::stable_sort(out.begin(), out.end(), [](const DicomSeriesInfo& a, const DicomSeriesInfo& b) {
    const int na = integer_or(a.number, INT32_MAX), nb = integer_or(b.number, INT32_MAX);
    return na != nb ? na < nb : a.uid < b.uid;
  });
  return out;
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string name_of(const std::string& file) { return fs::path(file).filename().string(); }

// ---------------------------------------------------------------------------
// Pixels.

template <typename T>
void to_float(const char* raw, float* out, size_t voxels, int n_comp) {
  const T* src = reinterpret_cast<const T*>(raw);
  if (n_comp == 1) {
    for (size_t v = 0; v < voxels; ++v) out[v] = static_cast<float>(src[v]);
  } else {
    for (size_t v = 0; v < voxels; ++v) {
      const T* p = src + v * static_cast<size_t>(n_comp);
      out[v] = static_cast<float>(0.299 * static_cast<double>(p[0]) + 0.587 * static_cast<double>(p[1]) +
                                  0.114 * static_cast<double>(p[2]));
    }
  }
}


void convert(PixelType t, const char* raw, float* out, size_t voxels, int n_comp) {
  switch (t) {
    case PixelType::UInt8: return to_float<std::uint8_t>(raw, out, voxels, n_comp);
    case PixelType::Int8: return to_float<std::int8_t>(raw, out, voxels, n_comp);
    case PixelType::UInt16: return to_float<std::uint16_t>(raw, out, voxels, n_comp);
    case PixelType::Int16: return to_float<std::int16_t>(raw, out, voxels, n_comp);
    case PixelType::UInt32: return to_float<std::uint32_t>(raw, out, voxels, n_comp);
    case PixelType::Int32: return to_float<std::int32_t>(raw, out, voxels, n_comp);
    case PixelType::Float32: return to_float<float>(raw, out, voxels, n_comp);
    case PixelType::Float64: return to_float<double>(raw, out, voxels, n_comp);
  }
}

/// One file's header through GDCMImageIO; FileError(dir) naming the file.
itk::GDCMImageIO::Pointer open_file(const std::string& dir, const std::string& file) {
  auto io = itk::GDCMImageIO::New();
  io->SetFileName(file);
  try {
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    std::string d = e.GetDescription();
    d = d.substr(0, d.find('\n'));
    throw FileError(dir, "cannot read the DICOM file " + name_of(file) + ": " + trim(d));
  }
  return io;
}

struct Reporter {
  const std::string& path;
  const Progress& progress;
  void operator()(double f) const {
    if (progress && !progress(std::clamp(f, 0.0, 1.0))) throw FileError(path, "cancelled");
  }
};

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

/// Reads the pixels of `file` (one frame or, for a multi-frame file, all)
/// into out[0, voxels); checks the size, components and type.
void read_pixels(const std::string& dir, const std::string& file, itk::GDCMImageIO* io, size_t voxels, int n_comp,
                 float* out, PixelType* type_out) {
  const itk::IOComponentEnum ctype = io->GetComponentType();
  const std::optional<PixelType> type = image::pixel_type_of(ctype);
  if (!type)
    throw FileError(dir, "unsupported pixel type " + std::string(itk::ImageIOBase::GetComponentTypeAsString(ctype)) +
                             " in " + name_of(file));
  if (static_cast<int>(io->GetNumberOfComponents()) != n_comp)
    throw FileError(dir, name_of(file) + " has " + std::to_string(io->GetNumberOfComponents()) +
                             " components per pixel, the first file " + std::to_string(n_comp));
  const size_t bytes = static_cast<size_t>(io->GetImageSizeInBytes());
  if (bytes != voxels * static_cast<size_t>(n_comp) * io->GetComponentSize())
    throw FileError(dir, name_of(file) + ": its size differs from the first file's");
  std::vector<char> raw(bytes);
  try {
    io->Read(raw.data());
  } catch (const itk::ExceptionObject& e) {
    std::string d = e.GetDescription();
    throw FileError(dir, "cannot read the pixel data of " + name_of(file) + ": " + trim(d.substr(0, d.find('\n'))));
  }
  convert(*type, raw.data(), out, voxels, n_comp);
  if (type_out) *type_out = *type;
}

/// A single multi-frame file (a 3D ultrasound export, an enhanced MR/CT).
Volume read_multiframe(const std::string& path, const std::string& dir, const Slice& s, const Reporter& report) {
  itk::GDCMImageIO::Pointer io = open_file(dir, s.file);
  if (io->GetNumberOfDimensions() < 3 || io->GetDimensions(2) < 2)
    throw FileError(path, "series " + s.uid + " is a single 2D frame (" + std::to_string(s.columns) + " x " +
                              std::to_string(s.rows) + "); a 3D volume needs several slices");
  Volume v;
  for (int d = 0; d < 3; ++d) {
    v.grid.size[d] = static_cast<int>(io->GetDimensions(d));
    v.grid.spacing(d) = io->GetSpacing(d);
    v.grid.origin(d) = io->GetOrigin(d);
    const std::vector<double> axis = io->GetDirection(d);
    for (int r = 0; r < 3; ++r) v.grid.direction(r, d) = r < static_cast<int>(axis.size()) ? axis[r] : 0.0;
  }
  if (!(v.grid.spacing.allFinite() && (v.grid.spacing.array() > 0).all()))
    throw FileError(path, "the multi-frame file " + name_of(s.file) + " has no usable spacing");
  check_extent(path, v.grid);
  const int n_comp = static_cast<int>(io->GetNumberOfComponents());
  if (!(n_comp == 1 || n_comp == 3 || n_comp == 4))
    throw FileError(path, "has " + std::to_string(n_comp) + " components per pixel; only grey and RGB images are supported");
  v.file_components = n_comp;
  v.data.resize(static_cast<size_t>(v.grid.count()));
  report(0.1);
  read_pixels(path, s.file, io.GetPointer(), v.data.size(), n_comp, v.data.data(), &v.file_type);
  v.notes.push_back("one multi-frame DICOM file of " + std::to_string(v.grid.size[2]) +
                    " frames; the spacing between frames (" + fmt(v.grid.spacing(2)) + " mm) is as GDCM reads it");
  return v;
}

}  // namespace

std::pair<std::string, std::string> split_series_path(const std::string& path) {
  const size_t hash = path.rfind('#');
  std::error_code ec;
  if (hash != std::string::npos && hash > 0 && fs::is_directory(path.substr(0, hash), ec) &&
      !fs::exists(path, ec))
    return {path.substr(0, hash), path.substr(hash + 1)};
  return {path, ""};
}

bool is_dicom_path(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(split_series_path(path).first, ec);
}

std::vector<DicomSeriesInfo> list_dicom_series(const std::string& dir) {
  const auto series = scan(dir);
  if (series.empty())
    throw FileError(dir, "is a folder without DICOM images (a folder is read as a DICOM series; give an image file "
                         "otherwise)");
  return infos(series);
}

std::string describe_series(const DicomSeriesInfo& s) {
  std::string out = s.uid + "  ";
  out += s.description.empty() ? "(no description)" : "\"" + s.description + "\"";
  if (!s.number.empty()) out += ", series " + s.number;
  if (!s.modality.empty()) out += ", " + s.modality;
  out += ", " + std::to_string(s.files) + (s.files == 1 ? " file" : " files");
  out += ", " + std::to_string(s.columns) + " x " + std::to_string(s.rows) + " x " + std::to_string(s.slices);
  if (s.localizer) out += ", localiser";
  return out;
}

Volume read_dicom_series(const std::string& dir, const std::string& uid, const Progress& progress) {
  const std::string path = uid.empty() ? dir : dir + "#" + uid;
  const Reporter report{path, progress};
  report(0.0);
  auto all = scan(dir);
  if (all.empty())
    throw FileError(dir, "is a folder without DICOM images (a folder is read as a DICOM series; give an image file "
                         "otherwise)");
  std::vector<Slice>* chosen = nullptr;
  if (uid.empty()) {
    if (all.size() > 1) {
      std::string list;
      for (const DicomSeriesInfo& s : infos(all)) list += (list.empty() ? "" : "; ") + describe_series(s);
      throw FileError(dir, "holds " + std::to_string(all.size()) + " DICOM series; choose one as " + dir +
                               "#SERIES_UID ('trusmesh info " + dir + "' lists them): " + list);
    }
    chosen = &all.begin()->second;
  } else {
    auto it = all.find(uid);
    if (it == all.end()) {
      std::string list;
      for (const DicomSeriesInfo& s : infos(all)) list += (list.empty() ? "" : ", ") + s.uid;
      throw FileError(path, "no DICOM series with UID " + uid + " in the folder (it holds " + list + ")");
    }
    chosen = &it->second;
  }
  std::vector<Slice> slices = *chosen;
  const std::string series = "series " + slices.front().uid;
  std::vector<std::string> notes;

  // 1. What the series is.
  const long localizers = std::count_if(slices.begin(), slices.end(), [](const Slice& s) { return s.localizer; });
  if (localizers == static_cast<long>(slices.size()))
    throw FileError(path, series + " is a localiser (scout: Image Type LOCALIZER), not a 3D volume");
  if (localizers > 0) {
    slices.erase(std::remove_if(slices.begin(), slices.end(), [](const Slice& s) { return s.localizer; }), slices.end());
    notes.push_back(std::to_string(localizers) + " localiser image(s) of the series were left out");
  }
  const long multiframe = std::count_if(slices.begin(), slices.end(), [](const Slice& s) { return s.frames > 1; });
  if (slices.size() == 1) {
    if (slices[0].frames > 1) {
      Volume v = read_multiframe(path, dir, slices[0], report);
      for (const std::string& n : v.notes) notes.push_back(n);
      v.notes = notes;
      report(1.0);
      return v;
    }
    throw FileError(path, series + " is a single 2D frame (" + std::to_string(slices[0].columns) + " x " +
                              std::to_string(slices[0].rows) + ", " + name_of(slices[0].file) +
                              "); a 3D volume needs several slices");
  }
  if (multiframe > 0)
    throw FileError(path, series + " has " + std::to_string(slices.size()) + " files of which " +
                              std::to_string(multiframe) +
                              " hold several frames: a series of volumes (4D); a single 3D volume is needed");
  for (const Slice& s : slices)
    if (s.rows != slices[0].rows || s.columns != slices[0].columns)
      throw FileError(path, series + ": slices of different sizes (" + name_of(slices[0].file) + " is " +
                                std::to_string(slices[0].columns) + " x " + std::to_string(slices[0].rows) + ", " +
                                name_of(s.file) + " " + std::to_string(s.columns) + " x " + std::to_string(s.rows) +
                                "); not one 3D volume");
  for (const Slice& s : slices) {
    if (!s.position) throw FileError(path, name_of(s.file) + " has no Image Position (Patient) (0020,0032): the slices cannot be placed");
    if (!s.orientation)
      throw FileError(path, name_of(s.file) + " has no Image Orientation (Patient) (0020,0037): the slices cannot be placed");
  }
  const Eigen::Vector3d row = slices[0].orientation->first, col = slices[0].orientation->second;
  if (!(std::abs(row.norm() - 1) < 1e-3 && std::abs(col.norm() - 1) < 1e-3 && std::abs(row.dot(col)) < 1e-3))
    throw FileError(path, name_of(slices[0].file) + ": Image Orientation (Patient) is not two orthogonal unit vectors");
  for (const Slice& s : slices)
    if ((s.orientation->first - row).norm() > 1e-4 || (s.orientation->second - col).norm() > 1e-4)
      throw FileError(path, series + ": slices of different orientations (" + name_of(slices[0].file) + " and " +
                                name_of(s.file) + "): a localiser or several stacks in one series, not one 3D volume");

  // 2. Sorted along the normal; the gaps must agree.
  const Eigen::Vector3d normal = row.cross(col).normalized();
  for (Slice& s : slices) s.along = s.position->dot(normal);
  std::stable_sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });
  double lo = 1e300, hi = -1e300;
  size_t widest = 1;
  for (size_t k = 1; k < slices.size(); ++k) {
    const double gap = slices[k].along - slices[k - 1].along;
    if (gap < 1e-4)
      throw FileError(path, series + ": " + name_of(slices[k - 1].file) + " and " + name_of(slices[k].file) +
                                " are at the same position (" + fmt(slices[k].along) +
                                " mm along the normal): several acquisitions in one series, not one 3D volume");
    if (gap > hi) widest = k;
    lo = std::min(lo, gap);
    hi = std::max(hi, gap);
  }
  if (hi - lo > std::max(1e-3, 0.01 * lo))
    throw FileError(path, series + ": inconsistent slice spacing, gaps from " + fmt(lo) + " to " + fmt(hi) +
                              " mm (the widest between " + name_of(slices[widest - 1].file) + " and " +
                              name_of(slices[widest].file) + ": a missing slice?)");
  const Eigen::Vector3d step = (*slices.back().position - *slices.front().position) / double(slices.size() - 1);
  const Eigen::Vector3d k_axis = step.normalized();
  const double tilt = std::acos(std::clamp(k_axis.dot(normal), -1.0, 1.0)) * 180.0 / M_PI;
  if (tilt > 0.01)
    notes.push_back("the slices are sheared (gantry tilt " + fmt(tilt) +
                    " degrees): the k axis follows the slice positions, the direction is not orthonormal");

  // 3. The first file's header: in-plane spacing (GDCM reads Pixel Spacing,
  // or the ultrasound regions' calibration), components, memory.
  itk::GDCMImageIO::Pointer first = open_file(path, slices[0].file);
  Volume vol;
  vol.grid.size = {slices[0].columns, slices[0].rows, static_cast<int>(slices.size())};
  vol.grid.spacing = Eigen::Vector3d(first->GetSpacing(0), first->GetSpacing(1), step.norm());
  vol.grid.origin = *slices.front().position;
  vol.grid.direction.col(0) = row;
  vol.grid.direction.col(1) = col;
  vol.grid.direction.col(2) = k_axis;
  if (!(vol.grid.spacing.allFinite() && (vol.grid.spacing.array() > 0).all()))
    throw FileError(path, series + ": the pixel spacing is not positive");
  check_extent(path, vol.grid);
  if (static_cast<int>(first->GetDimensions(0)) != slices[0].columns || static_cast<int>(first->GetDimensions(1)) != slices[0].rows)
    throw FileError(path, name_of(slices[0].file) + ": GDCM reads a size other than Rows and Columns say");
  const int n_comp = static_cast<int>(first->GetNumberOfComponents());
  if (!(n_comp == 1 || n_comp == 3 || n_comp == 4))
    throw FileError(path, series + " has " + std::to_string(n_comp) +
                              " components per pixel; only grey and RGB images are supported");
  const double needed = static_cast<double>(vol.grid.count()) * sizeof(float);
  const double ram = physical_memory_bytes();
  if (ram > 0 && needed > 0.9 * ram)
    throw FileError(path, "too large: " + std::to_string(vol.grid.count()) + " voxels need " + fmt(needed / 1e9) +
                              " GB of memory (this machine has " + fmt(ram / 1e9) + " GB)");
  try {
    vol.data.resize(static_cast<size_t>(vol.grid.count()));
  } catch (const std::bad_alloc&) {
    throw FileError(path, "not enough memory for " + std::to_string(vol.grid.count()) + " voxels");
  }
  vol.file_components = n_comp;
  report(0.02);

  // 4. The pixels, slice by slice.
  const size_t per_slice = static_cast<size_t>(slices[0].columns) * static_cast<size_t>(slices[0].rows);
  for (size_t k = 0; k < slices.size(); ++k) {
    itk::GDCMImageIO::Pointer io = k == 0 ? first : open_file(path, slices[k].file);
    if (io->GetDimensions(0) != first->GetDimensions(0) || io->GetDimensions(1) != first->GetDimensions(1))
      throw FileError(path, name_of(slices[k].file) + ": its size differs from the first file's");
    PixelType t = PixelType::Float32;
    read_pixels(path, slices[k].file, io.GetPointer(), per_slice, n_comp, vol.data.data() + k * per_slice, &t);
    if (k == 0) vol.file_type = t;
    else if (t != vol.file_type && (t == PixelType::Float32 || t == PixelType::Float64)) vol.file_type = t;
    report(0.02 + 0.97 * static_cast<double>(k + 1) / static_cast<double>(slices.size()));
  }
  if (n_comp >= 3)
    notes.push_back(std::string(n_comp == 3 ? "RGB" : "RGBA") + " converted to luminance 0.299 R + 0.587 G + 0.114 B" +
                    (n_comp == 4 ? ", alpha ignored" : ""));
  notes.insert(notes.begin(), "DICOM " + series + " (" + std::to_string(slices.size()) + " slices sorted along the normal)");
  vol.notes = std::move(notes);
  report(1.0);
  return vol;
}

}  // namespace trusmesh::io
