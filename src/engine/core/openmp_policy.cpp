#include "soil_dem/core/openmp_policy.h"

#include <unistd.h>

#include <cstdlib>

namespace soil_dem {

void use_passive_openmp_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: /proc is not mounted or the binary is gone. The variable stays set for any child
  // processes; this process keeps the runtime's default.
}

}  // namespace soil_dem
