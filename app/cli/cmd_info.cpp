// `trusmesh info IMAGE [--json]`: what an image is, as trusmesh reads it
// (io/image_io.h): format, dimensions, spacing, origin, the direction matrix
// (3 x 3, row-major; its columns are the index axes i, j, k in world LPS, as
// in ITK), the pixel type and components stored in the file, the intensity
// range of the samples and the reader's notes (conversions, PLUS sequences,
// a non-orthonormal direction, ...). Bad input exits 2 with one line naming
// the file (main.cpp).
//
// The report is gathered into an ImageInfo first and printed from there, so
// that another kind of input (a DICOM series folder) only needs its own
// gather function: see describe() below.
#include "app/cli/commands.h"

#include "core/session/text.h"
#include "core/geometry/volume.h"
#include "io/atomic_file.h"
#include "io/dicom_series.h"
#include "io/image_io.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace trusmesh::cli {
namespace {

namespace fs = std::filesystem;

/// Everything `info` prints about one input.
struct ImageInfo {
  std::string path;
  std::string kind = "file";   ///< "file" (one image file) or "folder" (a DICOM series)
  std::string format;          ///< "MetaImage", "NRRD", "NIfTI"
  VoxelGrid grid;              ///< size, spacing, origin, direction (world LPS mm)
  std::string pixel_type;      ///< what the file stores: "uint8", "int16", "float32", ...
  int components = 1;          ///< per voxel, in the file
  double min = std::numeric_limits<double>::quiet_NaN();  ///< finite samples only
  double max = std::numeric_limits<double>::quiet_NaN();
  long non_finite = 0;         ///< NaN or infinite samples
  std::vector<std::string> notes;  ///< the reader's notes
  std::vector<io::DicomSeriesInfo> series;  ///< kind "folder": the DICOM series of the folder
  bool listing_only = false;  ///< several series and none chosen: only the list is printed
};

std::string format_name(const std::string& path) {
  const std::string name = to_lower(fs::path(path).filename().string());
  auto ends = [&](const char* e) {
    const std::string t(e);
    return name.size() >= t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0;
  };
  if (ends(".mha") || ends(".mhd")) return "MetaImage";
  if (ends(".nrrd") || ends(".nhdr")) return "NRRD";
  if (ends(".nii") || ends(".nii.gz")) return "NIfTI";
  return "image";
}

/// One image file through io::read_image (which names the file in every error).
ImageInfo describe_file(const std::string& path) {
  const Volume v = io::read_image(path);
  ImageInfo info;
  info.path = path;
  info.format = format_name(path);
  info.grid = v.grid;
  info.pixel_type = pixel_type_name(v.file_type);
  info.components = v.file_components;
  info.notes = v.notes;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float s : v.data) {
    if (!std::isfinite(s)) {
      ++info.non_finite;
      continue;
    }
    lo = std::min(lo, static_cast<double>(s));
    hi = std::max(hi, static_cast<double>(s));
  }
  if (lo <= hi) {
    info.min = lo;
    info.max = hi;
  }
  return info;
}

/// A DICOM folder, or "DIR#SERIES_UID": the series of the folder and, if
/// there is one or one was chosen, the volume as io::read_image reads it.
/// Several series and none chosen: the list only (exit 0; read_image would
/// refuse the folder and say how to choose).
ImageInfo describe_folder(const std::string& path) {
  const auto [dir, uid] = io::split_series_path(path);
  ImageInfo info;
  info.series = io::list_dicom_series(dir);
  if (uid.empty() && info.series.size() > 1) {
    info.path = path;
    info.listing_only = true;
  } else {
    const std::vector<io::DicomSeriesInfo> series = info.series;
    info = describe_file(path);
    info.series = series;
  }
  info.kind = "folder";
  info.format = "DICOM";
  return info;
}

/// The one place that decides what kind of input a path is: a folder (or
/// "DIR#SERIES_UID") is a DICOM series, anything else an image file.
ImageInfo describe(const std::string& path) {
  return io::is_dicom_path(path) ? describe_folder(path) : describe_file(path);
}

nlohmann::ordered_json series_json(const std::vector<io::DicomSeriesInfo>& list) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const io::DicomSeriesInfo& s : list) {
    nlohmann::ordered_json j;
    j["uid"] = s.uid;
    j["description"] = s.description;
    j["number"] = s.number;
    j["modality"] = s.modality;
    j["files"] = s.files;
    j["dims"] = {s.columns, s.rows, s.slices};
    j["localizer"] = s.localizer;
    a.push_back(j);
  }
  return a;
}

/// World corners of the box spanned by the voxel centres: min and max per axis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> world_bounds(const VoxelGrid& g) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p = g.world((c & 1) ? g.size[0] - 1 : 0, (c & 2) ? g.size[1] - 1 : 0, (c & 4) ? g.size[2] - 1 : 0);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

