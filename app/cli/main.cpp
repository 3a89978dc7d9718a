// trusmesh — the command line. One function per subcommand (cmd_*.cpp, see
// commands.h); this file parses the arguments and turns errors into exit
// codes: 2 and one "error: ..." line on stderr for bad input.
#include "app/memory_policy.h"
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

namespace {
/// An error message as one printable line: control characters (a newline
/// in ITK's or VTK's words) and bytes that are not UTF-8 (a parser quoting
/// a random byte of the file) become \xNN.
std::string one_line(const std::string& s) {
  std::string out;
  const auto hex = [&](unsigned char c) {
    static const char* d = "0123456789ABCDEF";
    out += "\\x";
    out += d[c >> 4];
    out += d[c & 15];
  };
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = n > 0 && i + n <= s.size() && (n > 1 || (c >= 0x20 && c != 0x7f));
    for (size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    if (ok) {
      out.append(s, i, n);
      i += n;
    } else {
      hex(c);
      ++i;
    }
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  trusmesh::keep_freed_memory();  // app/memory_policy.h
  using namespace trusmesh::cli;
  CLI::App app{"trusmesh: watertight surfaces from 3D contour polylines (V-Spring). World LPS, mm.", "trusmesh"};
  app.set_version_flag("--version", "trusmesh " + version());
  app.require_subcommand(1);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("error: ") + e.what() + " (run 'trusmesh --help' for usage)\n";
  });
  const std::vector<Command> commands = {add_fit_command(app), add_check_command(app), add_demo_command(app),
                                         add_sample_command(app), add_eval_command(app), add_study_command(app),
                                         add_convert_command(app), add_phantom_command(app), add_info_command(app),
                                         add_prior_command(app), add_assist_command(app)};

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
      std::cerr << "error: " << one_line(e.what()) << std::endl;
      return kExitBadInput;
    } catch (const vspring::InputError& e) {  // commands name the file; this is a fallback
      std::cerr << "error: " << one_line(e.what()) << std::endl;
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "error: internal error: " << one_line(e.what()) << std::endl;
      return kExitInternal;
    }
  }
  return kExitBadInput;  // unreachable: require_subcommand(1)
}
