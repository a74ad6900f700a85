#include "soil_dem/io/tool_series_writer.h"

#include "soil_dem/metrics/dig_metrics.h"

#include <hdf5.h>

#include "h5.h"

#include <array>
#include <cmath>
#include <type_traits>

#include "soil_dem/sim/simulation.h"

namespace soil_dem::io {

static_assert(std::is_same_v<hid_t, std::int64_t>, "hid_t is passed as std::int64_t");

struct ToolSeriesWriter::Impl {
  explicit Impl(const std::string& path) : hdf(path) {}
  h5::File hdf;
  hid_t file = H5I_INVALID_HID;
  struct Tool {
    h5::Id group;
    h5::Id row_count;
    std::vector<h5::Column> columns;  // in the order of write()
  };
  std::vector<Tool> tools;
};

namespace {

struct ColumnSpec {
  const char* name;
  hsize_t cols;
  const char* units;
  bool integer;
};

// The series' columns in the order of write().
const std::vector<ColumnSpec>& column_specs() {
  static const std::vector<ColumnSpec> specs = {
      {"time", 0, "s", false},
      {"position", 3, "m", false},
      {"orientation", 4, "1", false},
      {"force", 3, "N", false},
      {"force_body", 3, "N", false},
      {"mean_force", 3, "N", false},
      {"mean_force_body", 3, "N", false},
      {"torque", 3, "N m", false},
      {"torque_body", 3, "N m", false},
      {"mean_torque", 3, "N m", false},
      {"mean_torque_body", 3, "N m", false},
      {"mean_duration", 0, "s", false},
      {"work", 0, "J", false},
      {"power", 0, "W", false},
      {"fill_count", 0, "1", true},
      {"fill_mass", 0, "kg", false},
      {"fill_solid_volume", 0, "m^3", false},
      {"fill_bulk_volume", 0, "m^3", false},
      {"fill_ratio_struck", 0, "1", false},
      {"fill_ratio_heaped", 0, "1", false},
      {"energy_per_solid_volume", 0, "J/m^3", false},
      {"energy_per_bulk_volume", 0, "J/m^3", false}};
  return specs;
}

std::string series_group(const ToolBody& tool) { return "/tools/" + tool.name() + "/series"; }

}  // namespace

ToolSeriesWriter::ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, double interval)
    : impl_(std::make_unique<Impl>(path)), means_(sim.tools().size()) {
  Impl& m = *impl_;
  const h5::File& h = m.hdf;
  m.file = file;
  for (std::size_t k = 0; k < sim.tools().size(); ++k) {
    const ToolBody& tool = sim.tools()[k];
    Impl::Tool t;
    t.group = h.create_group(file, series_group(tool));
    h.attr(t.group, "interval_s", interval);
    const tool::CavityTest* cavity = sim.tool_cavity(k);
    const double struck = cavity ? cavity->struck_capacity() : 0.0, heaped = cavity ? cavity->heaped_capacity() : 0.0;
    h.attr(t.group, "struck_capacity_m3", struck);
    h.attr(t.group, "heaped_capacity_m3", heaped);
    t.row_count = h.counter(t.group, "row_count");
    for (const ColumnSpec& c : column_specs()) t.columns.emplace_back(h, t.group, c.name, c.cols, c.units, c.integer);
    h.attr(t.columns[1].id(), "frame", "world");
    h.attr(t.columns[2].id(), "order", "w x y z");
    h.attr(t.columns[2].id(), "frame", "world <- body");
    // The frames in the names; the torques' point stated, since a wrench "in the world frame" is
    // often taken about the world origin (the ROS node's ~bucket_wrench_world is).
    for (std::size_t c = 3; c < 11; ++c) {
      const bool body = (c - 3) % 2 == 1, torque = c >= 7;
      h.attr(t.columns[c].id(), "frame", body ? "body" : "world");
      if (torque) h.attr(t.columns[c].id(), "reference_point", "tool body origin (bucket link origin)");
    }
    m.tools.push_back(std::move(t));
  }
  h.ok(H5Fflush(file, H5F_SCOPE_LOCAL), "H5Fflush");
}

