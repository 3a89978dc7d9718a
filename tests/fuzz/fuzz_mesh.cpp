// tests/fuzz/fuzz_mesh.cpp — libFuzzer target for the mesh readers
// (io/mesh_io). One source, one binary per format: TRUSMESH_FUZZ_EXT is
// "stl" (binary and ASCII; the reader tells them apart by content), "obj",
// "ply" or "vtp". The readers take a path, so each input is written to a
// file in a private temporary folder (in /dev/shm where there is one).
//
// Properties: any input may be refused, but only with a FileError; an
// accepted mesh has finite coordinates within +-1e5 mm, at least one
// triangle and every index in range; read_mesh_space never throws for a
// readable file; the mesh writes back in the same format and reads back
// the same: bit for bit for OBJ, PLY and VTP (double precision), and for
// STL (float32 on disk) the same triangles at float-rounded positions.
//
// The round trip goes through the stream forms of write_mesh/read_mesh
// (the same bytes as the file forms, tests/mesh_io_test.cpp), not through
// a file: write_mesh(path) writes a temporary with a random name of varying
// length (io/atomic_file.cpp), which shifts the heap layout from run to run,
// and libstdc++'s inlined string code branches on addresses; with it, two
// runs of scripts/fuzz.sh's deterministic mode drifted apart (fuzz_mesh_obj,
// fuzz_mesh_stl), without it they do not.
#include "fuzz_common.h"
#include "io/mesh_io.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#ifndef TRUSMESH_FUZZ_EXT
#error "define TRUSMESH_FUZZ_EXT (stl, obj, ply or vtp)"
#endif

using namespace trusmesh;
namespace fs = std::filesystem;

namespace {

// Never destroyed: the atexit handler that removes the folder runs after
// static destructors would have run.
const std::string& work_dir() {
  static const std::string* dir = [] {
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    std::string tmpl = (base / "trusmesh-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) fuzz::broken("cannot create a temporary folder");
    auto* d = new std::string(tmpl);
    std::atexit([] { std::error_code e; fs::remove_all(work_dir(), e); });
    return d;
  }();
  return *dir;
}

void check_mesh(const vspring::TriMesh& m, const char* what) {
  if (m.F.rows() == 0) fuzz::broken(what);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(m.V(i, c)) || std::abs(m.V(i, c)) > 1e5) fuzz::broken(what);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (m.F(f, c) < 0 || m.F(f, c) >= m.V.rows()) fuzz::broken(what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string ext = TRUSMESH_FUZZ_EXT;
  const std::string in = work_dir() + "/input." + ext;
  const std::string out = work_dir() + "/output." + ext;
  {
    std::ofstream f(in, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!f) fuzz::broken("cannot write the input file");
  }
  vspring::TriMesh mesh;
  try {
    mesh = io::read_mesh(in);
  } catch (const io::FileError&) {
    try {
      (void)io::read_mesh_space(in);  // also for refused meshes: looks only for a header
    } catch (const io::FileError&) {
      fuzz::broken("read_mesh_space could not read a readable file");
    }
    return 0;
  }
  check_mesh(mesh, "an accepted mesh breaks the reader's contract (empty, non-finite, absurd or bad index)");
  (void)io::read_mesh_space(in);

  const io::MeshFormat format = io::mesh_format_for(in);
  std::ostringstream written;
  try {
    io::write_mesh(written, format, mesh, "fuzz", out);
  } catch (const io::FileError& e) {
    std::fprintf(stderr, "write_mesh: %s\n", e.what());
    fuzz::broken("an accepted mesh cannot be written");
  }
  vspring::TriMesh back;
  try {
    std::istringstream again(written.str());
    back = io::read_mesh(again, format, out);
  } catch (const io::FileError& e) {
    std::fprintf(stderr, "re-read: %s\n", e.what());
    fuzz::broken("a written mesh cannot be read back");
  }
  if (back.F.rows() != mesh.F.rows()) fuzz::broken("the triangle count changed in a write/read round trip");
  if (ext == "stl") {
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) {
          const double want = static_cast<double>(static_cast<float>(mesh.V(mesh.F(f, c), k)));
          if (!fuzz::same(want + 0.0, back.V(back.F(f, c), k) + 0.0))
            fuzz::broken("an STL vertex moved by more than float rounding in a round trip");
        }
  } else {
    if (back.V.rows() != mesh.V.rows() || back.F != mesh.F) fuzz::broken("faces changed in a round trip");
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
      for (int k = 0; k < 3; ++k)
        if (!fuzz::same(mesh.V(i, k), back.V(i, k))) fuzz::broken("a vertex moved in a round trip");
  }
  return 0;
}
