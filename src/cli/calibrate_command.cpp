// soil_dem calibrate TARGETS.yaml: fits micro parameters so that one or several lab tests
// reproduce target macro properties (docs/calibration.md). Each evaluation runs every test (one
// `soil_dem labtest` run each, per confining pressure for the element tests), each in its own
// folder, through the job runner (local processes or Dask); the figures are read back from the
// runs' property files as the property table (calibration/properties.h) says.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "commands.h"
#include "job_runner.h"
#include "options.h"
#include "soil_dem/calibration/figures.h"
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

std::string log_tail(const std::string& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find("error") != std::string::npos || line.find("stopped") != std::string::npos) last = line;
  return last.empty() ? "see " + path : last + " (" + path + ")";
}

// What the scene check learnt about one test: the values its runs are split over (none: one run).
struct TestPlan {
  cal::Condition split = cal::Condition::none;
  std::vector<double> split_values;
};

std::string split_dir(cal::Condition c, double v) {
  if (c == cal::Condition::confining_pressure) return fmt9(v * 1e-3) + "kPa";
  return std::string(cal::condition_spec(c).key) + "_" + fmt9(v);
}

// Every test of a parameter point, one job per test (per confining pressure for the element
// tests), all points' jobs in one batch of the runner; the figures are read back from the runs'
// files through the property table.
class LabtestEvaluator {
 public:
  LabtestEvaluator(const cal::TargetsConfig& cfg, std::vector<TestPlan> plans, std::string out_dir, RunnerOptions runner)
      : cfg_(cfg), plans_(std::move(plans)), out_(std::move(out_dir)), runner_(std::move(runner)),
        exe_(self_executable()) {}

  std::vector<cal::EvalResult> operator()(const std::vector<std::vector<double>>& points) {
    std::vector<Job> jobs;
    struct Slot {
      std::size_t point, test;
      std::string dir;
    };
    std::vector<Slot> slots;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string run_dir = out_ + "/runs/" + std::to_string(counter_++);
      for (std::size_t t = 0; t < cfg_.tests.size(); ++t) {
        const cal::TestSpec& test = cfg_.tests[t];
        const TestPlan& plan = plans_[t];
        std::vector<std::optional<double>> splits;
        if (plan.split == cal::Condition::none) splits.push_back(std::nullopt);
        for (double v : plan.split_values) splits.push_back(v);
        for (const auto& v : splits) {
          const std::string dir = run_dir + "/" + test.name + (v ? "/" + split_dir(plan.split, *v) : "");
          Job j;
          j.argv = {exe_, "labtest", test.kind, test.scene, "--out", dir, "--threads", std::to_string(cfg_.threads)};
          for (const std::string& s : cfg_.sets) j.argv.insert(j.argv.end(), {"--set", s});
          for (const std::string& s : test.sets) j.argv.insert(j.argv.end(), {"--set", s});
          for (std::size_t i = 0; i < points[k].size(); ++i)
            j.argv.insert(j.argv.end(), {"--set", cfg_.parameters[i].key + "=" + fmt9(points[k][i])});
          if (v)
            j.argv.insert(j.argv.end(), {"--set", std::string(cal::condition_spec(plan.split).scene_key) + "=[" + fmt9(*v) + "]"});
          j.log = dir + "/labtest.log";
          jobs.push_back(j);
          slots.push_back({k, t, dir});
        }
      }
    }
    const std::vector<JobResult> done = run_jobs(jobs, runner_);
    std::vector<cal::EvalResult> out(points.size());
    for (auto& r : out) r.ok = true;
    std::vector<std::vector<std::vector<std::string>>> dirs(points.size(),
                                                            std::vector<std::vector<std::string>>(cfg_.tests.size()));
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      cal::EvalResult& r = out[slots[j].point];
      r.wall_s = std::max(r.wall_s, done[j].wall_s);
      dirs[slots[j].point][slots[j].test].push_back(slots[j].dir);
      if (done[j].exit_code != 0 && r.ok) {
        r.ok = false;
        r.error = cfg_.tests[slots[j].test].name + ": labtest exit code " + std::to_string(done[j].exit_code) + ": " +
                  log_tail(jobs[j].log);
      }
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      cal::EvalResult& r = out[k];
      if (!r.ok) continue;
      try {
        for (const cal::Target& t : cfg_.targets)
          r.figures.push_back(cal::figure_at(*t.property, t.condition, cal::property_rows(*t.property, dirs[k][t.test])));
      } catch (const std::exception& e) {
        r.ok = false;
        r.error = e.what();
        r.figures.clear();
      }
    }
    return out;
  }

 private:
  const cal::TargetsConfig& cfg_;
  std::vector<TestPlan> plans_;
  std::string out_;
  RunnerOptions runner_;
  std::string exe_;
  int counter_ = 0;
};

