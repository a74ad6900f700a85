// Runs independent command lines (each a soil_dem CLI call with its own output folder) either
// as a pool of local child processes or on a Dask distributed scheduler through
// scripts/sweep_runner.py. Both answer the same thing: each job's exit code and wall time.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::cli {

struct Job {
  std::vector<std::string> argv;  // argv[0]: absolute path of the program
  std::string log;                // stdout and stderr of the job go here (its folder is created)
};

struct JobResult {
  int exit_code = -1;  // the program's; 127 when it could not start, 128 + n on signal n
  double wall_s = 0;   // s
};

struct RunnerOptions {
  int jobs = 1;           // local: processes at once
  std::string scheduler;  // non-empty: Dask scheduler address (tcp://host:port)
  std::string work_dir;   // where the Dask runner's job and result files go
};

// Throws soil_dem::Error when the runner itself fails (not when a job fails).
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const RunnerOptions& opt);

// Absolute path of the running soil_dem executable, for the jobs' argv[0].
std::string self_executable();

}  // namespace soil_dem::cli
