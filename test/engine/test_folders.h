// Where a test writes its files: a folder of this test process under the system's temporary
// directory, never the working directory (a test run from the repository root would otherwise
// leave its outputs beside the sources).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace soil_dem::test {

// <tmp>/soil_dem_tests.<pid>/<name>, emptied and created.
inline std::filesystem::path fresh_test_folder(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("soil_dem_tests." + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace soil_dem::test
