// `trusmesh demo -o SESSION.json [--truth TRUTH.stl] [--seed S]`: writes the
// built-in demo session (15 partial contours on 9 planes of the synthetic
// prostate-like shape, core/synthetic/shapes.h demo_session) and optionally the shape's
// true surface, so that fits can be scored against it.
#include "app/cli/commands.h"

#include "core/synthetic/shapes.h"
#include "io/mesh_io.h"
#include "io/session_json.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace trusmesh::cli {

Command add_demo_command(CLI::App& parent) {
  struct Args {
    std::string out, truth;
    unsigned seed = 7;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("demo", "Write the built-in demo session (synthetic prostate, 15 partial contours)");
  app->add_option("-o,--output", args->out, "session file to write (.json)")->required();
  app->add_option("--truth", args->truth, "also write the true surface (.stl/.obj/.ply/.vtp)");
  app->add_option("--seed", args->seed, "random seed of the contour placement")->capture_default_str();
  return {app, [args]() {
            const Session s = demo_session(args->seed);
            if (!args->truth.empty()) {
              io::mesh_format_for(args->truth);  // refuse a bad extension before writing anything
              io::write_mesh(args->truth, demo_truth_mesh(40), "trusmesh demo truth surface, world LPS mm");
            }
            io::write_session(args->out, s);
            std::cout << "demo: " << s.contours.size() << " contours -> " << args->out << std::endl;
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli
