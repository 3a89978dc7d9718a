// tests/support/cli_run.h — running the `trusmesh` binary (TRUSMESH_CLI) from
// a test: the captured exit code, stdout and stderr, and a fixture with a
// fresh temporary folder per test. Header-only; every test that runs the
// command line uses it (the *_cli_test files, cli_test, bad_input_test,
// session_image_test, phantom_data_test, dicom_series_test,
// slicer_interop_test and the studio GUI tests that compare with the CLI).
#pragma once

#include "files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace trusmesh::testing {

struct CliResult {
  int code = -1;  ///< the exit code; -1 if the program did not exit normally
  std::string out, err;
};

/// Single-quoted for /bin/sh.
inline std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs `trusmesh ARGS` (ARGS already shell-quoted) with stdin empty and
/// captures everything; stdout and stderr pass through `scratch`/.stdout and
/// .stderr (the folder must exist).
inline CliResult run_trusmesh(const std::string& args, const std::filesystem::path& scratch) {
  const std::string out = (scratch / ".stdout").string(), err = (scratch / ".stderr").string();
  const std::string cmd = sh_quote(TRUSMESH_CLI) + " " + args + " >" + sh_quote(out) + " 2>" + sh_quote(err) + " </dev/null";
  CliResult r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// The same with one argument per element (each quoted here).
inline CliResult run_trusmesh(const std::vector<std::string>& args, const std::filesystem::path& scratch) {
  std::string line;
  for (const std::string& a : args) line += (line.empty() ? "" : " ") + sh_quote(a);
  return run_trusmesh(line, scratch);
}

/// A fresh temporary folder per test (removed afterwards) and `run`.
class CliTest : public ::testing::Test {
 protected:
  std::filesystem::path dir;

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = std::filesystem::temp_directory_path() /
          ("trusmesh_" + std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  std::string path(const std::string& name) const { return (dir / name).string(); }

  /// Runs `trusmesh ARGS` (ARGS already shell-quoted) and captures everything.
  CliResult run(const std::string& args) const { return run_trusmesh(args, dir); }
  /// Runs `trusmesh` with these arguments (quoted here).
  CliResult run_args(const std::vector<std::string>& args) const { return run_trusmesh(args, dir); }
};

/// The contract for bad input: exit 2, nothing on stdout, one stderr line
/// "error: ..." that names `file`.
inline void expect_bad_input(const CliResult& r, const std::string& file) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

/// A file of the committed repository, e.g. repo_file("data/synthetic/phantom/truth.stl").
inline std::string repo_file(const std::string& relative) {
  return (std::filesystem::path(TRUSMESH_SOURCE_DIR) / relative).string();
}

}  // namespace trusmesh::testing
