// "Sessions that never lose work": a writer killed (SIGKILL) at any moment
// of a save leaves the previous file byte for byte, and nothing else under
// the output's name. Two writers: tests/atomic_writer_helper (io's
// write_atomically, killed after a chosen number of chunks, so every stage
// of the write is hit) and the real command line (`trusmesh convert` of a
// large mesh, killed after increasing delays).
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "support/files.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

using trusmesh::testing::slurp;

/// What atomic_writer_helper writes for COUNT and SEED.
std::string helper_content(int count, int seed) {
  std::string s;
  for (int k = 0; k < count; ++k) s += std::string(64 * 1024, static_cast<char>((seed + k) % 251));
  return s;
}

class AtomicSave : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("trusmesh_atomic_save_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  /// Every file in dir other than `name` is a writer's temporary of it
  /// (".NAME.tmp-PID-..."), never something that could pass for the output.
  void expect_only_output_and_temporaries(const std::string& name) const {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string f = e.path().filename().string();
      if (f == name) continue;
      EXPECT_EQ(f.rfind("." + name + ".tmp-", 0), 0u) << "stray file " << f;
      EXPECT_EQ(f.front(), '.') << f;
    }
  }
  size_t temporaries_of(const std::string& name) const {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().rfind("." + name + ".tmp-", 0) == 0) ++n;
    return n;
  }
};

/// Starts argv[0] with stdout on a pipe; returns the pid and the read end.
pid_t spawn(const std::vector<std::string>& args, int& out_fd) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  out_fd = fds[0];
  return pid;
}

/// Reads lines from fd until one equals `line` (true) or the pipe closes.
bool wait_for_line(int fd, const std::string& line) {
  std::string buf;
  char c;
  while (::read(fd, &c, 1) == 1) {
    if (c != '\n') {
      buf += c;
      continue;
    }
    if (buf == line) return true;
    buf.clear();
  }
  return false;
}

int kill_and_reap(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

}  // namespace

TEST_F(AtomicSave, KilledWriterLeavesThePreviousFileByteForByte) {
  const std::string name = "session.json";
  const fs::path target = dir / name;
  const int count = 48;  // 3 MiB
  trusmesh::io::write_text_atomically(target.string(), helper_content(count, 7));  // the "previous" save
  const std::string previous = slurp(target);
  ASSERT_EQ(previous.size(), 48u * 64 * 1024);

  // Kill after the first chunk, in the middle, after the last chunk (while
  // the temporary is complete but not yet flushed and renamed).
  for (int after : {0, 1, 5, 17, 30, count - 1}) {
    int out = -1;
    const pid_t pid = spawn({TRUSMESH_ATOMIC_WRITER, target.string(), std::to_string(count), std::to_string(100 + after)}, out);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_line(out, "chunk " + std::to_string(after))) << "the writer ended before chunk " << after;
    const int status = kill_and_reap(pid);
    ::close(out);
    ASSERT_TRUE(WIFSIGNALED(status)) << "killed after chunk " << after;
    EXPECT_EQ(slurp(target), previous) << "killed after chunk " << after << ": the previous file changed";
    expect_only_output_and_temporaries(name);
    EXPECT_GE(temporaries_of(name), 1u) << "the killed writer's temporary is expected to remain (hidden)";
  }

  // A writer that finishes replaces the file completely and removes the
  // temporaries of the killed writers (their PIDs are gone).
  int out = -1;
  const pid_t pid = spawn({TRUSMESH_ATOMIC_WRITER, target.string(), "4", "42"}, out);
  ASSERT_TRUE(wait_for_line(out, "renamed"));
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(slurp(target), helper_content(4, 42));
  EXPECT_EQ(temporaries_of(name), 0u);
  expect_only_output_and_temporaries(name);
}