ToolSeriesWriter::ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, long rows)
    : impl_(std::make_unique<Impl>(path)), means_(sim.tools().size()), rows_(rows) {
  Impl& m = *impl_;
  const h5::File& h = m.hdf;
  m.file = file;
  for (const ToolBody& tool : sim.tools()) {
    Impl::Tool t;
    t.group = h.open_group(file, series_group(tool));
    t.row_count = h.counter(t.group, "row_count", rows);
    for (const ColumnSpec& c : column_specs())
      t.columns.emplace_back(h, t.group, c.name, c.cols, static_cast<hsize_t>(rows), c.integer);
    m.tools.push_back(std::move(t));
  }
  h.ok(H5Fflush(file, H5F_SCOPE_LOCAL), "H5Fflush");
}

ToolSeriesWriter::~ToolSeriesWriter() { close(); }

void ToolSeriesWriter::close() {
  if (impl_) impl_->tools.clear();
}

void ToolSeriesWriter::accumulate(const Simulation& sim, double dt) {
  for (std::size_t k = 0; k < means_.size() && k < sim.tools().size(); ++k) {
    const ToolBody& t = sim.tools()[k];
    means_[k].add(t.force_world, t.torque_world, t.state().T_world_body, dt);
  }
}

void ToolSeriesWriter::restart_means() {
  for (tool::WrenchAverager& a : means_) a.reset();
}

std::int64_t ToolSeriesWriter::group(std::size_t k) const {
  if (k >= impl_->tools.size())
    throw Error(impl_->hdf.path() + ": no open series of tool " + std::to_string(k) + " (closed, or no such tool)");
  return impl_->tools[k].group.get();
}

void ToolSeriesWriter::write(const Simulation& sim) {
  write(sim, sim.time(), [&sim](std::size_t k) { return sim.tool_fill(k); });
}

void ToolSeriesWriter::write(const Simulation& sim, double time, const FillOf& fill_of) {
  Impl& m = *impl_;
  if (m.tools.empty() && !means_.empty()) throw Error(m.hdf.path() + ": tool series are closed");
  if (sim.tools().size() != m.tools.size()) throw Error(m.hdf.path() + ": the number of tools changed during the run");
  for (std::size_t k = 0; k < m.tools.size(); ++k) {
    const ToolBody& tool = sim.tools()[k];
    Impl::Tool& t = m.tools[k];
    const tool::WrenchAverager& a = means_[k];
    const Eigen::Isometry3d& T = tool.state().T_world_body;
    const Eigen::Matrix3d Rt = T.linear().transpose();
    const Eigen::Quaterniond q(T.linear());
    const tool::FillResult fill = fill_of(k);
    auto v3 = [](const Vec3& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
    const double duration = a.duration(), work = tool.work;
    const double power =
        metrics::tool_power(tool.force_world, tool.torque_world, tool.state().v_world, tool.state().w_world);
    const std::array<double, 4> quat{q.w(), q.x(), q.y(), q.z()};
    const std::array<std::array<double, 3>, 9> vecs{
        v3(T.translation()),         v3(tool.force_world),        v3(Rt * tool.force_world),
        v3(a.mean_force_world()),    v3(a.mean_force_body()),     v3(tool.torque_world),
        v3(Rt * tool.torque_world),  v3(a.mean_torque_world()),   v3(a.mean_torque_body())};
    const double per_solid = metrics::energy_per_volume(work, fill.solid_volume);
    const double per_bulk = metrics::energy_per_volume(work, fill.bulk_volume);
    const std::int64_t count = fill.count;
    std::size_t c = 0;
    t.columns[c++].append(&time);
    t.columns[c++].append(vecs[0].data());
    t.columns[c++].append(quat.data());
    for (int i : {1, 2, 3, 4, 5, 6, 7, 8}) t.columns[c++].append(vecs[i].data());
    t.columns[c++].append(&duration);
    t.columns[c++].append(&work);
    t.columns[c++].append(&power);
    t.columns[c++].append(&count);
    for (const double v : {fill.mass, fill.solid_volume, fill.bulk_volume, fill.ratio_struck, fill.ratio_heaped,
                           per_solid, per_bulk})
      t.columns[c++].append(&v);
    const std::int64_t rows = rows_ + 1;
    m.hdf.set_counter(t.row_count, rows, "row_count");
    means_[k].reset();
  }
  ++rows_;
  m.hdf.ok(H5Fflush(m.file, H5F_SCOPE_LOCAL), "H5Fflush");
}

}  // namespace soil_dem::io
