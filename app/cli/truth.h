// app/cli/truth.h — a "truth" surface for sample / eval / study: a mesh file
// (.stl .obj .ply .vtp) or a label map (.nii .nii.gz .mha .mhd .nrrd .nhdr,
// label > 0, smoothed surface via io::label_surface), and the scores
// against it as the commands report them (eval --json, assist --report).
#pragma once

#include "core/study/evaluate.h"
#include "vspring/mesh.h"

#include <nlohmann/json.hpp>

#include <string>

namespace trusmesh::cli {

/// True for the label-map extensions above (any case).
bool is_label_path(const std::string& path);

/// Reads the surface; for a label map, io::label_surface(path, sigma_mm,
/// 1 mm). Throws io::FileError naming the file, also (if require_closed)
/// for a surface that is not closed: its cuts and volume would be meaningless.
vspring::TriMesh read_truth(const std::string& path, double label_sigma_mm = 1.5, bool require_closed = true);

/// "prostate_00" for ".../prostate_00.nii.gz" or ".../prostate_00.stl".
std::string truth_name(const std::string& path);

/// One distance summary as JSON: mean_mm, rms_mm, p25..p95_mm,
/// hausdorff_mm (the maximum), samples.
nlohmann::ordered_json stats_json(const DistanceStats& s);

/// The scores of a surface against its truth, as `eval --json` and
/// `assist --report` write them: the symmetric summary (stats_json's keys),
/// dice (null where not computed), volume_truth_ml, volume_mesh_ml,
/// volume_diff_pct.
nlohmann::ordered_json evaluation_json(const Evaluation& e);

}  // namespace trusmesh::cli
