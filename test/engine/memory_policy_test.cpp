// core/memory_policy.h: a large block freed after a larger one leaves the resident set (glibc's
// default keeps it, having raised its mmap threshold to the larger block's size).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <vector>

#include "soil_dem/core/memory_policy.h"

namespace soil_dem {
namespace {

long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(MemoryPolicy, ABlockOfMegabytesFreedAfterALargerOneLeavesTheResidentSet) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "the policy tunes glibc's malloc";
#endif
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_") ||
      std::getenv("MALLOC_TOP_PAD_") || std::getenv("GLIBC_TUNABLES"))
    GTEST_SKIP() << "malloc is tuned from the environment: the policy leaves it";
  return_large_blocks_to_the_system();
  // A neighbour rebuild's pattern: a large list freed, then the next one's blocks.
  { std::vector<char> larger(16 << 20, 1); }  // below glibc's 32 MiB cap of the raise
  auto block = std::make_unique<std::vector<char>>(8 << 20, 1);
  const long with = resident_bytes();
  block.reset();
  const long without = resident_bytes();
  EXPECT_GT(with - without, 6L << 20) << "resident " << with << " B with the 8 MiB block, " << without
                                      << " B after it was freed";
}

}  // namespace
}  // namespace soil_dem
