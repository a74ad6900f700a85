// Local pool: posix_spawn with the job's log as stdout and stderr, at most `jobs` at once.
// Dask: one JSON file of command lines handed to scripts/sweep_runner.py, which submits each
// to the scheduler's workers and writes back "index exit_code wall_s" lines.
#include "job_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "soil_dem/core/types.h"

extern char** environ;

#ifndef SOIL_DEM_SWEEP_RUNNER
#define SOIL_DEM_SWEEP_RUNNER "scripts/sweep_runner.py"
#endif

namespace soil_dem::cli {

namespace {

using Clock = std::chrono::steady_clock;

pid_t spawn(const Job& job) {
  std::filesystem::create_directories(std::filesystem::path(job.log).parent_path());
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, job.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::vector<JobResult> run_local(const std::vector<Job>& jobs, int max_jobs) {
  std::vector<JobResult> out(jobs.size());
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < max_jobs) {
      const pid_t pid = spawn(jobs[next]);
      if (pid < 0) out[next].exit_code = 127;
      else running[pid] = {next, Clock::now()};
      ++next;
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw Error("calibrate: waitpid failed while running the jobs");
    auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    out[it->second.first].exit_code = exit_code(status);
    out[it->second.first].wall_s = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    running.erase(it);
  }
  return out;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o + "\"";
}

std::vector<JobResult> run_dask(const std::vector<Job>& jobs, const RunnerOptions& opt) {
  static int batch = 0;
  std::filesystem::create_directories(opt.work_dir);
  const std::string base = opt.work_dir + "/dask_batch_" + std::to_string(batch++);
  {
    std::ofstream f(base + ".json");
    f << "[\n";
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      f << "  {\"argv\": [";
      for (std::size_t i = 0; i < jobs[k].argv.size(); ++i) f << (i ? ", " : "") << json_string(jobs[k].argv[i]);
      f << "], \"log\": " << json_string(jobs[k].log) << "}" << (k + 1 < jobs.size() ? "," : "") << "\n";
    }
    f << "]\n";
    if (!f) throw Error(base + ".json: cannot write");
  }
  const char* env = std::getenv("SOIL_DEM_SWEEP_RUNNER");
  const std::string script = env && *env ? env : SOIL_DEM_SWEEP_RUNNER;
  Job runner{{"/usr/bin/python3", script, "--scheduler", opt.scheduler, "--jobs-file", base + ".json", "--results",
              base + ".results"},
             base + ".log"};
  const std::vector<JobResult> r = run_local({runner}, 1);
  if (r[0].exit_code != 0) {
    std::ifstream log(base + ".log");
    std::stringstream ss;
    ss << log.rdbuf();
    std::string tail = ss.str();
    if (tail.size() > 1500) tail = tail.substr(tail.size() - 1500);
    throw Error("calibrate: the Dask runner (" + script + ", scheduler " + opt.scheduler + ") failed with exit code " +
                std::to_string(r[0].exit_code) + ":\n" + tail);
  }
  std::vector<JobResult> out(jobs.size());
  std::vector<bool> seen(jobs.size(), false);
  std::ifstream res(base + ".results");
  std::size_t idx = 0;
  JobResult jr;
  while (res >> idx >> jr.exit_code >> jr.wall_s) {
    if (idx < jobs.size()) {
      out[idx] = jr;
      seen[idx] = true;
    }
  }
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!seen[k]) throw Error(base + ".results: no result for job " + std::to_string(k));
  return out;
}

}  // namespace

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const RunnerOptions& opt) {
  if (jobs.empty()) return {};
  if (!opt.scheduler.empty()) return run_dask(jobs, opt);
  return run_local(jobs, std::max(1, opt.jobs));
}

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("calibrate: cannot find the soil_dem executable (/proc/self/exe)");
  return p.string();
}

}  // namespace soil_dem::cli
