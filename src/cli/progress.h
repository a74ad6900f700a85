// Progress display for long runs: a redrawn bar on a terminal, a plain line every few seconds
// otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstdio>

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

}  // namespace soil_dem::cli
