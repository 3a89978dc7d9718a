// app/cli/commands.h — the subcommands of the `trusmesh` command line. Each
// lives in its own cmd_<name>.cpp: it registers its options on the parent
// CLI11 app and returns the action main() runs if it was chosen. Actions
// return the exit code and throw for bad input; main() turns exceptions into
// one "error: ..." line on stderr and exit code 2 (see main.cpp).
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace trusmesh::cli {

/// Exit codes shared by every subcommand.
enum Exit : int {
  kExitOk = 0,        ///< done; for `check`: the mesh is valid
  kExitFailed = 1,    ///< ran, but the result is not valid (e.g. a mesh with holes)
  kExitBadInput = 2,  ///< unreadable or invalid input, bad arguments, unwritable output
  kExitInternal = 3,  ///< an unexpected internal error (a bug)
};

/// A registered subcommand: its CLI11 node and what to run if it was parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_fit_command(CLI::App& parent);    ///< `trusmesh fit SESSION.json -o OUT.stl`
Command add_check_command(CLI::App& parent);  ///< `trusmesh check MESH`
Command add_demo_command(CLI::App& parent);   ///< `trusmesh demo -o SESSION.json [--truth T.stl]`
Command add_sample_command(CLI::App& parent); ///< `trusmesh sample TRUTH --scheme S --count N -o SESSION.json`
Command add_eval_command(CLI::App& parent);   ///< `trusmesh eval TRUTH MESH [--json]`
Command add_study_command(CLI::App& parent);  ///< `trusmesh study --truth T ... -o DIR`
Command add_convert_command(CLI::App& parent); ///< `trusmesh convert IN OUT [--ras]` (session <-> markups, meshes)
Command add_phantom_command(CLI::App& parent); ///< `trusmesh phantom -o DIR [--seed S] [--spacing MM]` (synthetic TRUS + truth)
Command add_prior_command(CLI::App& parent);   ///< `trusmesh prior build|info|validate` (the anatomical shape prior)
Command add_info_command(CLI::App& parent);    ///< `trusmesh info IMAGE [--json]` (dimensions, geometry, pixel type, range)
Command add_assist_command(CLI::App& parent);  ///< `trusmesh assist IMAGE --session IN.json -o OUT.json [--planes K]` (assisted contouring)

/// "0.1.0" (the project version).
std::string version();

}  // namespace trusmesh::cli
