// Dig figures ("Excavator buckets" n.d., sections 4.2-4.4; docs/references.md), computed in this
// one place for the CLI's summary, the node's log and topics, and the files the scripts read
// (scripts/soil_dem_log.py reads them back, it does not recompute them). Each figure is named by
// what it is:
//
//   draft force          magnitude of the horizontal (world x-y) part of the force of the soil on
//                        the tool: the component opposing the horizontal motion while the bucket
//                        drags, and needing no choice of direction while it curls or stands;
//   draft_peak_step      the largest per-step value (one engine step: the sharpest, noisiest peak);
//   draft_peak_interval  the largest mean over consecutive fixed intervals (interval_s, 0.01 s by
//                        default: the 100 Hz means a force sensor or the node's log would show);
//   draft_mean_in_soil   the time-weighted mean over the steps with at least one tool contact;
//   vertical_peak_step   the largest per-step |F_z|;
//   work                 of the tool on the soil since the run began (J);
//   energy per volume    work over the fill's solid (or bulk) volume at the end (J/m^3).
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/fill.h"

namespace soil_dem::metrics {

struct DigFigures {
  double draft_peak_step_N = 0;
  double draft_peak_step_time_s = 0;       // end of that step
  double draft_peak_interval_N = 0;
  double draft_peak_interval_time_s = 0;   // middle of that interval
  double draft_interval_s = 0;
  double draft_mean_in_soil_N = 0;
  double time_in_soil_s = 0;               // simulated time with tool contacts
  double vertical_peak_step_N = 0;
  double simulated_s = 0;                  // time sampled
  double work_J = 0;
  long fill_count = 0;
  double fill_mass_kg = 0;
  double fill_solid_volume_m3 = 0;
  double fill_bulk_volume_m3 = 0;
  double fill_ratio_struck = 0;
  double fill_ratio_heaped = 0;
  double energy_per_solid_volume_J_m3 = 0;  // NaN with an empty fill
  double energy_per_bulk_volume_J_m3 = 0;   // NaN without a bulk volume

  // Every figure as (name with its unit, value), in a fixed order: the keys of the summary files
  // and of the node log's "dig:" attributes.
  std::vector<std::pair<std::string, double>> named() const;
};

// Work (J) per volume (m^3); NaN when the volume is not positive.
double energy_per_volume(double work_J, double volume_m3);

// Power (W) of a tool on the soil now: -(F . v + tau . omega), where F and tau (about the body
// origin, world axes) are the soil's load on the tool and v, omega the body origin's velocity
// and the angular velocity (world frame): the load on the soil is the opposite of the soil's.
double tool_power(const Vec3& force_world, const Vec3& torque_world, const Vec3& v_world, const Vec3& w_world);

// Accumulates the force figures of one tool step by step.
class DigMetrics {
 public:
  explicit DigMetrics(double interval_s = 0.01);
  // One engine step of length dt_s ending at time t_s: the force of the particles on the tool
  // (world frame, z up) and whether the tool touched any particle in the step.
  void sample(double t_s, double dt_s, const Vec3& force_world, bool in_contact);
  void reset();
  // The force figures so far, with the work and fill given (the tool's state at the end).
  DigFigures figures(double work_J, const tool::FillResult& fill) const;
  double interval() const { return interval_; }
  // What sample() has gathered, as (name, value) in a fixed order, so a checkpoint
  // (io/checkpoint.h) carries it and restore() puts it back exactly. restore() throws
  // soil_dem::Error when the names are not those of running_sums().
  std::vector<std::pair<std::string, double>> running_sums() const;
  void restore(const std::vector<std::pair<std::string, double>>& sums);

 private:
  double interval_;
  DigFigures f_;
  double sum_in_soil_ = 0;     // N s
  double t_begin_ = -1;        // s, start of the first sampled step (-1: none yet)
  long bin_ = 0;               // index of the current interval
  double bin_start_ = 0;       // s, start of the current interval
  double bin_sum_ = 0;         // N s in the current interval
  double bin_time_ = 0;        // s sampled in the current interval
  void close_bin();
  std::vector<std::pair<const char*, double*>> fields();  // of running_sums(), but the bin index
};

}  // namespace soil_dem::metrics
