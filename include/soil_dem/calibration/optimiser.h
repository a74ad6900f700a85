// The calibration loop: the bracket (the bounds' corners, one parallel batch) tells which targets
// the model can reach and gives the first guess; NLopt's derivative-free local search then moves
// the parameters until every target is within its tolerance or the budget is spent. Runs of the
// model are the caller's (BatchEvaluator); points already evaluated are answered from a cache.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "soil_dem/calibration/targets.h"

namespace soil_dem::calibration {

// One model evaluation: the figures of every target (same order as TargetsConfig::targets).
struct EvalResult {
  bool ok = false;
  std::string error;             // why not ok (the run's own message)
  std::vector<double> figures;   // per target, in the target's unit
  double wall_s = 0;             // s, wall time of the evaluation's runs
};

// Evaluates every point of a batch (parameter values in their own units), independently: the
// caller may run them in parallel.
using BatchEvaluator = std::function<std::vector<EvalResult>(const std::vector<std::vector<double>>& points)>;

struct Evaluation {
  int index = 0;                // 0-based, in the order they were asked for
  std::string phase;            // "bracket" or "search"
  std::vector<double> x;        // parameter values
  EvalResult result;
  double objective = 0;         // mean of ((figure - value) / tolerance)^2 over the targets
  bool cached = false;          // answered from an earlier identical point
};

enum class Status { reached, unreachable, not_reached, failed };

struct CalibrationResult {
  Status status = Status::failed;
  std::vector<Evaluation> history;
  int best = -1;               // index into history of the lowest objective, -1 when none ran
  std::string report;          // human-readable: what was found or why not
};

// Mean squared error in tolerances; every target within its tolerance <=> reached().
double objective(const TargetsConfig& cfg, const std::vector<double>& figures);
bool reached(const TargetsConfig& cfg, const std::vector<double>& figures);

CalibrationResult calibrate(const TargetsConfig& cfg, const BatchEvaluator& evaluate,
                            const std::function<void(const Evaluation&)>& on_evaluation = {});

// History as CSV: index, phase, parameters, figures, objective, wall time, cached, error.
void write_history_csv(const std::string& path, const TargetsConfig& cfg, const std::vector<Evaluation>& history);

}  // namespace soil_dem::calibration
