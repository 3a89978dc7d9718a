// tests/atomic_writer_helper.cpp — a writer for atomic_save_test: replaces
// PATH through io::write_atomically with COUNT chunks of 64 KiB, every byte
// of chunk k equal to (SEED + k) % 251, printing "chunk K" after each chunk
// (flushed, so the test knows how far it got) and "renamed" when done.
// Between chunks it sleeps 2 ms, so a SIGKILL can land mid-write.
//   atomic_writer_helper PATH COUNT SEED
#include "io/atomic_file.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: atomic_writer_helper PATH COUNT SEED\n");
    return 2;
  }
  const std::string path = argv[1];
  const int count = std::atoi(argv[2]);
  const int seed = std::atoi(argv[3]);
  trusmesh::io::write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const std::string::size_type chunk_size = 64 * 1024;
    for (int k = 0; k < count; ++k) {
      const std::string chunk(chunk_size, static_cast<char>((seed + k) % 251));
      out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      out.flush();
      std::printf("chunk %d\n", k);
      std::fflush(stdout);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (!out) throw trusmesh::io::FileError(path, "write failed");
  });
  std::printf("renamed\n");
  std::fflush(stdout);
  return 0;
}
