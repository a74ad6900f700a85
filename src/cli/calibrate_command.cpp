// soil_dem calibrate TARGETS.yaml: fits micro parameters of a scene so that its lab test
// reproduces target macro properties (docs/calibration.md). Each evaluation is one
// `soil_dem labtest` run per confining pressure, in its own folder, through the job runner (local
// processes or Dask); the figures are read back from the runs' <kind>_properties.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "commands.h"
#include "job_runner.h"
#include "options.h"
#include "soil_dem/calibration/optimiser.h"
#include "soil_dem/calibration/targets.h"
#include "soil_dem/core/types.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::cli {

namespace {

namespace cal = soil_dem::calibration;

std::string fmt9(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The one row of a single-pressure run's <kind>_properties.csv, by column name.
std::map<std::string, double> read_properties(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(path + ": missing (the run wrote no properties)");
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  std::map<std::string, double> out;
  std::stringstream hs(header), rs(row);
  std::string name, cell;
  while (std::getline(hs, name, ',') && std::getline(rs, cell, ',')) out[name] = std::stod(cell);
  return out;
}

std::string log_tail(const std::string& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find("error") != std::string::npos || line.find("stopped") != std::string::npos) last = line;
  return last.empty() ? "see " + path : last + " (" + path + ")";
}

class LabtestEvaluator {
 public:
  LabtestEvaluator(const cal::TargetsConfig& cfg, std::vector<double> pressures, std::string out_dir,
                   RunnerOptions runner)
      : cfg_(cfg), pressures_(std::move(pressures)), out_(std::move(out_dir)), runner_(std::move(runner)),
        exe_(self_executable()) {}

  std::vector<cal::EvalResult> operator()(const std::vector<std::vector<double>>& points) {
    std::vector<Job> jobs;
    std::vector<std::string> dirs;
    for (const auto& x : points) {
      const std::string run_dir = out_ + "/runs/" + std::to_string(counter_++);
      for (double p : pressures_) {
        const std::string dir = run_dir + "/" + fmt9(p * 1e-3) + "kPa";
        Job j;
        j.argv = {exe_, "labtest", cfg_.test, cfg_.scene, "--out", dir, "--threads", std::to_string(cfg_.threads)};
        for (const std::string& s : cfg_.sets) j.argv.insert(j.argv.end(), {"--set", s});
        for (std::size_t i = 0; i < x.size(); ++i) j.argv.insert(j.argv.end(), {"--set", cfg_.parameters[i].key + "=" + fmt9(x[i])});
        j.argv.insert(j.argv.end(), {"--set", "labtest.confining_pressures=[" + fmt9(p) + "]"});
        j.log = dir + "/labtest.log";
        jobs.push_back(j);
        dirs.push_back(dir);
      }
    }
    const std::vector<JobResult> done = run_jobs(jobs, runner_);
    std::vector<cal::EvalResult> out(points.size());
    const std::size_t np = pressures_.size();
    for (std::size_t k = 0; k < points.size(); ++k) {
      cal::EvalResult& r = out[k];
      std::vector<std::map<std::string, double>> props;
      r.ok = true;
      for (std::size_t j = 0; j < np; ++j) {
        const JobResult& jr = done[k * np + j];
        r.wall_s = std::max(r.wall_s, jr.wall_s);
        if (jr.exit_code != 0) {
          r.ok = false;
          r.error = "labtest exit code " + std::to_string(jr.exit_code) + ": " + log_tail(jobs[k * np + j].log);
          break;
        }
        try {
          props.push_back(read_properties(dirs[k * np + j] + "/" + cfg_.test + "_properties.csv"));
        } catch (const std::exception& e) {
          r.ok = false;
          r.error = e.what();
          break;
        }
      }
      if (!r.ok) continue;
      for (const cal::Target& t : cfg_.targets) {
        const std::string col = cal::property_name(t.property);
        double sum = 0;
        int n = 0;
        for (std::size_t j = 0; j < np; ++j) {
          if (t.confining_pressure && std::abs(pressures_[j] - *t.confining_pressure) > 1e-9 * pressures_[j]) continue;
          sum += props[j].at(col);
          ++n;
        }
        r.figures.push_back(sum / n);
      }
    }
    return out;
  }

 private:
  const cal::TargetsConfig& cfg_;
  std::vector<double> pressures_;
  std::string out_;
  RunnerOptions runner_;
  std::string exe_;
  int counter_ = 0;
};

// Every parameter at each bound must give a valid scene, and every target's pressure must be
// one of the scene's: caught here, before any run.
std::vector<double> check_against_scene(const cal::TargetsConfig& cfg) {
  const scene::SceneConfig base = scene::load_scene_file(cfg.scene, cfg.sets);
  if (!base.labtest) throw Error(cfg.source + ": scene: '" + cfg.scene + "' has no labtest section");
  if (labtest::kind_name(base.labtest->kind) != cfg.test)
    throw Error(cfg.source + ": test: the scene describes a " + labtest::kind_name(base.labtest->kind) + " test, not " +
                cfg.test);
  for (std::size_t i = 0; i < cfg.parameters.size(); ++i) {
    const cal::Parameter& p = cfg.parameters[i];
    for (double v : {p.min, p.max}) {
      std::vector<std::string> sets = cfg.sets;
      sets.push_back(p.key + "=" + fmt9(v));
      try {
        scene::load_scene_file(cfg.scene, sets);
      } catch (const Error& e) {
        throw Error(cfg.source + ": parameters." + std::to_string(i) + " (" + p.name + "): the scene rejects " + p.key +
                    " = " + fmt9(v) + ": " + e.what());
      }
    }
  }
  const std::vector<double>& ps = base.labtest->confining_pressures;
  for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
    const auto& cp = cfg.targets[k].confining_pressure;
    if (!cp) continue;
    bool found = false;
    std::string list;
    for (double p : ps) {
      found = found || std::abs(p - *cp) <= 1e-9 * p;
      list += (list.empty() ? "" : ", ") + fmt9(p);
    }
    if (!found)
      throw Error(cfg.source + ": targets." + std::to_string(k) + ".confining_pressure: value " + fmt9(*cp) +
                  " is not one of the scene's labtest.confining_pressures (" + list + ")");
  }
  return ps;
}

