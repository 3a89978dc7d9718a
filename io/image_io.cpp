// io/image_io.cpp — 3D scalar images through ITK's ImageIO classes
// (MetaImage, NRRD, NIfTI), with the checks ITK leaves out. The header
// checks (what the file is before it is read: dimension, pixel type,
// components, geometry, whether the data are all there) are their own unit,
// io/image_header_check.{h,cpp}; this file reads the pixels of a checked
// header and writes images.
//
// Reading goes through itk::ImageIOBase directly rather than
// itk::ImageFileReader: the header is inspected first and the pixels are read
// straight into one native buffer (or, for float files, into the Volume
// itself), so a read needs at most native + float memory, and an
// uncompressed MetaImage is read in slabs with progress and cancellation.
#include "io/image_io.h"

#include "io/dicom_series.h"
#include "io/image_header_check.h"

#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageIOBase.h>
#include <itkMetaImageIO.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <type_traits>

namespace trusmesh::io {
namespace {
namespace fs = std::filesystem;
using image::component_name;
using image::describe;
using image::extension_of;
using image::Format;
using image::format_count;
using image::format_of;
using image::kWriteFormats;
using image::make_io;
using image::short_itk_message;
using image::unsupported;

// ---------------------------------------------------------------------------
// Pixel conversion.

/// Converts voxels [begin, end) of `n_comp`-component native samples to
/// float: one component as is, three or four as luminance (alpha ignored).
template <typename T>
void convert_range(const void* raw, float* out, size_t begin, size_t end, int n_comp) {
  const T* src = static_cast<const T*>(raw);
  if (n_comp == 1) {
    for (size_t v = begin; v < end; ++v) out[v] = static_cast<float>(src[v]);
  } else {
    for (size_t v = begin; v < end; ++v) {
      const T* p = src + v * static_cast<size_t>(n_comp);
      out[v] = static_cast<float>(0.299 * static_cast<double>(p[0]) + 0.587 * static_cast<double>(p[1]) +
                                  0.114 * static_cast<double>(p[2]));
    }
  }
}

void convert_range(PixelType t, const void* raw, float* out, size_t begin, size_t end, int n_comp) {
  switch (t) {
    case PixelType::UInt8: return convert_range<std::uint8_t>(raw, out, begin, end, n_comp);
    case PixelType::Int8: return convert_range<std::int8_t>(raw, out, begin, end, n_comp);
    case PixelType::UInt16: return convert_range<std::uint16_t>(raw, out, begin, end, n_comp);
    case PixelType::Int16: return convert_range<std::int16_t>(raw, out, begin, end, n_comp);
    case PixelType::UInt32: return convert_range<std::uint32_t>(raw, out, begin, end, n_comp);
    case PixelType::Int32: return convert_range<std::int32_t>(raw, out, begin, end, n_comp);
    case PixelType::Float32: return convert_range<float>(raw, out, begin, end, n_comp);
    case PixelType::Float64: return convert_range<double>(raw, out, begin, end, n_comp);
  }
}

}  // namespace

/// Contours are refused beyond +-1e5 mm (io/json_util.h): a volume reaching
/// further is almost always in the wrong units (metres vs micrometres) or
/// has a damaged header.
void check_extent(const std::string& path, const VoxelGrid& grid) {
  double far = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d ijk((c & 1) ? grid.size[0] - 1 : 0, (c & 2) ? grid.size[1] - 1 : 0, (c & 4) ? grid.size[2] - 1 : 0);
    far = std::max(far, (grid.origin + grid.direction * grid.spacing.cwiseProduct(ijk)).cwiseAbs().maxCoeff());
  }
  if (!(far <= 1e5)) {
    char mm[64];
    std::snprintf(mm, sizeof mm, "%.6g", far);
    throw FileError(path, std::string("absurd geometry: the volume reaches ") + mm +
                              " mm from the world origin (beyond +-1e5 mm; wrong units or a damaged header?)");
  }
}

namespace {

/// Reports progress; throws FileError(path, "cancelled") if the callback says so.
struct Reporter {
  const std::string& path;
  const Progress& progress;
  void operator()(double f) const {
    if (progress && !progress(std::clamp(f, 0.0, 1.0))) throw FileError(path, "cancelled");
  }
};

}  // namespace

