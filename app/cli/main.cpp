// trusmesh — the command line. One function per subcommand (cmd_*.cpp, see
// commands.h); this file parses the arguments and turns errors into exit
// codes: 2 and one "error: ..." line on stderr for bad input.
#include "app/cli/commands.h"

#include "io/atomic_file.h"
#include "vspring/errors.h"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>
#include <vector>

#ifndef TRUSMESH_VERSION
#define TRUSMESH_VERSION "unknown"
#endif

namespace trusmesh::cli {
std::string version() { return TRUSMESH_VERSION; }
}  // namespace trusmesh::cli

int main(int argc, char** argv) {
  using namespace trusmesh::cli;
  CLI::App app{"trusmesh: watertight surfaces from 3D contour polylines (V-Spring). World LPS, mm.", "trusmesh"};
  app.set_version_flag("--version", "trusmesh " + version());
  app.require_subcommand(1);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("error: ") + e.what() + " (run 'trusmesh --help' for usage)\n";
  });
  const std::vector<Command> commands = {add_fit_command(app), add_check_command(app), add_demo_command(app),
                                         add_sample_command(app), add_eval_command(app), add_study_command(app),
                                         add_convert_command(app), add_phantom_command(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version: 0, printed to stdout
    return code == 0 ? kExitOk : kExitBadInput;
  }

  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      return c.run();
    } catch (const trusmesh::io::FileError& e) {
      std::cerr << "error: " << e.what() << std::endl;
      return kExitBadInput;
    } catch (const vspring::InputError& e) {  // commands name the file; this is a fallback
      std::cerr << "error: " << e.what() << std::endl;
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "error: internal error: " << e.what() << std::endl;
      return kExitInternal;
    }
  }
  return kExitBadInput;  // unreachable: require_subcommand(1)
}
