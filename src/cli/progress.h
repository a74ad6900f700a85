// Progress display for long runs: a redrawn bar on a terminal, a plain line every few seconds
// otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "soil_dem/core/progress.h"

namespace soil_dem::cli {

class Progress {
 public:
  Progress(double end_time, FILE* out);
  void update(double sim_time, long steps);  // cheap unless a redraw is due
  void done(double sim_time, long steps);
  double wall_seconds() const;

 private:
  void draw(double sim_time, long steps, bool final);
  double end_time_;
  FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

// The preparation phases (deposition, radius expansion, undercompaction, settles) as
// RunOptions::progress reports them: simulated time against the phase's max_time, the kinetic
// energy against the threshold that ends it, wall time and an upper bound on the time left (the
// phase may end earlier on its energy). Redrawn on a terminal, a line every few seconds otherwise.
class PhasePrinter {
 public:
  explicit PhasePrinter(FILE* out);
  bool operator()(const PhaseProgress& p);  // always true: the CLI is stopped by Ctrl-C itself
  void done();  // ends the last phase's line

 private:
  void draw(const PhaseProgress& p);
  FILE* out_;
  bool tty_;
  bool open_line_ = false;
  std::string phase_;
  std::chrono::steady_clock::time_point phase_start_, last_;
};

}  // namespace soil_dem::cli