namespace {

// 4.-5. The pixels of a checked header, as float; notes about them are
// added to h.notes.
Volume read_pixels(const std::string& path, image::ImageHeader& h, const Reporter& report) {
  itk::ImageIOBase* io = h.io.GetPointer();
  const unsigned dim = h.dim;
  const std::vector<std::uintmax_t>& n = h.n;
  const std::array<std::uintmax_t, 3>& n3 = h.n3;
  const int n_comp = h.n_comp;
  const itk::IOPixelEnum ptype = h.ptype;
  const itk::IOComponentEnum ctype = h.ctype;
  const std::optional<PixelType> type = h.type;
  const size_t comp_size = h.comp_size;
  const double native_bytes = h.native_bytes;
  const image::DataLayout& layout = h.layout;
  std::vector<std::string>& notes = h.notes;
  const std::uintmax_t voxels = n3[0] * n3[1] * n3[2];

  // 4. The pixels: straight into the Volume for float scalars, else through a
  // native buffer (one slab's when streamed); an uncompressed MetaImage in
  // slabs of whole slices.
  Volume vol;
  vol.grid = h.grid;
  vol.file_type = *type;
  vol.file_components = n_comp;
  try {
    vol.data.resize(static_cast<size_t>(voxels));
  } catch (const std::bad_alloc&) {
    throw FileError(path, "not enough memory for " + describe(n3, n_comp, component_name(ctype)));
  }
  const bool direct = *type == PixelType::Float32 && n_comp == 1;
  const size_t slice_bytes = static_cast<size_t>(n3[0] * n3[1]) * static_cast<size_t>(n_comp) * comp_size;
  const size_t slice_voxels = static_cast<size_t>(n3[0] * n3[1]);
  const int nz = static_cast<int>(n3[2]);
  bool streamed = false;
  try {
    streamed = io->CanStreamRead();
  } catch (const itk::ExceptionObject&) {
    streamed = false;
  }
  const int slabs = streamed ? std::clamp(static_cast<int>(native_bytes / (16.0 * (1 << 20))), std::min(nz, 8), nz) : 1;
  // A streamed non-float file is converted slab by slab through one slab's
  // native buffer, so a read needs the float volume plus ~16 MB (a 200 MB
  // uint16 volume: 400 MB + 16 MB, docs/performance.md); otherwise the whole
  // native buffer (ITK reads compressed files in one go).
  const bool slab_convert = streamed && !direct;
  const size_t max_slab = static_cast<size_t>((nz + slabs - 1) / slabs) + 1;
  std::vector<char> raw;
  if (!direct) {
    try {
      raw.resize(slab_convert ? std::min(static_cast<size_t>(nz), max_slab) * slice_bytes : static_cast<size_t>(native_bytes));
    } catch (const std::bad_alloc&) {
      throw FileError(path, "not enough memory for " + describe(n3, n_comp, component_name(ctype)));
    }
  }
  const double read_end = direct || slab_convert ? 0.99 : 0.8;
  try {
    int k0 = 0;
    for (int s = 0; s < slabs; ++s) {
      const int k1 = static_cast<int>((static_cast<long>(s) + 1) * nz / slabs);
      itk::ImageIORegion region(dim);
      for (unsigned d = 0; d < dim; ++d) {
        region.SetIndex(d, 0);
        region.SetSize(d, d < 3 ? n[d] : 1);
      }
      if (streamed) {
        region.SetIndex(2, k0);
        region.SetSize(2, static_cast<itk::SizeValueType>(k1 - k0));
      }
      io->SetIORegion(region);
      if (direct) {
        io->Read(reinterpret_cast<char*>(vol.data.data()) + static_cast<size_t>(k0) * slice_bytes);
      } else if (slab_convert) {
        io->Read(raw.data());
        convert_range(*type, raw.data(), vol.data.data() + static_cast<size_t>(k0) * slice_voxels, 0,
                      static_cast<size_t>(k1 - k0) * slice_voxels, n_comp);
      } else {
        io->Read(raw.data());
      }
      k0 = k1;
      report(0.05 + (read_end - 0.05) * (s + 1) / slabs);
    }
  } catch (const itk::ExceptionObject& e) {
    std::string m = short_itk_message(e, path);
    if (layout.compressed) m = "truncated or corrupt compressed data (" + m + ")";
    throw FileError(path, "cannot read the pixel data: " + m);
  }

  // 5. Conversion to float (luminance for colour), in chunks for progress.
  if (!direct && !slab_convert) {
    const size_t total = static_cast<size_t>(voxels), chunk = size_t(1) << 22;
    for (size_t b = 0; b < total; b += chunk) {
      convert_range(*type, raw.data(), vol.data.data(), b, std::min(total, b + chunk), n_comp);
      report(read_end + (0.99 - read_end) * static_cast<double>(std::min(total, b + chunk)) / total);
    }
  }
  std::vector<char>().swap(raw);
  if (n_comp >= 3) {
    const bool rgb = ptype == itk::IOPixelEnum::RGB || ptype == itk::IOPixelEnum::RGBA;
    std::string what = rgb ? (n_comp == 3 ? "RGB" : "RGBA") : std::to_string(n_comp) + "-component vectors (read as RGB" + (n_comp == 4 ? "A" : "") + ")";
    notes.push_back(what + " converted to luminance 0.299 R + 0.587 G + 0.114 B" + (n_comp == 4 ? ", alpha ignored" : ""));
  }
  if (*type == PixelType::Float32 || *type == PixelType::Float64) {
    long bad = 0;
    for (float v : vol.data) bad += !std::isfinite(v);
    if (bad) notes.push_back(std::to_string(bad) + " samples are not finite (NaN or infinite)");
  }
  if (*type == PixelType::UInt32 || *type == PixelType::Int32 || *type == PixelType::Float64) {
    float big = 0;
    for (float v : vol.data)
      if (std::isfinite(v)) big = std::max(big, std::abs(v));
    if (*type != PixelType::Float64 && big > 16777216.0f)
      notes.push_back("values beyond 2^24 are rounded to float precision (largest magnitude " + format_count(big) + ")");
  }
  return vol;
}

}  // namespace

Volume read_image(const std::string& path, const Progress& progress) {
  const Reporter report{path, progress};
  if (path.empty()) throw FileError("(empty path)", "no image file name given");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (is_dicom_path(path)) {  // a folder, or "DIR#SERIES_UID": a DICOM series
    const auto [dir, uid] = split_series_path(path);
    return read_dicom_series(dir, uid, progress);
  }
  if (!fs::exists(st)) throw FileError(path, "no such file");
  if (fs::is_directory(st)) throw FileError(path, "is a folder, not an image file");
  const std::string ext = image::extension_of(path);
  const std::optional<Format> format = image::format_of(ext);
  if (!format) {
    // One DICOM file (by name, or by the "DICM" mark at byte 128): a series is read from its folder.
    char mark[4] = {};
    std::ifstream probe(path, std::ios::binary);
    const bool dicm = probe.seekg(128) && probe.read(mark, 4) && std::memcmp(mark, "DICM", 4) == 0;
    if (dicm || ext == ".dcm" || ext == ".ima" || ext == ".dicom") {
      const std::string folder = fs::path(path).parent_path().empty() ? "." : fs::path(path).parent_path().string();
      throw FileError(path, "a single DICOM file; a DICOM series is read from its folder (trusmesh info " + folder +
                                " lists the series there)");
    }
    throw FileError(path, image::unsupported(ext, image::kReadFormats));
  }
  if ((fs::file_size(path, ec) == 0 || ec)) throw FileError(path, "empty file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw FileError(path, "cannot open for reading (permissions?)");
  }
  report(0.0);

  // 1.-3. The header, checked (io/image_header_check.h).
  image::ImageHeader h = image::read_image_header(path, *format);
  report(0.05);
  Volume vol = read_pixels(path, h, report);
  vol.notes = std::move(h.notes);
  report(1.0);
  return vol;
}

// ---------------------------------------------------------------------------
// Writing.

namespace {

void check_grid(const std::string& path, const VoxelGrid& g, size_t samples) {
  for (int d = 0; d < 3; ++d)
    if (g.size[d] <= 0) throw FileError(path, "cannot write an image with a zero or negative size");
  if (samples != static_cast<size_t>(g.count()))
    throw FileError(path, "cannot write: " + std::to_string(samples) + " samples for a " + std::to_string(g.size[0]) +
                              " x " + std::to_string(g.size[1]) + " x " + std::to_string(g.size[2]) + " grid");
  if (!(g.spacing.allFinite() && (g.spacing.array() > 0).all()))
    throw FileError(path, "cannot write: the spacing must be finite and positive");
  if (!g.origin.allFinite() || !g.direction.allFinite() || !(std::abs(g.direction.determinant()) > 1e-12))
    throw FileError(path, "cannot write: the origin or direction is not finite, or the direction is singular");
}

/// The format a path can be written in; refuses detached headers.
Format write_format(const std::string& path) {
  const std::string ext = extension_of(path);
  const std::optional<Format> f = format_of(ext);
  if (!f) throw FileError(path, unsupported(ext, kWriteFormats));
  if (*f == Format::MetaHeader || *f == Format::NrrdHeader)
    throw FileError(path, "cannot write '" + ext + "': a detached header and its data file cannot be replaced together "
                              "atomically; write " + (*f == Format::MetaHeader ? ".mha" : ".nrrd") +
                              " (header and data in one file) instead");
  return *f;
}

template <typename T>
T to_pixel(float v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    if (std::isnan(v)) return T(0);
    const double r = std::round(static_cast<double>(v));
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<T>(std::clamp(r, lo, hi));
  }
}

