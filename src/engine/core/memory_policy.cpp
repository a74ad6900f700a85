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
  // Setting the threshold turns glibc's dynamic adjustment off.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
}

}  // namespace soil_dem
