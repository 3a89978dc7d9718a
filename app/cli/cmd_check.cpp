// `trusmesh check MESH`: topology, orientation, self-intersections, volume
// and area of a mesh file.
#include "app/cli/commands.h"
#include "io/fit_report.h"

#include "core/geometry/mesh_check.h"
#include "io/mesh_io.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace trusmesh::cli {
namespace {

struct CheckArgs {
  std::string mesh;
  bool json = false;
};

const char* yes_no(bool b) { return b ? "yes" : "no"; }

void print_text(const std::string& path, const MeshCheck& c) {
  const vspring::MeshStats& s = c.stats;
  std::printf("%s: %d vertices, %d triangles, %d edges\n", path.c_str(), s.vertices, s.faces, s.edges);
  std::printf("manifold: %s (%d boundary edges, %d non-manifold edges)\n", yes_no(s.closed_manifold), s.boundary_edges,
              s.nonmanifold_edges);
  std::printf("watertight: %s\n", yes_no(s.watertight()));
  std::printf("Euler characteristic: %d\n", s.euler);
  std::printf("orientation: %s, %s (%d misoriented edges)\n", s.consistently_oriented ? "consistent" : "inconsistent",
              s.outward ? "outward" : "inward", s.misoriented_edges);
  std::printf("self-intersections: %ld\n", c.self_intersections);
  std::printf("volume: %.3f mL\n", s.volume_ml());
  std::printf("area: %.2f mm^2\n", s.area_mm2);
  std::printf("valid: %s\n", yes_no(c.ok()));
}

void print_json(const std::string& path, const MeshCheck& c) {
  nlohmann::ordered_json j;
  j["mesh"] = path;
  j.update(io::mesh_check_json(c));
  std::cout << j.dump(2) << std::endl;
}

int run_check(const CheckArgs& a) {
  const MeshCheck check = check_mesh(io::read_mesh(a.mesh));
  if (a.json)
    print_json(a.mesh, check);
  else
    print_text(a.mesh, check);
  return check.ok() ? kExitOk : kExitFailed;
}

}  // namespace

Command add_check_command(CLI::App& parent) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* sub = parent.add_subcommand("check", "Check a mesh: watertight, oriented, free of self-intersections");
  sub->add_option("mesh", args->mesh, "Mesh file: .stl, .obj, .ply or .vtp")->required();
  sub->add_flag("--json", args->json, "Print the result as JSON");
  sub->footer("Exit status: 0 watertight and free of self-intersections, 1 not, 2 unreadable input.");
  return {sub, [args] { return run_check(*args); }};
}

}  // namespace trusmesh::cli