nlohmann::ordered_json vec_json(const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v(0), v(1), v(2)}); }

nlohmann::ordered_json to_json(const ImageInfo& info) {
  nlohmann::ordered_json j;
  if (info.listing_only) {
    j["path"] = info.path;
    j["kind"] = info.kind;
    j["format"] = info.format;
    j["series"] = series_json(info.series);
    j["choose"] = info.path + "#SERIES_UID";
    return j;
  }
  j["path"] = info.path;
  j["kind"] = info.kind;
  j["format"] = info.format;
  j["dims"] = {info.grid.size[0], info.grid.size[1], info.grid.size[2]};
  j["spacing"] = vec_json(info.grid.spacing);
  j["origin"] = vec_json(info.grid.origin);
  nlohmann::ordered_json dir = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) dir.push_back(info.grid.direction(r, c));
  j["direction"] = dir;
  j["direction_layout"] = "row-major 3x3; column c is index axis c (i, j, k) in world LPS";
  j["pixel_type"] = info.pixel_type;
  j["components"] = info.components;
  const bool have_range = std::isfinite(info.min);
  j["intensity_range"] = have_range ? nlohmann::ordered_json::array({info.min, info.max}) : nlohmann::ordered_json(nullptr);
  j["non_finite_samples"] = info.non_finite;
  j["voxels"] = info.grid.count();
  const auto [lo, hi] = world_bounds(info.grid);
  j["bounds_mm"] = {vec_json(lo), vec_json(hi)};
  j["notes"] = info.notes;
  j["units"] = "mm";
  j["space"] = "LPS";
  if (info.kind == "folder") j["series"] = series_json(info.series);
  return j;
}

void print_series(const ImageInfo& info) {
  for (const io::DicomSeriesInfo& s : info.series) std::printf("series:     %s\n", io::describe_series(s).c_str());
}

void print_text(const ImageInfo& info) {
  if (info.listing_only) {
    std::printf("info: %s\n", info.path.c_str());
    std::printf("format:     DICOM folder, %zu series (read one as %s#SERIES_UID)\n", info.series.size(), info.path.c_str());
    print_series(info);
    return;
  }
  const VoxelGrid& g = info.grid;
  std::printf("info: %s\n", info.path.c_str());
  std::printf("format:     %s\n", info.format.c_str());
  std::printf("dimensions: %d x %d x %d voxels (%ld)\n", g.size[0], g.size[1], g.size[2], g.count());
  std::printf("spacing:    %.9g %.9g %.9g mm\n", g.spacing(0), g.spacing(1), g.spacing(2));
  std::printf("origin:     %.9g %.9g %.9g mm (world LPS)\n", g.origin(0), g.origin(1), g.origin(2));
  std::printf("direction:  (row-major; columns are the index axes i, j, k in world LPS)\n");
  for (int r = 0; r < 3; ++r)
    std::printf("            %12.9f %12.9f %12.9f\n", g.direction(r, 0), g.direction(r, 1), g.direction(r, 2));
  std::printf("pixel type: %s, %d component%s\n", info.pixel_type.c_str(), info.components, info.components == 1 ? "" : "s");
  if (std::isfinite(info.min))
    std::printf("intensity:  %.9g .. %.9g%s\n", info.min, info.max, info.components >= 3 ? " (luminance)" : "");
  else
    std::printf("intensity:  no finite samples\n");
  if (info.non_finite > 0) std::printf("            %ld samples not finite\n", info.non_finite);
  const auto [lo, hi] = world_bounds(g);
  std::printf("bounds:     x %.3f .. %.3f, y %.3f .. %.3f, z %.3f .. %.3f mm (voxel centres)\n", lo(0), hi(0), lo(1), hi(1),
              lo(2), hi(2));
  for (const std::string& n : info.notes) std::printf("note:       %s\n", n.c_str());
  print_series(info);
}

}  // namespace

Command add_info_command(CLI::App& parent) {
  struct Args {
    std::string path;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("info", "Describe an image: dimensions, spacing, origin, direction, pixel type, range");
  app->add_option("image", a->path, "Image: .mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz, or a DICOM folder (DIR#SERIES_UID picks a series)")->required();
  app->add_flag("--json", a->json, "Print the result as JSON");
  app->footer(
      "direction is 3 x 3, row-major; its columns are the index axes (i, j, k) in world LPS, as in ITK:\n"
      "world = origin + direction * diag(spacing) * (i, j, k).\n"
      "Exit status: 0 described, 2 bad input (missing, unreadable or unsupported image).");
  return {app, [a]() {
            const ImageInfo info = describe(a->path);
            if (a->json)
              std::cout << to_json(info).dump(2) << std::endl;
            else
              print_text(info);
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli
