// core/memory_policy.h: a large block freed after a larger one leaves the resident set (glibc's
// default keeps it, having raised its mmap threshold to the larger block's size).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <vector>

#include "soil_dem/core/memory_policy.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

// The other half of the policy: the per-step blocks under a megabyte are reused from the heap,
// not handed back (glibc trims its top above 128 KiB by default once the mmap threshold is set).
TEST(MemoryPolicy, AFreedBlockUnderAMegabyteStaysForTheNextStep) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "the policy tunes glibc's malloc";
#endif
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_") ||
      std::getenv("MALLOC_TOP_PAD_") || std::getenv("GLIBC_TUNABLES"))
    GTEST_SKIP() << "malloc is tuned from the environment: the policy leaves it";
  return_large_blocks_to_the_system();
#if defined(__GLIBC__)
  malloc_trim(0);  // the heap's free top from the tests before this one, under the threshold after
#endif
  auto block = std::make_unique<std::vector<char>>(900 << 10, 1);  // on the heap, at its top
  const long with = resident_bytes();
  block.reset();
  const long without = resident_bytes();
  EXPECT_LT(with - without, 256L << 10) << "resident " << with << " B with the 900 KiB block, " << without
                                        << " B after it was freed";
}

}  // namespace
}  // namespace soil_dem
