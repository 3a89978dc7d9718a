#include "io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <signal.h>
#include <sstream>
#include <unistd.h>

namespace trusmesh::io {
namespace fs = std::filesystem;

namespace {
std::string temp_name_beside(const std::string& path) {
  fs::path p(path);
  std::random_device rd;
  std::ostringstream name;
  name << "." << p.filename().string() << ".tmp-" << ::getpid() << "-" << std::hex << rd();
  // Keep the extension last: writers such as VTK's pick the format from it.
  name << p.extension().string();
  return (p.parent_path() / name.str()).string();
}

// Temporary files of `path` left by writers that were killed (SIGKILL, power
// loss): ".NAME.tmp-PID-RANDOM.EXT" whose PID is no longer running. Removed
// best-effort after a successful write; a live writer's file is never touched.
void remove_stale_temporaries(const fs::path& dir, const std::string& filename) {
  const std::string prefix = "." + filename + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const size_t digits_end = name.find('-', prefix.size());
    if (digits_end == std::string::npos || digits_end == prefix.size()) continue;
    long pid = 0;
    bool ok = digits_end - prefix.size() < 10;
    for (size_t i = prefix.size(); ok && i < digits_end; ++i) {
      if (name[i] < '0' || name[i] > '9') ok = false;
      else pid = pid * 10 + (name[i] - '0');
    }
    if (!ok || pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

void fsync_path(const std::string& path, bool directory) {
  int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) {
    if (directory) return;  // some file systems do not allow it; the rename is still atomic
    throw FileError(path, std::string("cannot reopen to flush: ") + std::strerror(errno));
  }
  int rc = ::fsync(fd);
  int err = errno;
  ::close(fd);
  if (rc != 0 && !directory) throw FileError(path, std::string("cannot flush to disk: ") + std::strerror(err));
}
}  // namespace

void check_writable(const std::string& path) {
  if (path.empty()) throw FileError("(empty path)", "no output file name given");
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FileError(path, "the folder " + dir.string() + " does not exist");
  if (fs::is_directory(target, ec)) throw FileError(path, "is a folder, not a file");
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  check_writable(path);
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  const std::string tmp = temp_name_beside(path);
  try {
    write(tmp);
    if (!fs::exists(tmp, ec)) throw FileError(path, "the writer produced no output");
    fsync_path(tmp, false);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw FileError(path, std::string("cannot replace the file: ") + std::strerror(errno));
    fsync_path(dir.string(), true);
    remove_stale_temporaries(dir, target.filename().string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const std::string& path, const std::string& bytes) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(path, "cannot create a temporary file in its folder");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw FileError(path, "write failed (disk full?)");
  });
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileError(path, "no such file");
  if (fs::is_directory(path, ec)) throw FileError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading (permissions?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw FileError(path, "read failed");
  return ss.str();
}

}  // namespace trusmesh::io
