// `trusmesh phantom -o DIR [--seed S] [--spacing MM] [--mesh-resolution N]
// [--difficulty easy|clinical|hard] [--faded-sectors N] [--calcifications N]`:
// a synthetic 3D TRUS volume of a prostate-like gland with its ground truth
// (core/synthetic/phantom.h). The preset is applied first (apply_difficulty), then the
// options given explicitly, which override it; without one the phantom is
// the default one, byte for byte as before. Writes
//   DIR/volume.mha        the volume (uint8, compressed, non-identity direction)
//   DIR/truth.stl         the true surface (world LPS mm, watertight)
//   DIR/truth-label.nrrd  the true region on the volume's grid (0/1)
//   DIR/session.json      a demo session: partial contours drawn only where
//                         the boundary is visible, image "volume.mha" + SHA-256,
//                         the phantom's metadata (io/phantom_metadata_json.h;
//                         with a preset also its name and what the visibility
//                         query needs, core/synthetic/phantom_visibility.h)
// and prints one summary line. Every file is written atomically.
#include "app/cli/commands.h"

#include "core/synthetic/phantom.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_json.h"
#include "vspring/validate.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>
#include <string>

namespace trusmesh::cli {

namespace fs = std::filesystem;

Command add_phantom_command(CLI::App& parent) {
  struct Args {
    std::string out;
    unsigned seed = 1;
    double spacing = PhantomOptions{}.spacing_mm;
    int mesh_resolution = PhantomOptions{}.mesh_resolution;
    std::string difficulty;  // empty: none
    int faded_sectors = -1, calcifications = -1;  // -1: the preset's (or default)
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "phantom", "Write a synthetic 3D TRUS phantom with its ground truth (volume.mha, truth.stl, truth-label.nrrd, session.json)");
  app->add_option("-o,--output", args->out, "output folder (created if missing)")->required();
  app->add_option("--seed", args->seed, "random seed: gland shape, scene and speckle")->capture_default_str();
  app->add_option("--spacing", args->spacing, "voxel size, mm")->check(CLI::Range(0.1, 2.0))->capture_default_str();
  app->add_option("--mesh-resolution", args->mesh_resolution, "truth mesh: 12 N^2 triangles")
      ->check(CLI::Range(4, 256))
      ->capture_default_str();
  app->add_option("--difficulty", args->difficulty,
                  "preset of how much of the boundary the image hides: easy (nearly none), clinical (about a third: "
                  "shadows, faded sectors, a grazing beam), hard (about half, coarser speckle); default: none (the "
                  "classic phantom)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return parse_difficulty(v) ? "" : "unknown difficulty '" + v + "' (expected easy, clinical or hard)";
          },
          "easy|clinical|hard"));
  app->add_option("--faded-sectors", args->faded_sectors, "sectors where the boundary fades out (overrides the preset)")
      ->check(CLI::Range(0, 8));
  app->add_option("--calcifications", args->calcifications, "calcifications with acoustic shadows (overrides the preset)")
      ->check(CLI::Range(0, 20));
  return {app, [args]() {
            const auto t0 = std::chrono::steady_clock::now();
            const fs::path dir(args->out);
            std::error_code ec;
            if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
              throw io::FileError(args->out, "not a folder (the output must be a folder)");
            fs::create_directories(dir, ec);
            if (ec || !fs::is_directory(dir))
              throw io::FileError(args->out, "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));

            PhantomOptions o;
            if (!args->difficulty.empty()) apply_difficulty(o, *parse_difficulty(args->difficulty));
            if (args->faded_sectors >= 0) o.faded_sectors = args->faded_sectors;
            if (args->calcifications >= 0) o.calcifications = args->calcifications;
            o.seed = args->seed;
            o.spacing_mm = args->spacing;
            o.mesh_resolution = args->mesh_resolution;
            const Phantom ph = make_phantom(o);

            const std::string volume = (dir / "volume.mha").string(), truth = (dir / "truth.stl").string();
            const std::string label = (dir / "truth-label.nrrd").string(), session = (dir / "session.json").string();
            io::write_image(volume, ph.volume, PixelType::UInt8);
            io::write_mesh(truth, ph.truth, "trusmesh phantom seed " + std::to_string(o.seed) + " truth surface, world LPS mm");
            io::write_label(label, ph.scene.grid, ph.label);
            Session s = ph.session;
            s.image->path = "volume.mha";
            s.image->sha256 = io::sha256_file(volume);
            io::set_phantom_metadata(s, ph.metadata);
            io::write_session(session, s);

            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::vector<Eigen::Vector3d> normals;  // distinct planes
            for (const Contour& c : s.contours) {
              bool seen = false;
              for (const Eigen::Vector3d& n : normals) seen = seen || (n - c.plane->normal).norm() < 1e-12;
              if (!seen) normals.push_back(c.plane->normal);
            }
            const auto& g = ph.scene.grid;
            char line[512];
            std::snprintf(line, sizeof line,
                          "phantom: seed %u%s%s, %.1f mL, %dx%dx%d voxels at %.2f mm, %zu contours on %d planes, "
                          "%.1f s (%.1f s to generate) -> %s",
                          o.seed, o.difficulty ? ", " : "", o.difficulty ? difficulty_name(*o.difficulty) : "",
                          vspring::mesh_stats(ph.truth).volume_ml(), g.size[0], g.size[1], g.size[2],
                          o.spacing_mm, s.contours.size(), static_cast<int>(normals.size()), seconds, ph.seconds, args->out.c_str());
            std::cout << line << std::endl;
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli
