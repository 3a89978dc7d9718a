// The inputs the fuzzers found problems with (tests/fuzz/corpus/*/finding-*,
// see docs/formats.md "Fuzzing and sanitizers"), replayed in the normal
// suite: each is refused with a FileError that names the file, and the
// messages of the fixed ones say what is wrong; `trusmesh check` refuses
// each with exit code 2 and a message naming the file.
#include "io/mesh_io.h"
#include "support/cli_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>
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
  EXPECT_GE(all.size(), 6u);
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

// The fresh-clone CI run of ef826e0 found it (kept in tests/fuzz/open-findings
// until fixed): raw appended cell offsets whose last value is 2^62 - 2; VTK
// 9.1 sizes the connectivity from it, the allocation's size wraps, and VTK
// copies the connectivity past a 1-byte buffer. The VTP guard now checks
// every cell offset against the connectivity's length.
TEST(FuzzFindings, HugeLastCellOffsetIsRefusedByTheCommandLine) {
  const std::string file = trusmesh::testing::repo_file("tests/fuzz/corpus/mesh_vtp/finding-heap-overflow-huge-last-cell-offset.vtp");
  EXPECT_NE(refusal(file).find("damaged VTP file: Polys: cell offset"), std::string::npos);
  const fs::path scratch = fs::temp_directory_path() / ("trusmesh_fuzz_findings_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  const trusmesh::testing::CliResult r = trusmesh::testing::run_trusmesh({"check", file}, scratch);
  fs::remove_all(scratch);
  trusmesh::testing::expect_bad_input(r, file);
  EXPECT_NE(r.err.find("cell offset"), std::string::npos) << r.err;
}

// Every finding, through `trusmesh check`: exit 2 and one line naming the file.
TEST(FuzzFindings, TheCommandLineRefusesEveryFinding) {
  const fs::path scratch = fs::temp_directory_path() / ("trusmesh_fuzz_findings_all_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  for (const fs::path& p : findings()) {
    SCOPED_TRACE(p.string());
    trusmesh::testing::expect_bad_input(trusmesh::testing::run_trusmesh({"check", p.string()}, scratch), p.string());
  }
  fs::remove_all(scratch);
}
