// app/cli/validators.h — CLI11 checks for lengths in mm shared by the
// subcommands. CLI11 puts the option's name in front of the message.
#pragma once

#include <CLI/CLI.hpp>

namespace trusmesh::cli {

/// A finite length > 0 (mm).
CLI::Validator positive_mm();
/// A noise sigma in [0, 100] mm.
CLI::Validator sigma_mm();

}  // namespace trusmesh::cli
