// Subcommands of the headless tool. Each returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::cli {

int run_command(const std::vector<std::string>& args);
int check_command(const std::vector<std::string>& args);
int bench_command(const std::vector<std::string>& args);
int labtest_command(const std::vector<std::string>& args);
int calibrate_command(const std::vector<std::string>& args);

// Exit codes: 0 ok, 1 usage, 2 bad input (scene, options), 3 run stopped by a guard.
constexpr int kExitUsage = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitStopped = 3;
constexpr int kExitNotReached = 4;  // calibrate: the budget ran out before every target was met

}  // namespace soil_dem::cli
