#include "app/studio/model/export_jobs.h"

#include "app/studio/model/fit_settings.h"
#include "core/session/text.h"
#include "core/geometry/voxelize.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "vspring/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trusmesh::studio {

std::string export_refusal(const MeshCheck& check) {
  const vspring::MeshStats& s = check.stats;
  std::string why;
  if (!s.closed_manifold)
    why = "the surface is not a closed manifold (" + std::to_string(s.boundary_edges) + " boundary edges, " +
          std::to_string(s.nonmanifold_edges) + " non-manifold edges)";
  else if (!s.consistently_oriented)
    why = "the surface is not consistently oriented (" + std::to_string(s.misoriented_edges) + " misoriented edges)";
  else if (!s.outward)
    why = "the surface is oriented inward (negative volume)";
  else if (s.euler != 2)
    why = "the surface is not a sphere-like closed surface (Euler characteristic " + std::to_string(s.euler) + ", not 2)";
  if (!why.empty()) why = "not watertight: " + why;
  if (check.self_intersections > 0) {
    if (!why.empty()) why += "; ";
    why += "the surface intersects itself (" + std::to_string(check.self_intersections) + " pairs of triangles)";
  }
  return why;
}

vspring::QuadMesh mesh_in_space(const vspring::QuadMesh& mesh, io::Space space) {
  vspring::QuadMesh out = mesh;
  io::to_space(out.V, space);
  return out;
}

std::string export_header(io::Space space, const std::string& version) {
  std::string text = "trusmesh studio";
  if (!version.empty()) text += " " + version;
  text += std::string(", world ") + io::space_name(space) + " mm";
  return io::header_with_space(text, space);
}

void check_mesh_target(const std::string& path, const MeshExportOptions& options) {
  io::mesh_format_for(path);
  io::check_writable(path);
  if (options.levels < 0 || options.levels > 3) throw io::FileError(path, "refinement levels must be 0 to 3");
}

void check_label_target(const std::string& path) {
  io::check_writable(path);
  if (!ends_with_lower(path, ".nrrd") && !ends_with_lower(path, ".nii") && !ends_with_lower(path, ".nii.gz"))
    throw io::FileError(path, "a label map is written as NRRD (.nrrd) or NIfTI (.nii, .nii.gz)");
}

std::optional<vspring::QuadMesh> reusable_surface(const Session& session, int levels, const FittedSurface& fitted) {
  if (levels != session.fit.levels || !same_fit_contours(fitted.contours, session.contours) ||
      !same_fit_settings(fitted.options, session.fit) || fitted.uncertainty_mm != session.uncertainty_mm)
    return std::nullopt;
  return fitted.mesh;
}

namespace {

/// Fits like `trusmesh fit`: the session's options, `levels` Catmull–Clark
/// levels; progress from the fit's observer (coarse: per level).
vspring::FitResult fit_session(const Session& session, int levels, const JobProgress& progress) {
  vspring::FitOptions options = session.fit;
  options.levels = levels;
  const double parts = levels + 2.0;  // warm-up (-1), base (0), 1..levels
  options.observer = [progress, parts](int level, int iteration, const vspring::QuadMesh&) {
    if (!progress) return true;
    const double within = 1.0 - std::exp(-iteration / 60.0);
    return progress(0.9 * std::clamp((level + 1 + within) / parts, 0.0, 1.0));
  };
  return vspring::fit_contours(to_fit_input(session), options);
}

template <typename Body>
ExportJobResult run_job(const std::string& path, Body body) {
  ExportJobResult r;
  try {
    body(r);
  } catch (const vspring::Cancelled&) {
    r = ExportJobResult{};
    r.cancelled = true;
    r.message = path + ": export cancelled; nothing written";
  } catch (const vspring::InputError& e) {
    r.ok = false;
    r.refused = true;
    r.message = path + ": cannot fit a surface to the contours: " + e.what() + "; nothing written";
  } catch (const std::exception& e) {  // FileError names the file already
    r.ok = false;
    r.message = e.what();
    if (r.message.rfind(path, 0) != 0) r.message = path + ": " + r.message;
  }
  return r;
}

std::string summary(const MeshCheck& c) {
  char fmt_buf[256];
  std::snprintf(fmt_buf, sizeof fmt_buf, "%d vertices, %d triangles, %.2f mL, watertight, no self-intersections",
                c.stats.vertices, c.stats.faces, c.stats.volume_ml());
  return fmt_buf;
}

}  // namespace

ExportJobResult export_mesh_job(const Session& session, const MeshExportOptions& options, const std::string& path,
                                const JobProgress& progress, const std::optional<vspring::QuadMesh>& fitted) {
  return run_job(path, [&](ExportJobResult& r) {
    io::mesh_format_for(path);
    io::check_writable(path);
    vspring::FitResult fit;
    if (fitted)
      fit.mesh = *fitted;
    else
      fit = fit_session(session, options.levels, progress);
    r.check = check_mesh(fit.mesh);
    if (const std::string why = export_refusal(r.check); !why.empty()) {
      r.refused = true;
      r.message = path + ": export refused: " + why + "; nothing written";
      return;
    }
    if (progress && !progress(0.95)) throw vspring::Cancelled();
    io::write_mesh(path, mesh_in_space(fit.mesh, options.space), export_header(options.space, options.version));
    r.ok = true;
    r.message = "Exported " + path + " (" + summary(r.check) + ", " + io::space_name(options.space) +
                (fitted ? "; the live fit's surface)" : "; fitted for the export)");
  });
}

ExportJobResult export_label_job(const Session& session, const VoxelGrid& grid, const std::string& path,
                                 const JobProgress& progress, const std::optional<vspring::QuadMesh>& fitted) {
  return run_job(path, [&](ExportJobResult& r) {
    io::check_writable(path);
    vspring::FitResult fit;
    if (fitted)
      fit.mesh = *fitted;
    else
      fit = fit_session(session, session.fit.levels, progress);
    r.check = check_mesh(fit.mesh);
    if (const std::string why = export_refusal(r.check); !why.empty()) {
      r.refused = true;
      r.message = path + ": export refused: " + why + "; nothing written";
      return;
    }
    if (progress && !progress(0.92)) throw vspring::Cancelled();
    const std::vector<std::uint8_t> labels = voxelize(vspring::triangulate(fit.mesh), grid);
    r.labelled_voxels = static_cast<long>(std::count(labels.begin(), labels.end(), std::uint8_t(1)));
    if (progress && !progress(0.97)) throw vspring::Cancelled();
    io::write_label(path, grid, labels);
    const double voxel_ml = grid.spacing.prod() / 1000.0;
    char fmt_buf[256];
    std::snprintf(fmt_buf, sizeof fmt_buf, "%ld voxels inside, %.2f mL; surface %.2f mL", r.labelled_voxels,
                  r.labelled_voxels * voxel_ml, r.check.stats.volume_ml());
    r.ok = true;
    r.message = "Exported " + path + " (" + fmt_buf + ")";
  });
}

}  // namespace trusmesh::studio
