// Dig figures for the `run` summary (seed 002, sections 4.2-4.4): peak and mean draft force of
// each tool, and the energy per excavated volume (work of the tool on the soil divided by the
// solid volume of the particles in its cavity at the end). Accumulated in the CLI's run loop from
// what the engine records per step; the engine itself keeps no such statistics.
//
// Draft force here is the magnitude of the horizontal (x-y) part of the force of the particles on
// the tool. That equals the component opposing the horizontal motion when the bucket drags along
// its path, and it needs no choice of direction while the bucket curls or stands still. The mean
// is over the steps in which the tool has at least one particle contact (so time in the air does
// not dilute it); the peak is over all steps.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem::cli {

struct DraftStats {
  double peak_N = 0;        // largest horizontal force magnitude seen
  double peak_time_s = 0;   // simulated time of that peak
  double sum_N = 0;         // sum of the horizontal force magnitude over contact steps
  long contact_steps = 0;   // steps with at least one tool contact
  long steps = 0;           // all steps sampled

  // One step's record: force of the particles on the tool (world frame, z up), whether the tool
  // touched any particle in that step, and the simulated time at the end of the step.
  void sample(const Vec3& force_world, bool in_contact, double time_s) {
    const double h = std::hypot(force_world.x(), force_world.y());
    ++steps;
    if (h > peak_N) {
      peak_N = h;
      peak_time_s = time_s;
    }
    if (in_contact) {
      sum_N += h;
      ++contact_steps;
    }
  }
  // Mean horizontal force over the contact steps; 0 if the tool never touched the soil.
  double mean_N() const { return contact_steps > 0 ? sum_N / static_cast<double>(contact_steps) : 0; }
};

// Work (J) per excavated solid volume (m^3); NaN when nothing was excavated.
inline double energy_per_volume(double work_J, double solid_volume_m3) {
  return solid_volume_m3 > 0 ? work_J / solid_volume_m3 : std::nan("");
}

// One DraftStats per tool, in the order of Simulation::tools().
class DigReport {
 public:
  explicit DigReport(std::size_t tool_count) : draft_(tool_count) {}
  void sample(std::size_t tool, const Vec3& force_world, std::size_t contacts, double time_s) {
    draft_.at(tool).sample(force_world, contacts > 0, time_s);
  }
  const DraftStats& draft(std::size_t tool) const { return draft_.at(tool); }
  std::size_t tool_count() const { return draft_.size(); }

 private:
  std::vector<DraftStats> draft_;
};

}  // namespace soil_dem::cli
