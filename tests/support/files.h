// tests/support/files.h — reading and writing a whole file's bytes in a
// test. Header-only; used by the reader/writer tests (image, mesh, session,
// atomic save) and, through cli_run.h, by every CLI test.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace trusmesh::testing {

/// The bytes of a file ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `bytes` to `p` (truncating it).
inline void put_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace trusmesh::testing