std::string list_text(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + fmt9(x);
  return s;
}

// Every test's scene must load with its overrides and describe its kind; every parameter at each
// bound must give a valid scene of every test; every target's condition must be one the scene
// runs (a pressure of its list, an amplitude within its span): caught here, before any run.
std::vector<TestPlan> check_against_scenes(const cal::TargetsConfig& cfg) {
  std::vector<TestPlan> plans;
  for (std::size_t t = 0; t < cfg.tests.size(); ++t) {
    const cal::TestSpec& test = cfg.tests[t];
    const std::string at = cfg.test_list ? "tests." + std::to_string(t) + " (" + test.name + ")" : "scene";
    std::vector<std::string> sets = cfg.sets;
    sets.insert(sets.end(), test.sets.begin(), test.sets.end());
    scene::SceneConfig base;
    try {
      base = scene::load_scene_file(test.scene, sets);
    } catch (const Error& e) {
      throw Error(cfg.source + ": " + at + ": " + e.what());
    }
    if (!base.labtest) throw Error(cfg.source + ": " + at + ": '" + test.scene + "' has no labtest section");
    if (labtest::kind_name(base.labtest->kind) != test.kind)
      throw Error(cfg.source + ": " + (cfg.test_list ? "tests." + std::to_string(t) + ".kind" : std::string("test")) +
                  ": the scene describes a " + labtest::kind_name(base.labtest->kind) + " test, not " + test.kind);
    for (std::size_t i = 0; i < cfg.parameters.size(); ++i) {
      const cal::Parameter& p = cfg.parameters[i];
      for (double v : {p.min, p.max}) {
        std::vector<std::string> with = sets;
        with.push_back(p.key + "=" + fmt9(v));
        try {
          scene::load_scene_file(test.scene, with);
        } catch (const Error& e) {
          throw Error(cfg.source + ": parameters." + std::to_string(i) + " (" + p.name + "): the scene " +
                      (cfg.tests.size() > 1 ? "of test " + test.name + " " : "") + "rejects " + p.key + " = " +
                      fmt9(v) + ": " + e.what());
        }
      }
    }
    TestPlan plan;
    plan.split = cal::split_condition(test.kind);
    plan.split_values = cal::scene_condition_values(*base.labtest, plan.split);
    for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
      const cal::Target& tg = cfg.targets[k];
      if (tg.test != t || !tg.condition) continue;
      const cal::ConditionSpec& cs = cal::condition_spec(tg.property->condition);
      const std::vector<double> vs = cal::scene_condition_values(*base.labtest, tg.property->condition);
      const std::string key = cfg.source + ": targets." + std::to_string(k) + "." + cs.key + ": value " + fmt9(*tg.condition);
      if (tg.property->condition == cal::Condition::confining_pressure) {
        bool found = false;
        for (double p : vs) found = found || std::abs(p - *tg.condition) <= 1e-9 * p;
        if (!found) throw Error(key + " is not one of the scene's " + cs.scene_key + " (" + list_text(vs) + ")");
      } else if (vs.empty() || *tg.condition < vs.front() * (1 - 1e-9) || *tg.condition > vs.back() * (1 + 1e-9)) {
        // Interpolated between the measured amplitudes, never extrapolated.
        throw Error(key + " is outside the span of the scene's " + cs.scene_key + " (" + list_text(vs) + ")");
      }
    }
    plans.push_back(plan);
  }
  return plans;
}

