// `trusmesh convert IN OUT [--ras]`: converts contours between trusmesh
// sessions (.json) and 3D Slicer markups curves (.mrk.json), and meshes
// between .stl/.obj/.ply/.vtp. The kind of each file comes from its name
// (a .json whose content is markups counts as markups). Coordinates:
// sessions are world LPS mm; markups and meshes are written in LPS, or in
// RAS with --ras, and say so the way Slicer reads it ("coordinateSystem";
// "SPACE=..." in mesh headers). A mesh input that states SPACE=RAS is
// converted to LPS first. A session written elsewhere keeps pointing at its
// image (the relative path is rewritten for the new folder). Markups hold
// only contours (with their ids, planes and uncertainties): the image
// reference, display, default uncertainty and fit options of a session are
// dropped, with a warning. Prints one summary line.
#include "app/cli/commands.h"

#include "core/session/text.h"
#include "io/atomic_file.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_image.h"
#include "io/session_json.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <memory>

namespace trusmesh::cli {
namespace {

enum class Kind { Session, Markups, Mesh };

struct ConvertArgs {
  std::string in, out;
  bool ras = false;
};

/// The kind a file name says; FileError for an unknown extension.
Kind kind_of(const std::string& path) {
  if (io::is_markups_path(path)) return Kind::Markups;
  const std::string ext = lower_extension(path);
  if (ext == ".json") return Kind::Session;
  if (ext == ".stl" || ext == ".obj" || ext == ".ply" || ext == ".vtp") return Kind::Mesh;
  throw io::FileError(path, "unsupported file type '" + std::filesystem::path(path).extension().string() +
                                "' (use .json for a session, .mrk.json for 3D Slicer markups, or .stl, .obj, .ply, .vtp)");
}

long count_points(const Session& s) {
  long n = 0;
  for (const Contour& c : s.contours) n += static_cast<long>(c.points.size());
  return n;
}

int convert_contours(const ConvertArgs& a, Kind out_kind) {
  const io::Space space = a.ras ? io::Space::RAS : io::Space::LPS;
  Session s = io::read_contours(a.in);
  if (out_kind == Kind::Session) {
    if (a.ras) throw io::FileError(a.out, "--ras: a session is always world LPS (use it for markups or mesh output)");
    io::rebase_image(s, a.in, a.out);  // the image stays found from the new folder
    io::write_session(a.out, s);
    std::cout << "convert: " << s.contours.size() << " contours (" << count_points(s) << " points) -> " << a.out
              << " (session, LPS)" << std::endl;
    return kExitOk;
  }
  io::write_markups(a.out, s, space);
  if (s.image || s.display || s.has_fit || s.uncertainty_mm || !s.extra.empty())
    std::cerr << "warning: " << a.out
              << ": markups keep only the contours (the session's image reference, display, default uncertainty and fit "
                 "options are not stored)"
              << std::endl;
  std::cout << "convert: " << s.contours.size() << " contours (" << count_points(s) << " points) -> " << a.out
            << " (3D Slicer markups, " << io::space_name(space) << ")" << std::endl;
  return kExitOk;
}

int convert_mesh(const ConvertArgs& a) {
  const io::Space out_space = a.ras ? io::Space::RAS : io::Space::LPS;
  vspring::TriMesh mesh = io::read_mesh(a.in);
  const io::Space in_space = io::read_mesh_space(a.in).value_or(io::Space::LPS);  // Slicer's default
  if (in_space != out_space) flip_lps_ras(mesh.V);  // LPS <-> RAS: the same flip both ways (core/geometry/world_frame.h)
  const std::string header = "trusmesh " + version() + " convert from " + std::filesystem::path(a.in).filename().string();
  io::write_mesh(a.out, mesh, io::header_with_space(header, out_space));
  std::cout << "convert: " << mesh.F.rows() << " triangles, " << mesh.V.rows() << " vertices (" << io::space_name(in_space)
            << ") -> " << a.out << " (" << io::space_name(out_space) << ")" << std::endl;
  return kExitOk;
}

int run_convert(const ConvertArgs& a) {
  const Kind in_kind = kind_of(a.in);
  const Kind out_kind = kind_of(a.out);
  io::check_writable(a.out);
  if ((in_kind == Kind::Mesh) != (out_kind == Kind::Mesh)) {
    if (in_kind == Kind::Mesh)
      throw io::FileError(a.out, "a mesh cannot be converted to contours (write .stl, .obj, .ply or .vtp)");
    throw io::FileError(a.out, "contours cannot be converted to a mesh here (use 'trusmesh fit' to make a surface)");
  }
  return in_kind == Kind::Mesh ? convert_mesh(a) : convert_contours(a, out_kind);
}

}  // namespace

Command add_convert_command(CLI::App& parent) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = parent.add_subcommand(
      "convert", "Convert contours (session .json <-> 3D Slicer markups .mrk.json) or meshes (.stl .obj .ply .vtp)");
  sub->add_option("input", args->in, "Session (.json), markups (.mrk.json) or mesh (.stl, .obj, .ply, .vtp)")->required();
  sub->add_option("output", args->out, "Output of the same family: .json or .mrk.json for contours; a mesh format for meshes")
      ->required();
  sub->add_flag("--ras", args->ras, "Write markups or mesh coordinates in RAS (3D Slicer's internal frame) instead of LPS");
  sub->footer("Exit status: 0 done, 2 bad input or unwritable output (an existing output is left as it was).");
  return {sub, [args] { return run_convert(*args); }};
}

}  // namespace trusmesh::cli
