// The inputs the fuzzers found problems with (tests/fuzz/corpus/*/finding-*,
// see docs/formats.md "Fuzzing and sanitizers"), replayed in the normal
// suite: each is refused with a FileError that names the file, and the
// messages of the fixed ones say what is wrong.
#include "io/mesh_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> findings() {
  std::vector<fs::path> out;
  for (const auto& target : fs::directory_iterator(fs::path(TRUSMESH_SOURCE_DIR) / "tests/fuzz/corpus"))
    for (const auto& f : fs::directory_iterator(target.path()))
      if (f.path().filename().string().rfind("finding-", 0) == 0) out.push_back(f.path());
  return out;
}

std::string refusal(const fs::path& p) {
  try {
    trusmesh::io::read_mesh(p.string());
  } catch (const trusmesh::io::FileError& e) {
    EXPECT_EQ(e.path(), p.string());
    return e.problem();
  }
  ADD_FAILURE() << p << " was accepted";
  return "";
}
}  // namespace

TEST(FuzzFindings, EveryFindingIsRefusedWithAMessage) {
  const std::vector<fs::path> all = findings();
  EXPECT_GE(all.size(), 4u);
  for (const fs::path& p : all) {
    const std::string problem = refusal(p);
    EXPECT_FALSE(problem.empty()) << p;
  }
}

TEST(FuzzFindings, FixedVtpFindingsSayWhatIsWrong) {
  const fs::path dir = fs::path(TRUSMESH_SOURCE_DIR) / "tests/fuzz/corpus/mesh_vtp";
  EXPECT_NE(refusal(dir / "finding-vtk-leak-unknown-array-format.vtp").find("has no format (expected ascii, binary or appended)"), std::string::npos);
  EXPECT_NE(refusal(dir / "finding-oom-inline-zlib-block-size.vtp").find("damaged VTP file"), std::string::npos);
}
