// soil_dem: headless front end of the engine (run, check, bench).
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/core/memory_policy.h"
#include "soil_dem/core/openmp_policy.h"
#include "commands.h"

namespace {

void usage(FILE* out) {
  std::fputs(
      "usage:\n"
      "  soil_dem run SCENE.yaml [--out DIR] [--set key.path=value ...] [--threads N] [--save-bed BED.h5] [--resume]\n"
      "  soil_dem check SCENE.yaml [--set key.path=value ...]\n"
      "  soil_dem bench settle [--particles N] [--steps S] [--window W] [--threads T] [--skin M] [--shuffle SEED]\n"
      "  soil_dem labtest triaxial|biaxial|oedometer|footing|direct_shear|torsional_shear|repose SCENE.yaml [--out DIR] [--set key.path=value ...] [--threads N]\n"
      "  soil_dem calibrate TARGETS.yaml [--out DIR] [--jobs N] [--scheduler ADDR]\n"
      "exit codes: 0 ok, 1 usage, 2 bad input, 3 run stopped by a stability guard,\n"
      "            4 calibration budget spent before the targets were reached\n",
      out);
}

}  // namespace

int main(int argc, char** argv) {
  soil_dem::use_passive_openmp_wait(argv);
  soil_dem::return_large_blocks_to_the_system();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    usage(args.empty() ? stderr : stdout);
    return args.empty() ? soil_dem::cli::kExitUsage : 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  if (cmd == "run") return soil_dem::cli::run_command(args);
  if (cmd == "check") return soil_dem::cli::check_command(args);
  if (cmd == "bench") return soil_dem::cli::bench_command(args);
  if (cmd == "labtest") return soil_dem::cli::labtest_command(args);
  if (cmd == "calibrate") return soil_dem::cli::calibrate_command(args);
  std::fprintf(stderr, "soil_dem: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return soil_dem::cli::kExitUsage;
}
