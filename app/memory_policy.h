// app/memory_policy.h — how the programs (the command line and the studio)
// ask glibc to keep the memory they free. A fit allocates and frees its
// matrices and triplet lists level by level; glibc returns freed blocks of
// 128 KB or more to the system (mmap threshold) and trims the heap's top,
// so the next level takes fresh pages again, each a page fault. In a fresh
// `trusmesh fit` that cost about a third of fit_ms on this machine
// (docs/performance.md, "Issue 20: the fit a user runs"). Process-wide, so
// it lives with the programs, not in the libraries.
#pragma once

#include <malloc.h>

namespace trusmesh {

/// Keeps freed memory in the process (mmap threshold 64 MB, trim threshold
/// 256 MB, heap grown 16 MB at a time). Call first thing in main().
inline void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
}

}  // namespace trusmesh
