#include "soil_dem/core/memory_policy.h"

#include <cstdlib>
#include <initializer_list>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace soil_dem {

void return_large_blocks_to_the_system() {
#if defined(__GLIBC__)
  for (const char* tuned : {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "GLIBC_TUNABLES"})
    if (std::getenv(tuned)) return;
  // Setting the threshold turns glibc's dynamic adjustment off, the trim threshold's too: left at
  // its 128 KiB default, every free that leaves that much at the heap's top hands the pages back,
  // and the next step's blocks fault them in again (the interactive reference dig: 3,687 brk calls
  // against 73 before the policy; the settle bench at N = 100,800: 525,000 page faults against
  // 344,000). Blocks under 1 MiB come from the heap, so 4 MiB of free top pages is what it keeps
  // at most (its peak RSS: 61.8 MB against 57.6 MB with the default trim, 2026-12-25).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  mallopt(M_TRIM_THRESHOLD, 4 << 20);
#endif
}

}  // namespace soil_dem
