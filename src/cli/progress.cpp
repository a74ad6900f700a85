#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <string>

namespace soil_dem::cli {

Progress::Progress(double end_time, FILE* out)
    : end_time_(end_time), out_(out), tty_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

double Progress::wall_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(double sim_time, long steps) {
  if ((steps & 63) != 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.2 : 5.0)) return;
  last_ = now;
  draw(sim_time, steps, false);
}

void Progress::done(double sim_time, long steps) { draw(sim_time, steps, true); }

void Progress::draw(double sim_time, long steps, bool final) {
  const double wall = wall_seconds();
  const double frac = end_time_ > 0 ? std::clamp(sim_time / end_time_, 0.0, 1.0) : 1.0;
  const double rtf = wall > 0 ? sim_time / wall : 0.0;  // simulated seconds per wall second
  const double eta = frac > 0 ? wall * (1.0 - frac) / frac : 0.0;
  char line[256];
  if (tty_) {
    const int width = 30, filled = static_cast<int>(frac * width);
    std::string bar(filled, '#');
    bar.resize(width, '-');
    std::snprintf(line, sizeof line, "\r[%s] %5.1f%%  t=%.4g/%.4g s  wall %.1f s  RTF %.3g  ETA %.0f s ",
                  bar.c_str(), 100 * frac, sim_time, end_time_, wall, rtf, eta);
    std::fputs(line, out_);
    if (final) std::fputc('\n', out_);
  } else {
    std::snprintf(line, sizeof line,
                  "progress: %5.1f%%  t=%.4g/%.4g s  step %ld  wall %.1f s  RTF %.3g  ETA %.0f s\n",
                  100 * frac, sim_time, end_time_, steps, wall, rtf, eta);
    std::fputs(line, out_);
  }
  std::fflush(out_);
}

PhasePrinter::PhasePrinter(FILE* out) : out_(out), tty_(isatty(fileno(out)) != 0) {}

bool PhasePrinter::operator()(const PhaseProgress& p) {
  const auto now = std::chrono::steady_clock::now();
  if (p.phase != phase_) {
    if (open_line_) std::fputc('\n', out_);
    open_line_ = false;
    phase_ = p.phase;
    phase_start_ = now;
    last_ = now - std::chrono::hours(1);  // the first report of a phase is shown at once
  }
  if (std::chrono::duration<double>(now - last_).count() >= (tty_ ? 0.2 : 5.0)) {
    last_ = now;
    draw(p);
  }
  return true;
}

void PhasePrinter::draw(const PhaseProgress& p) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - phase_start_).count();
  const std::string line = format_progress(p, wall);
  // A shorter line than the last must blank the rest of it on a terminal.
  if (tty_) std::fprintf(out_, "\r%-100s", line.c_str());
  else std::fprintf(out_, "%s\n", line.c_str());
  open_line_ = tty_;
  std::fflush(out_);
}

void PhasePrinter::done() {
  if (open_line_) std::fputc('\n', out_);
  open_line_ = false;
  std::fflush(out_);
}

}  // namespace soil_dem::cli
