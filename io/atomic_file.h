// io/atomic_file.h — write outputs so that a failure or a crash never leaves
// a half-written file: write a temporary file in the same folder, flush it to
// disk, then rename it over the target (atomic on POSIX file systems).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace trusmesh::io {

/// Thrown for any file that cannot be read or written, or whose content is
/// wrong. what() starts with the file's path: "PATH: problem".
class FileError : public std::runtime_error {
 public:
  FileError(const std::string& path, const std::string& problem)
      : std::runtime_error(path + ": " + problem), path_(path), problem_(problem) {}
  const std::string& path() const noexcept { return path_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

/// Calls `write(temp_path)` to produce the file's content at a temporary path
/// beside `path`, fsyncs it and renames it to `path`. If `write` throws, or
/// the flush or rename fails, the temporary file is removed, `path` is left
/// exactly as it was, and the error propagates (as FileError for I/O
/// failures of this function itself). The temporary file is a hidden
/// ".NAME.tmp-PID-RANDOM.EXT"; one left by a killed writer (SIGKILL, power
/// loss) is never read, and is removed by the next successful write of the
/// same file once its PID is no longer running.
void write_atomically(const std::string& path, const std::function<void(const std::string& temp_path)>& write);

/// The checks write_atomically makes before writing anything: a non-empty
/// path whose folder exists and that is not itself a folder. Throws
/// FileError naming `path`. For commands with several outputs, so that a bad
/// second output fails before the first is replaced.
void check_writable(const std::string& path);

/// Writes `bytes` to `path` atomically (see write_atomically).
void write_text_atomically(const std::string& path, const std::string& bytes);

/// Reads a whole file; throws FileError("PATH: cannot open ...") if missing.
std::string read_text_file(const std::string& path);

}  // namespace trusmesh::io
