// How freed memory goes back to the system. The neighbour rebuild allocates its new lists and
// cell grid, then frees the old ones: tens of MB per rebuild at 1e5 particles. glibc's malloc
// serves a block above its mmap threshold with its own mapping and unmaps it when freed, but it
// raises that threshold to the size of each such block freed (up to 32 MiB), after which the
// rebuild's blocks come from the heap, whose freed pages stay resident. Measured on the settle
// bench (N = 100,800, dense, 1 thread, peak RSS, 2026-12-25): 79.7 MB with glibc's default
// against 58.6 MB with a fixed threshold; the live data is ~30 MB of it.
#pragma once

namespace soil_dem {

// Fixes malloc's mmap threshold at 1 MiB (glibc only; elsewhere nothing), so that blocks of a
// megabyte or more always return to the system when freed and the resident set follows what
// the engine holds; and keeps up to 4 MiB of freed heap (blocks under 1 MiB) for reuse instead
// of returning and re-faulting it at every step. Unless the user has tuned malloc (MALLOC_MMAP_THRESHOLD_ or
// MALLOC_TOP_PAD_ ... in the environment): then their setting stays. Call at the start of main().
void return_large_blocks_to_the_system();

}  // namespace soil_dem
