// The job runner of `soil_dem calibrate` and the studies: test/scripts/sweep_runner_check.py
// starts a Dask LocalCluster of two workers and checks that the Dask runner gives the local
// runner's answers (exit codes, logs, and a whole calibration history, bit for bit).
#include <gtest/gtest.h>

#include "test_folders.h"
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

TEST(CalibrationRunner, DaskClusterOfTwoWorkersMatchesTheLocalRunner) {
  const std::string work = test::fresh_test_folder("calibration_runner").string();
  const std::string cmd = std::string("/usr/bin/python3 '") + SOIL_DEM_SOURCE_DIR +
                          "/test/scripts/sweep_runner_check.py' '" + SOIL_DEM_CLI + "' '" + SOIL_DEM_SOURCE_DIR +
                          "' '" + work + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
  EXPECT_NE(out.find("sweep_runner_check: ok"), std::string::npos) << out;
}

}  // namespace
}  // namespace soil_dem
