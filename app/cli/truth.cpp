// app/cli/truth.cpp — reading a truth surface from a mesh or a label map.
#include "app/cli/truth.h"
#include "core/session/text.h"

#include "io/atomic_file.h"
#include "io/label_surface.h"
#include "io/mesh_io.h"
#include "vspring/validate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace trusmesh::cli {

bool is_label_path(const std::string& path) {
  const std::string p = to_lower(path);
  for (const char* e : {".nii", ".nii.gz", ".mha", ".mhd", ".nrrd", ".nhdr"})
    if (ends_with(p, e)) return true;
  return false;
}

vspring::TriMesh read_truth(const std::string& path, double label_sigma_mm, bool require_closed) {
  vspring::TriMesh m = is_label_path(path) ? io::label_surface(path, label_sigma_mm, 1.0) : io::read_mesh(path);
  const vspring::MeshStats s = vspring::mesh_stats(m);
  if (require_closed && !s.closed_manifold)
    throw io::FileError(path, "not a closed surface (" + std::to_string(s.boundary_edges) + " boundary edges, " +
                                  std::to_string(s.nonmanifold_edges) + " non-manifold edges)");
  if (!(s.area_mm2 > 0)) throw io::FileError(path, "the surface has no area");
  return m;
}

nlohmann::ordered_json stats_json(const DistanceStats& s) {
  nlohmann::ordered_json j;
  j["mean_mm"] = s.mean;
  j["rms_mm"] = s.rms;
  j["p25_mm"] = s.p25;
  j["p50_mm"] = s.p50;
  j["p75_mm"] = s.p75;
  j["p95_mm"] = s.p95;
  j["hausdorff_mm"] = s.max;
  j["samples"] = s.samples;
  return j;
}

nlohmann::ordered_json evaluation_json(const Evaluation& e) {
  nlohmann::ordered_json j = stats_json(e.symmetric);
  j["dice"] = std::isfinite(e.dice) ? nlohmann::ordered_json(e.dice) : nlohmann::ordered_json(nullptr);
  j["volume_truth_ml"] = e.volume_truth_ml;
  j["volume_mesh_ml"] = e.volume_mesh_ml;
  j["volume_diff_pct"] = e.volume_diff_pct;
  return j;
}

std::string truth_name(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  const std::string l = to_lower(name);
  for (const char* e : {".nii.gz", ".nii", ".mha", ".mhd", ".nrrd", ".nhdr", ".stl", ".obj", ".ply", ".vtp"})
    if (ends_with(l, e)) return name.substr(0, name.size() - std::string(e).size());
  return name;
}

}  // namespace trusmesh::cli