/// Writes an itk::Image<T, 3> on `grid`, its buffer filled by `fill(T*)`, to
/// `target` (the final name, for messages) through `file` (where ITK writes).
template <typename T, typename Fill>
void write_itk(const std::string& target, const std::string& file, Format format, const VoxelGrid& g, Fill fill,
               const float* import = nullptr) {
  using Image = itk::Image<T, 3>;
  auto image = Image::New();
  typename Image::RegionType region;
  typename Image::SizeType size;
  typename Image::PointType origin;
  typename Image::SpacingType spacing;
  typename Image::DirectionType direction;
  for (int d = 0; d < 3; ++d) {
    size[d] = static_cast<itk::SizeValueType>(g.size[d]);
    origin[d] = g.origin(d);
    spacing[d] = g.spacing(d);
    for (int c = 0; c < 3; ++c) direction[d][c] = g.direction(d, c);
  }
  region.SetSize(size);
  image->SetRegions(region);
  image->SetOrigin(origin);
  image->SetSpacing(spacing);
  image->SetDirection(direction);
  if constexpr (std::is_same_v<T, float>) {
    if (import) {  // float volumes are written from their own buffer (ITK only reads it)
      image->GetPixelContainer()->SetImportPointer(const_cast<float*>(import), static_cast<size_t>(g.count()), false);
    } else {
      image->Allocate();
      fill(image->GetBufferPointer());
    }
  } else {
    image->Allocate();
    fill(image->GetBufferPointer());
  }
  itk::ImageIOBase::Pointer io = make_io(format);
  if (auto* meta = dynamic_cast<itk::MetaImageIO*>(io.GetPointer())) meta->SetDoublePrecision(17);
  auto writer = itk::ImageFileWriter<Image>::New();
  writer->SetImageIO(io);
  writer->SetFileName(file);
  writer->SetInput(image);
  writer->SetUseCompression(format != Format::Nifti);
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    throw FileError(target, std::string("cannot write the image: ") + short_itk_message(e, file));
  }
}

/// write_atomically, with ITK writing to a name that ends in the full
/// extension (the temporary name keeps only the last one, ".gz" for
/// ".nii.gz", which NIfTI would not recognise) and moved to the temporary.
template <typename WriteTo>
void write_image_atomically(const std::string& path, WriteTo write_to) {
  const std::string ext = extension_of(path);
  write_atomically(path, [&](const std::string& tmp) {
    const std::string file = tmp + ".w" + ext;
    std::error_code ec;
    try {
      write_to(file);
      if (!fs::exists(file, ec)) throw FileError(path, "the image writer produced no file");
      fs::rename(file, tmp, ec);
      if (ec) throw FileError(path, "cannot move the temporary file: " + ec.message());
    } catch (...) {
      fs::remove(file, ec);
      throw;
    }
  });
}

}  // namespace

void write_image(const std::string& path, const Volume& volume, PixelType type) {
  const Format format = write_format(path);
  check_grid(path, volume.grid, volume.data.size());
  const float* src = volume.data.data();
  const size_t n = volume.data.size();
  write_image_atomically(path, [&](const std::string& file) {
    auto fill = [&](auto* out) {
      using T = std::remove_pointer_t<decltype(out)>;
      for (size_t i = 0; i < n; ++i) out[i] = to_pixel<T>(src[i]);
    };
    switch (type) {
      case PixelType::UInt8: return write_itk<std::uint8_t>(path, file, format, volume.grid, fill);
      case PixelType::Int8: return write_itk<std::int8_t>(path, file, format, volume.grid, fill);
      case PixelType::UInt16: return write_itk<std::uint16_t>(path, file, format, volume.grid, fill);
      case PixelType::Int16: return write_itk<std::int16_t>(path, file, format, volume.grid, fill);
      case PixelType::UInt32: return write_itk<std::uint32_t>(path, file, format, volume.grid, fill);
      case PixelType::Int32: return write_itk<std::int32_t>(path, file, format, volume.grid, fill);
      case PixelType::Float32: return write_itk<float>(path, file, format, volume.grid, fill, src);
      case PixelType::Float64: return write_itk<double>(path, file, format, volume.grid, fill);
    }
    throw FileError(path, "cannot write: unknown pixel type " + std::to_string(static_cast<int>(type)));
  });
}

void write_label(const std::string& path, const VoxelGrid& grid, const std::vector<std::uint8_t>& labels) {
  const Format format = write_format(path);
  check_grid(path, grid, labels.size());
  write_image_atomically(path, [&](const std::string& file) {
    write_itk<std::uint8_t>(path, file, format, grid,
                            [&](std::uint8_t* out) { std::copy(labels.begin(), labels.end(), out); });
  });
}

}  // namespace trusmesh::io
