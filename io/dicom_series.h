// io/dicom_series.h — DICOM series from a folder, through ITK's GDCM module
// (gdcm::Scanner for the tags, itk::GDCMImageIO for the pixels). A folder may
// hold several series; one is chosen by its Series Instance UID with the
// path syntax "DIR#SERIES_UID" (io::read_image accepts it too). Slices are
// sorted by their position along the slice normal, and the geometry comes
// from Image Position / Image Orientation (Patient) and the spacing (world
// LPS mm, as DICOM and ITK define it). What is not one 3D volume is refused
// with the reason: a single frame, a localiser, slices of different size or
// orientation, two slices at one position, inconsistent spacing (a missing
// slice), a series of multi-frame files (4D).
#pragma once

#include "core/geometry/volume.h"
#include "io/atomic_file.h"
#include "io/image_io.h"

#include <string>
#include <vector>

namespace trusmesh::io {

/// One series of a folder, as listed (no pixel is read).
struct DicomSeriesInfo {
  std::string uid;          ///< Series Instance UID (0020,000E)
  std::string description;  ///< Series Description (0008,103E), "" if absent
  std::string modality;     ///< Modality (0008,0060): "US", "MR", "CT", ...
  std::string number;       ///< Series Number (0020,0011), "" if absent
  int files = 0;            ///< DICOM files of the series
  int columns = 0, rows = 0;  ///< of the first file (i and j sizes)
  int slices = 0;           ///< frames in all: files, or the frames of one multi-frame file
  bool localizer = false;   ///< every image says LOCALIZER in Image Type (0008,0008)
};

/// Splits "DIR#UID" into {DIR, UID} when DIR is a folder; {path, ""} otherwise.
std::pair<std::string, std::string> split_series_path(const std::string& path);

/// Whether `path` names a DICOM folder or "DIR#UID" (a folder, by the above).
bool is_dicom_path(const std::string& path);

/// The series of the DICOM files directly in `dir` (not its subfolders),
/// ordered by series number then UID. Files that are not DICOM are ignored.
/// Throws FileError(dir) if it is not a folder or holds no DICOM image.
std::vector<DicomSeriesInfo> list_dicom_series(const std::string& dir);

/// One line per series: "UID  "description", MODALITY, N files, C x R x S".
std::string describe_series(const DicomSeriesInfo& s);

/// Reads one series of `dir` as a volume: `uid` empty means the only one
/// (several: FileError listing them and how to choose, "DIR#SERIES_UID").
/// Pixel values have Rescale Slope/Intercept applied; RGB becomes
/// luminance with a note. Progress and cancellation as read_image
/// (FileError(path, "cancelled")); every error names the folder.
Volume read_dicom_series(const std::string& dir, const std::string& uid = "", const Progress& progress = {});

}  // namespace trusmesh::io
