#pragma once
/// glibc allocator settings for the executables. Every step allocates and frees vectors and
/// sparse matrices of several MB (PPE rows, multigrid levels); with glibc's defaults these go
/// back to the kernel on free and fault in again on the next step, which cost ~55 % of the
/// step at 51 k particles. Keeping freed memory in the process halves that step time. It
/// changes no result.
#include <malloc.h>

namespace nigori {

inline void TuneMalloc() {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // bytes: serve large blocks from the heap
    mallopt(M_TRIM_THRESHOLD, 1 << 30);  // bytes: do not return freed heap to the kernel
    mallopt(M_TOP_PAD, 64 << 20);        // bytes: grow the heap in large steps
}

}  // namespace nigori
