// The dig figures of a run (metrics::DigFigures, one set per tool) as a small YAML file,
// `dig_summary.yaml` beside the run's other outputs, for scripts and studies to read instead of
// recomputing them:
//   tools:
//     <tool name>: {draft_peak_step_N: ..., draft_peak_interval_N: ..., ...}
// Keys carry their units (DigFigures::named()); NaN is written as .nan.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/metrics/dig_metrics.h"

namespace soil_dem::io {

// Throws Error naming the path when it cannot be written.
void write_dig_summary(const std::string& path, const std::vector<std::string>& tool_names,
                       const std::vector<metrics::DigFigures>& figures);

}  // namespace soil_dem::io
