// io/image_header_check.h — what an image file is before its pixels are
// read (internal to io/; callers use io/image_io.h): its format by
// extension, where the header says the data are (read independently of
// ITK, so that a short file gets a message with numbers), and ITK's reading
// of the header checked for everything read_image refuses: dimension,
// components, pixel type, geometry, memory, and whether the data are all
// there. io/image_io.cpp reads the pixels of what passes.
#pragma once

#include "core/geometry/volume.h"
#include "io/atomic_file.h"

#include <itkImageIOBase.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh::io::image {

constexpr const char* kReadFormats = ".mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz";
constexpr const char* kWriteFormats = ".mha, .nrrd, .nii, .nii.gz";

enum class Format { MetaImage, MetaHeader, Nrrd, NrrdHeader, Nifti, NiftiGz };

/// The extension that names the format, lower case: ".nii.gz" counts as one.
std::string extension_of(const std::string& path);
std::optional<Format> format_of(const std::string& ext);
const char* format_name(Format f);
/// A new ITK ImageIO for the format.
itk::ImageIOBase::Pointer make_io(Format f);
/// "unsupported image format '.xyz' (use FORMATS)" (or: no extension).
std::string unsupported(const std::string& ext, const char* formats);
/// ITK's description in one line, without the path, at most 200 characters.
std::string short_itk_message(const itk::ExceptionObject& e, const std::string& path);
/// The PixelType of an ITK component type (32-bit longs map to the 32-bit
/// types); nullopt for 64-bit integers and unknown types.
std::optional<PixelType> pixel_type_of(itk::IOComponentEnum c);
/// "uint8", "float32", ... for an ITK component type.
const char* component_name(itk::IOComponentEnum c);
/// "%.0f" of v.
std::string format_count(double v);
/// "NX x NY x NZ [RGB|RGBA] TYPE".
std::string describe(const std::array<std::uintmax_t, 3>& n, int n_comp, const char* type);

/// What the header says about where the data are.
struct DataLayout {
  bool known = false;          ///< the size check applies
  std::filesystem::path data_file;  ///< where the data are (the file itself when attached)
  std::uintmax_t offset = 0;   ///< first data byte in data_file
  bool compressed = false;
  std::uintmax_t compressed_size = 0;  ///< MetaImage CompressedDataSize (0 unknown)
  int frames = 0;              ///< MetaImage: Seq_FrameNNNN groups (a PLUS sequence of 2D frames)
  std::string list_kinds;      ///< NRRD: the kinds line, when an axis is a "list" (not space)
  bool gzip_stream = false;    ///< a .nii.gz: the whole file is one gzip stream, data at `offset` in it
};

/// A header that passed every check: what reading the pixels needs.
struct ImageHeader {
  itk::ImageIOBase::Pointer io;  ///< ITK's ImageIO with the header read (file name set)
  DataLayout layout;
  unsigned dim = 3;                       ///< as in the file (>3 only with singleton extra axes)
  std::vector<std::uintmax_t> n;          ///< sizes of all `dim` axes
  std::array<std::uintmax_t, 3> n3{};     ///< the three spatial sizes
  int n_comp = 1;                         ///< 1, 3 or 4
  itk::IOPixelEnum ptype{};
  itk::IOComponentEnum ctype{};
  PixelType type = PixelType::Float32;
  size_t comp_size = 4;                   ///< bytes per component
  double native_bytes = 0;                ///< the pixel data's size as stored (uncompressed)
  VoxelGrid grid;                         ///< checked: finite, positive spacing, non-singular, within +-1e5 mm
  std::vector<std::string> notes;         ///< what the reader should tell the user
};

/// Reads and checks the header of the image file `path` (an existing,
/// non-empty, readable file in `format`). Throws FileError naming the file
/// for anything read_image refuses before reading pixels (io/image_io.h).
ImageHeader read_image_header(const std::string& path, Format format);

}  // namespace trusmesh::io::image
