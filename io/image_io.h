// io/image_io.h — 3D scalar images through ITK: MetaImage (.mha/.mhd), NRRD
// (.nrrd/.nhdr), NIfTI (.nii/.nii.gz). Geometry is kept whole: origin,
// spacing and the direction matrix (world = LPS mm, as ITK defines it).
#pragma once

#include "core/geometry/volume.h"
#include "io/atomic_file.h"

#include <functional>
#include <string>

namespace trusmesh::io {

/// Called with progress in [0, 1]; return false to cancel (read_image then
/// throws FileError(path, "cancelled")).
using Progress = std::function<bool(double fraction)>;

/// Reads a 3D scalar image (8/16/32-bit integer, float, double; RGB/RGBA
/// converted to luminance with a note). Throws FileError naming the file for
/// a missing/empty/truncated/unreadable file, an unsupported extension, a 2D
/// or 4D image, zero or negative sizes, or non-finite geometry. A folder, or
/// "DIR#SERIES_UID", is read as a DICOM series (io/dicom_series.h).
Volume read_image(const std::string& path, const Progress& progress = {});

/// Throws FileError(path, "absurd geometry: ...") if a voxel centre of
/// `grid` lies beyond +-1e5 mm in world coordinates (the limit for contours).
void check_extent(const std::string& path, const VoxelGrid& grid);

/// Writes a volume atomically in the format its extension names, direction
/// included, as `type` (samples are rounded and clamped for integer types).
void write_image(const std::string& path, const Volume& volume, PixelType type = PixelType::Float32);

/// Writes a binary label map (0/1, uint8) on `grid` atomically.
void write_label(const std::string& path, const VoxelGrid& grid, const std::vector<std::uint8_t>& labels);

}  // namespace trusmesh::io