void write_result_yaml(const std::string& path, const cal::TargetsConfig& cfg, const cal::Evaluation& e) {
  std::ofstream f(path);
  f << "# soil_dem calibrate: the parameters that reach every target (docs/calibration.md)\n";
  f << "scene: " << cfg.scene << "\ntest: " << cfg.test << "\nevaluation: " << e.index << "\nparameters:\n";
  for (std::size_t i = 0; i < cfg.parameters.size(); ++i)
    f << "  - {name: " << cfg.parameters[i].name << ", key: " << cfg.parameters[i].key << ", value: " << fmt9(e.x[i])
      << "}\n";
  f << "targets:\n";
  for (std::size_t k = 0; k < cfg.targets.size(); ++k)
    f << "  - {property: " << cal::property_name(cfg.targets[k].property) << ", value: " << fmt9(cfg.targets[k].value)
      << ", tolerance: " << fmt9(cfg.targets[k].tolerance) << ", figure: " << fmt9(e.result.figures[k]) << "}\n";
  if (!f) throw Error(path + ": write failed");
}

}  // namespace

int calibrate_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  RunnerOptions runner;
  try {
    args = parse_args(raw, {"out", "jobs", "scheduler"});
    if (args.positional.size() != 1) throw std::invalid_argument("calibrate needs TARGETS.yaml");
    runner.jobs = static_cast<int>(args.integer("jobs", 1, 1));
    runner.scheduler = args.value("scheduler", "");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem calibrate: %s\n", e.what());
    return kExitUsage;
  }
  try {
    const cal::TargetsConfig cfg = cal::load_targets_file(args.positional[0]);
    const std::vector<double> pressures = check_against_scene(cfg);
    const std::string out = std::filesystem::absolute(
        args.value("out", "out/calibrate_" + std::filesystem::path(args.positional[0]).stem().string())).string();
    std::filesystem::create_directories(out);
    runner.work_dir = out + "/runner";
    std::printf("calibrate %s: %s test of %s, %zu parameter(s), %zu target(s), %s, at most %d evaluations; runner: %s\n",
                cfg.source.c_str(), cfg.test.c_str(), cfg.scene.c_str(), cfg.parameters.size(), cfg.targets.size(),
                cfg.optimiser.algorithm.c_str(), cfg.optimiser.max_evaluations,
                runner.scheduler.empty() ? (std::to_string(runner.jobs) + " local process(es)").c_str()
                                         : ("Dask at " + runner.scheduler).c_str());
    std::fflush(stdout);
    LabtestEvaluator evaluator(cfg, pressures, out, runner);
    const std::string history_path = out + "/calibration_history.csv";
    std::vector<cal::Evaluation> seen;
    const cal::CalibrationResult res = cal::calibrate(
        cfg, [&](const std::vector<std::vector<double>>& pts) { return evaluator(pts); },
        [&](const cal::Evaluation& e) {
          std::printf("  %3d %-7s", e.index, e.phase.c_str());
          for (std::size_t i = 0; i < e.x.size(); ++i) std::printf(" %s=%.6g", cfg.parameters[i].name.c_str(), e.x[i]);
          if (e.result.ok) {
            for (std::size_t k = 0; k < e.result.figures.size(); ++k)
              std::printf(" | %s %.5g", cal::property_name(cfg.targets[k].property), e.result.figures[k]);
            std::printf(" | objective %.4g | %.1f s%s\n", e.objective, e.result.wall_s, e.cached ? " (cached)" : "");
          } else {
            std::printf(" | failed: %s\n", e.result.error.c_str());
          }
          std::fflush(stdout);
          seen.push_back(e);
          cal::write_history_csv(history_path, cfg, seen);  // kept current: a stopped run keeps its history
        });
    cal::write_history_csv(history_path, cfg, res.history);
    std::printf("  wrote %s\n", history_path.c_str());
    {
      std::ofstream rep(out + "/calibration_report.txt");
      rep << res.report;
    }
    const std::string result_path = out + "/calibration_result.yaml";
    std::filesystem::remove(result_path);  // an earlier run's result must not stand for this one
    if (res.status == cal::Status::reached) {
      write_result_yaml(result_path, cfg, res.history[res.best]);
      std::printf("%s  wrote %s\n", res.report.c_str(), result_path.c_str());
      return 0;
    }
    std::fprintf(stderr, "soil_dem calibrate: %s: %s", cfg.source.c_str(),
                 res.status == cal::Status::unreachable ? "a target is out of the model's reach:\n" : "");
    std::fputs(res.report.c_str(), stderr);
    std::fputs("soil_dem calibrate: no result written (history and report only)\n", stderr);
    if (res.status == cal::Status::unreachable) return kExitBadInput;
    if (res.status == cal::Status::failed) return kExitStopped;
    return kExitNotReached;
  } catch (const Error& e) {
    std::fprintf(stderr, "soil_dem calibrate: error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace soil_dem::cli
