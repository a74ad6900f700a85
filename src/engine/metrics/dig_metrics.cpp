#include "soil_dem/metrics/dig_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace soil_dem::metrics {

std::vector<std::pair<std::string, double>> DigFigures::named() const {
  return {{"draft_peak_step_N", draft_peak_step_N},
          {"draft_peak_step_time_s", draft_peak_step_time_s},
          {"draft_peak_interval_N", draft_peak_interval_N},
          {"draft_peak_interval_time_s", draft_peak_interval_time_s},
          {"draft_interval_s", draft_interval_s},
          {"draft_mean_in_soil_N", draft_mean_in_soil_N},
          {"time_in_soil_s", time_in_soil_s},
          {"vertical_peak_step_N", vertical_peak_step_N},
          {"simulated_s", simulated_s},
          {"work_J", work_J},
          {"fill_count", static_cast<double>(fill_count)},
          {"fill_mass_kg", fill_mass_kg},
          {"fill_solid_volume_m3", fill_solid_volume_m3},
          {"fill_bulk_volume_m3", fill_bulk_volume_m3},
          {"fill_ratio_struck", fill_ratio_struck},
          {"fill_ratio_heaped", fill_ratio_heaped},
          {"energy_per_solid_volume_J_m3", energy_per_solid_volume_J_m3},
          {"energy_per_bulk_volume_J_m3", energy_per_bulk_volume_J_m3}};
}

double energy_per_volume(double work_J, double volume_m3) {
  return volume_m3 > 0 ? work_J / volume_m3 : std::numeric_limits<double>::quiet_NaN();
}

double tool_power(const Vec3& force_world, const Vec3& torque_world, const Vec3& v_world, const Vec3& w_world) {
  return -(force_world.dot(v_world) + torque_world.dot(w_world));
}

DigMetrics::DigMetrics(double interval_s) : interval_(interval_s > 0 ? interval_s : 0.01) { reset(); }

void DigMetrics::reset() {
  f_ = DigFigures{};
  f_.draft_interval_s = interval_;
  sum_in_soil_ = 0;
  t_begin_ = -1;
  bin_start_ = bin_sum_ = bin_time_ = 0;
  bin_ = 0;
}

void DigMetrics::close_bin() {
  // A last interval shorter than half the others is too noisy a mean to stand beside them.
  if (bin_time_ >= 0.5 * interval_) {
    const double mean = bin_sum_ / bin_time_;
    if (mean > f_.draft_peak_interval_N) {
      f_.draft_peak_interval_N = mean;
      f_.draft_peak_interval_time_s = bin_start_ + 0.5 * bin_time_;
    }
  }
}

void DigMetrics::sample(double t_s, double dt_s, const Vec3& force_world, bool in_contact) {
  const double h = std::hypot(force_world.x(), force_world.y());
  if (t_begin_ < 0) {
    t_begin_ = t_s - dt_s;
    bin_start_ = t_begin_;
  }
  f_.simulated_s = t_s - t_begin_;
  if (h > f_.draft_peak_step_N) {
    f_.draft_peak_step_N = h;
    f_.draft_peak_step_time_s = t_s;
  }
  f_.vertical_peak_step_N = std::max(f_.vertical_peak_step_N, std::abs(force_world.z()));
  if (in_contact) {
    sum_in_soil_ += h * dt_s;
    f_.time_in_soil_s += dt_s;
  }
  // Intervals are laid from the first step's start; a step belongs to the one holding its end
  // (one ending on a boundary to the interval it closes).
  const long bin = std::max(0L, static_cast<long>(std::ceil((t_s - t_begin_) / interval_ - 1e-9)) - 1);
  if (bin != bin_) {
    close_bin();
    bin_ = bin;
    bin_start_ = t_begin_ + interval_ * static_cast<double>(bin);
    bin_sum_ = bin_time_ = 0;
  }
  bin_sum_ += h * dt_s;
  bin_time_ += dt_s;
}

// Every member sample() changes, in the order of running_sums(); the bin index follows them as a
// double (it holds an integer exactly).
std::vector<std::pair<const char*, double*>> DigMetrics::fields() {
  return {{"draft_peak_step_N", &f_.draft_peak_step_N},
          {"draft_peak_step_time_s", &f_.draft_peak_step_time_s},
          {"draft_peak_interval_N", &f_.draft_peak_interval_N},
          {"draft_peak_interval_time_s", &f_.draft_peak_interval_time_s},
          {"time_in_soil_s", &f_.time_in_soil_s},
          {"vertical_peak_step_N", &f_.vertical_peak_step_N},
          {"simulated_s", &f_.simulated_s},
          {"sum_in_soil_N_s", &sum_in_soil_},
          {"t_begin_s", &t_begin_},
          {"bin_start_s", &bin_start_},
          {"bin_sum_N_s", &bin_sum_},
          {"bin_time_s", &bin_time_}};
}

std::vector<std::pair<std::string, double>> DigMetrics::running_sums() const {
  DigMetrics copy = *this;
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [name, p] : copy.fields()) out.emplace_back(name, *p);
  out.emplace_back("bin", static_cast<double>(bin_));
  return out;
}

void DigMetrics::restore(const std::vector<std::pair<std::string, double>>& sums) {
  const auto fields = this->fields();
  if (sums.size() != fields.size() + 1) throw Error("dig metrics: " + std::to_string(sums.size()) + " running sums, expected " + std::to_string(fields.size() + 1));
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (sums[k].first != fields[k].first)
      throw Error("dig metrics: running sum " + std::to_string(k) + " is '" + sums[k].first + "', expected '" +
                  fields[k].first + "'");
    *fields[k].second = sums[k].second;
  }
  if (sums.back().first != "bin") throw Error("dig metrics: the last running sum is '" + sums.back().first + "', expected 'bin'");
  bin_ = static_cast<long>(sums.back().second);
}

DigFigures DigMetrics::figures(double work_J, const tool::FillResult& fill) const {
  DigMetrics open = *this;  // the current interval counts as if it closed now
  open.close_bin();
  DigFigures f = open.f_;
  f.draft_mean_in_soil_N = f.time_in_soil_s > 0 ? sum_in_soil_ / f.time_in_soil_s : 0.0;
  f.work_J = work_J;
  f.fill_count = fill.count;
  f.fill_mass_kg = fill.mass;
  f.fill_solid_volume_m3 = fill.solid_volume;
  f.fill_bulk_volume_m3 = fill.bulk_volume;
  f.fill_ratio_struck = fill.ratio_struck;
  f.fill_ratio_heaped = fill.ratio_heaped;
  f.energy_per_solid_volume_J_m3 = energy_per_volume(work_J, fill.solid_volume);
  f.energy_per_bulk_volume_J_m3 = energy_per_volume(work_J, fill.bulk_volume);
  return f;
}

}  // namespace soil_dem::metrics
