// app/studio/model/export_jobs.h — the studio's exports without Qt (built
// into trusmesh_studio_model, tested headless by export_jobs_test):
//   - the refusal rules: a surface is exported only if it passes the checks
//     of `trusmesh check` (watertight, no self-intersections);
//   - the space conversion: world LPS mm, or RAS (x and y negated) stated in
//     the file's header/comment the way 3D Slicer reads it;
//   - what may be said about a target before fitting (format, folder,
//     levels), and when the live fit's surface may stand in for a new fit;
//   - the jobs themselves (fit as `trusmesh fit`, check, write atomically:
//     a refused, failed or cancelled export leaves the disk as it was).
// ExportActions (app/studio/export_actions.h) keeps the dialogs, the actions
// and the worker thread's watcher, and calls these.
#pragma once

#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "core/geometry/voxel_grid.h"
#include "io/space.h"
#include "vspring/deform.h"
#include "vspring/mesh.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh::studio {

/// How the mesh is exported.
struct MeshExportOptions {
  int levels = 1;                    ///< Catmull–Clark levels of the exported surface (0..3)
  io::Space space = io::Space::LPS;  ///< coordinates written in LPS (DICOM/ITK) or RAS (Slicer's frame)
  std::string version;               ///< the studio's version, written in the header ("" for none)
};

/// Why a surface with this check may not be exported ("" if it may): the
/// `trusmesh check` criteria, e.g. "the surface is not watertight (12
/// boundary edges, 0 non-manifold edges, Euler characteristic 1)" or "the
/// surface intersects itself (3 pairs of triangles)".
std::string export_refusal(const MeshCheck& check);

/// The mesh with its coordinates in `space` (RAS: x and y negated, a
/// rotation, so the faces stay outward).
vspring::QuadMesh mesh_in_space(const vspring::QuadMesh& mesh, io::Space space);

/// The header/comment of an exported mesh: "trusmesh studio VERSION, world
/// RAS mm, SPACE=RAS" (see io::header_with_space; no VERSION if empty).
std::string export_header(io::Space space, const std::string& version = {});

/// What can be said about a mesh export to `path` before fitting: throws
/// FileError naming the file for an unsupported extension, a folder that
/// does not exist or cannot be written, or levels outside 0..3.
void check_mesh_target(const std::string& path, const MeshExportOptions& options);

/// The same for a label map: .nrrd, .nii or .nii.gz (any case), writable.
void check_label_target(const std::string& path);

/// A fit already made (the live fit's final surface) and what it was made from.
struct FittedSurface {
  std::vector<Contour> contours;          ///< the session contours it was fitted to
  vspring::FitOptions options;            ///< the options used
  std::optional<double> uncertainty_mm;   ///< the session's default uncertainty it was fitted with
  vspring::QuadMesh mesh;                 ///< the refined surface, world LPS mm
};

/// `fitted`'s mesh if it is the fit the export would make: `levels` is the
/// session's level and the contours, fit settings and default uncertainty
/// are the session's; else nullopt (the export fits again).
std::optional<vspring::QuadMesh> reusable_surface(const Session& session, int levels, const FittedSurface& fitted);

/// What one export job did (run off the GUI thread; never throws).
struct ExportJobResult {
  bool ok = false;
  bool cancelled = false;
  bool refused = false;        ///< the surface failed its check: nothing written
  std::string message;         ///< the error or refusal, or a summary of what was written
  MeshCheck check;             ///< of the exported surface (if fitted)
  long labelled_voxels = 0;    ///< label map: voxels inside
};

/// Called with progress in [0, 1]; return false to cancel.
using JobProgress = std::function<bool(double fraction)>;

/// Fits the session's contours with its fit options at `options.levels`
/// (vspring::fit_contours, as `trusmesh fit --levels`), checks the surface
/// and, if it passes, writes it to `path` (format by extension). `fitted`,
/// if given, is that fit already made (the live fit's final surface, when
/// its contours, settings and level are the session's): it is used as is.
ExportJobResult export_mesh_job(const Session& session, const MeshExportOptions& options, const std::string& path,
                                const JobProgress& progress = {},
                                const std::optional<vspring::QuadMesh>& fitted = std::nullopt);

/// Fits as above at the session's levels (or takes `fitted`), checks the
/// surface and writes the enclosed voxels of `grid` (1 inside, 0 outside;
/// uint8) to `path` (.nrrd, .nii, .nii.gz) with the grid's geometry.
ExportJobResult export_label_job(const Session& session, const VoxelGrid& grid, const std::string& path,
                                 const JobProgress& progress = {},
                                 const std::optional<vspring::QuadMesh>& fitted = std::nullopt);

}  // namespace trusmesh::studio