TEST_F(AtomicSave, KilledCommandLineConvertLeavesThePreviousMesh) {
  // A large mesh: the demo truth (about 20,000 triangles) as OBJ text,
  // killed at increasing delays while `trusmesh convert` writes it again.
  const fs::path source = fs::path(TRUSMESH_SOURCE_DIR) / "data/synthetic/demo-truth.stl";
  ASSERT_TRUE(fs::exists(source));
  const std::string name = "surface.obj";
  const fs::path target = dir / name;
  const vspring::TriMesh mesh = trusmesh::io::read_mesh(source.string());
  // The previous file: the same mesh shifted, so old and new differ.
  vspring::TriMesh shifted = mesh;
  shifted.V.col(2).array() += 1.0;
  trusmesh::io::write_mesh(target.string(), shifted, "previous");
  const std::string previous = slurp(target);

  const std::string fresh_path = (dir / "reference.obj").string();
  int out = -1;
  pid_t pid = spawn({TRUSMESH_CLI, "convert", source.string(), fresh_path}, out);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string fresh = slurp(fresh_path);
  fs::remove(fresh_path);

  int replaced = 0, kept = 0;
  for (int delay_ms : {0, 2, 5, 10, 20, 40, 80, 160}) {
    pid = spawn({TRUSMESH_CLI, "convert", source.string(), target.string()}, out);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill_and_reap(pid);
    ::close(out);
    // Either the previous file, untouched, or (the kill came after the
    // rename) the complete new one; never anything in between.
    const std::string now = slurp(target);
    if (now == previous) {
      ++kept;
    } else {
      EXPECT_EQ(now, fresh) << "killed after " << delay_ms << " ms: a partial file";
      ++replaced;
      trusmesh::io::write_text_atomically(target.string(), previous);  // back to the previous file
    }
    expect_only_output_and_temporaries(name);
  }
  EXPECT_GT(kept, 0) << "no kill landed before the rename; the test did not test anything";
  RecordProperty("kills_before_rename", kept);
  RecordProperty("kills_after_rename", replaced);
}

TEST_F(AtomicSave, FlushesTheFileBeforeTheRenameAndTheFolderAfter) {
  // The order of system calls of one save, as strace sees it: fsync of the
  // temporary, rename over the target, fsync of the folder.
  if (std::system("command -v strace >/dev/null 2>&1") != 0) GTEST_SKIP() << "strace is not installed";
  const fs::path target = dir / "out.ply";
  const fs::path trace = dir / "trace.txt";
  // (LeakSanitizer cannot run under ptrace: off for the traced writer in the ASan build.)
  const std::string cmd = "ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=0\" strace -f -o '" + trace.string() + "' -e trace=openat,fsync,rename,renameat,renameat2 '" +
                          std::string(TRUSMESH_ATOMIC_WRITER) + "' '" + target.string() + "' 2 1 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::istringstream lines(slurp(trace));
  std::string line, fd_of_temp, fd_of_dir;
  std::vector<std::string> events;
  for (std::string l; std::getline(lines, l);) {
    const auto fd_after = [&](const std::string& s) { return s.substr(s.rfind('=') + 2); };
    if (l.find("openat(") != std::string::npos && l.find("/.out.ply.tmp-") != std::string::npos && l.find("O_RDONLY") != std::string::npos)
      fd_of_temp = fd_after(l), events.push_back("open-temp");
    else if (l.find("openat(") != std::string::npos && l.find("O_DIRECTORY") != std::string::npos &&
             l.find('"' + dir.string() + '"') != std::string::npos && fd_of_dir.empty() && !fd_of_temp.empty())
      fd_of_dir = fd_after(l), events.push_back("open-dir");
    else if (l.find("fsync(") != std::string::npos)
      events.push_back("fsync");
    else if (l.find("rename") != std::string::npos && l.find("out.ply\"") != std::string::npos)
      events.push_back("rename");
  }
  const std::vector<std::string> want = {"open-temp", "fsync", "rename", "open-dir", "fsync"};
  std::vector<std::string> got;
  for (const std::string& e : events)
    if (got.size() < want.size()) got.push_back(e);
  EXPECT_EQ(got, want) << slurp(trace);
}