void write_result_yaml(const std::string& path, const cal::TargetsConfig& cfg, const cal::Evaluation& e) {
  std::ofstream f(path);
  f << "# soil_dem calibrate: the parameters that reach every target (docs/calibration.md)\n";
  if (cfg.test_list) {
    f << "tests:\n";
    for (const cal::TestSpec& t : cfg.tests)
      f << "  - {name: " << t.name << ", kind: " << t.kind << ", scene: " << t.scene << "}\n";
  } else {
    f << "scene: " << cfg.tests[0].scene << "\ntest: " << cfg.tests[0].kind << "\n";
  }
  f << "evaluation: " << e.index << "\nparameters:\n";
  for (std::size_t i = 0; i < cfg.parameters.size(); ++i)
    f << "  - {name: " << cfg.parameters[i].name << ", key: " << cfg.parameters[i].key << ", value: " << fmt9(e.x[i])
      << "}\n";
  f << "targets:\n";
  for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
    const cal::Target& t = cfg.targets[k];
    f << "  - {";
    if (cfg.test_list) f << "test: " << cfg.tests[t.test].name << ", ";
    f << "property: " << t.property->name << ", value: " << fmt9(t.value) << ", tolerance: " << fmt9(t.tolerance);
    if (t.condition) f << ", " << cal::condition_spec(t.property->condition).key << ": " << fmt9(*t.condition);
    f << ", figure: " << fmt9(e.result.figures[k]) << "}\n";
  }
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
    std::vector<TestPlan> plans = check_against_scenes(cfg);
    const std::string out = std::filesystem::absolute(
        args.value("out", "out/calibrate_" + std::filesystem::path(args.positional[0]).stem().string())).string();
    std::filesystem::create_directories(out);
    runner.work_dir = out + "/runner";
    std::string tests;
    for (const cal::TestSpec& t : cfg.tests)
      tests += (tests.empty() ? "" : ", ") + (t.name == t.kind ? t.kind : t.name + " (" + t.kind + ")") + " of " + t.scene;
    std::printf("calibrate %s: %s, %zu parameter(s), %zu target(s), %s, at most %d evaluations; runner: %s\n",
                cfg.source.c_str(), tests.c_str(), cfg.parameters.size(), cfg.targets.size(),
                cfg.optimiser.algorithm.c_str(), cfg.optimiser.max_evaluations,
                runner.scheduler.empty() ? (std::to_string(runner.jobs) + " local process(es)").c_str()
                                         : ("Dask at " + runner.scheduler).c_str());
    std::fflush(stdout);
    LabtestEvaluator evaluator(cfg, std::move(plans), out, runner);
    const std::string history_path = out + "/calibration_history.csv";
    std::vector<cal::Evaluation> seen;
    const cal::CalibrationResult res = cal::calibrate(
        cfg, [&](const std::vector<std::vector<double>>& pts) { return evaluator(pts); },
        [&](const cal::Evaluation& e) {
          std::printf("  %3d %-7s", e.index, e.phase.c_str());
          for (std::size_t i = 0; i < e.x.size(); ++i) std::printf(" %s=%.6g", cfg.parameters[i].name.c_str(), e.x[i]);
          if (e.result.ok) {
            for (std::size_t k = 0; k < e.result.figures.size(); ++k)
              std::printf(" | %s%s %.5g", cfg.tests.size() > 1 ? (cfg.tests[cfg.targets[k].test].name + " ").c_str() : "",
                          cfg.targets[k].property->name, e.result.figures[k]);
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
