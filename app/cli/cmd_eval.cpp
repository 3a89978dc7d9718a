// `trusmesh eval TRUTH MESH [--json]`: how far MESH is from TRUTH. Directed
// (truth -> mesh, mesh -> truth) and symmetric distances from dense
// area-weighted samples on both surfaces (mean, RMS, 25/50/75/95th
// percentiles, max; the symmetric max is the Hausdorff distance), the Dice
// coefficient of the enclosed volumes voxelised on a common grid (0.25 mm by
// default), and both volumes (mL) with their difference in % of the truth's.
// TRUTH may also be a label map (its smoothed surface, as for `sample`).
#include "app/cli/commands.h"

#include "app/cli/truth.h"
#include "core/study/evaluate.h"
#include "io/mesh_io.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace trusmesh::cli {
namespace {

void print_stats(const char* label, const DistanceStats& s) {
  std::printf("%-14s mean %.3f mm, rms %.3f, p25 %.3f, p50 %.3f, p75 %.3f, p95 %.3f, max %.3f (%ld samples)\n", label, s.mean,
              s.rms, s.p25, s.p50, s.p75, s.p95, s.max, s.samples);
}

}  // namespace

Command add_eval_command(CLI::App& parent) {
  struct Args {
    std::string truth, mesh;
    bool json = false, no_dice = false;
    double density = 4.0, voxel = 0.25, label_sigma = 1.5;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("eval", "Score a surface against a true one: distances, Hausdorff, Dice, volumes");
  app->add_option("truth", a->truth, "True surface: mesh (.stl/.obj/.ply/.vtp) or label map (.nii.gz, .mha, .nrrd)")->required();
  app->add_option("mesh", a->mesh, "Surface to score: .stl, .obj, .ply or .vtp")->required();
  app->add_flag("--json", a->json, "Print the result as JSON");
  app->add_option("--density", a->density, "Sample points per mm^2 on each surface")->check(CLI::Range(0.01, 1000.0))->capture_default_str();
  app->add_option("--voxel", a->voxel, "Voxel size for Dice, mm")->check(CLI::Range(0.02, 2.0))->capture_default_str();
  app->add_flag("--no-dice", a->no_dice, "Skip Dice (the voxelisation is the slow part)");
  app->add_option("--label-sigma", a->label_sigma, "Smoothing of a label-map truth, mm")->check(CLI::Range(0.0, 20.0))->capture_default_str();
  app->footer("Exit status: 0 scored, 2 bad input.");
  return {app, [a]() {
            const vspring::TriMesh truth = read_truth(a->truth, a->label_sigma, false);
            const vspring::TriMesh mesh = read_truth(a->mesh, a->label_sigma, false);
            EvalOptions o;
            o.per_mm2 = a->density;
            o.voxel_mm = a->voxel;
            o.dice = !a->no_dice;
            const Evaluation e = evaluate_surfaces(truth, mesh, o);
            const bool have_dice = std::isfinite(e.dice);
            if (a->json) {
              nlohmann::ordered_json j;
              j["truth"] = a->truth;
              j["mesh"] = a->mesh;
              const nlohmann::ordered_json scores = evaluation_json(e);
              for (auto it = scores.begin(); it != scores.end(); ++it) j[it.key()] = it.value();
              j["truth_to_mesh"] = stats_json(e.truth_to_mesh);
              j["mesh_to_truth"] = stats_json(e.mesh_to_truth);
              j["truth_closed"] = e.truth_closed;
              j["mesh_closed"] = e.mesh_closed;
              j["density_per_mm2"] = a->density;
              j["voxel_mm"] = a->voxel;
              std::cout << j.dump(2) << std::endl;
            } else {
              std::printf("eval: %s against %s\n", a->mesh.c_str(), a->truth.c_str());
              print_stats("truth -> mesh:", e.truth_to_mesh);
              print_stats("mesh -> truth:", e.mesh_to_truth);
              print_stats("symmetric:", e.symmetric);
              std::printf("Hausdorff: %.3f mm\n", e.symmetric.max);
              if (have_dice)
                std::printf("Dice: %.4f (%.2f mm voxels)\n", e.dice, a->voxel);
              else
                std::printf("Dice: n/a (%s)\n", a->no_dice ? "--no-dice" : "a surface is not closed");
              std::printf("volume: truth %.3f mL, mesh %.3f mL, difference %+.2f %%\n", e.volume_truth_ml, e.volume_mesh_ml,
                          e.volume_diff_pct);
            }
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli
