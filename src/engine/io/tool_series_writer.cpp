#include "soil_dem/io/tool_series_writer.h"

#include "soil_dem/metrics/dig_metrics.h"

#include <hdf5.h>

#include <array>
#include <cmath>
#include <type_traits>

#include "soil_dem/sim/simulation.h"

namespace soil_dem::io {

static_assert(std::is_same_v<hid_t, std::int64_t>, "hid_t is passed as std::int64_t");

namespace {

struct Id {
  hid_t id = H5I_INVALID_HID;
  herr_t (*closer)(hid_t) = nullptr;
  Id() = default;
  Id(hid_t i, herr_t (*c)(hid_t)) : id(i), closer(c) {}
  ~Id() { reset(); }
  Id(Id&& o) noexcept : id(o.id), closer(o.closer) { o.id = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id = o.id;
      closer = o.closer;
      o.id = H5I_INVALID_HID;
    }
    return *this;
  }
  void reset() {
    if (id >= 0 && closer) closer(id);
    id = H5I_INVALID_HID;
  }
  operator hid_t() const { return id; }
};

// One growing dataset: rows x cols (cols 0: one-dimensional).
struct Column {
  Id dataset;
  hsize_t cols = 0;
  hid_t mem_type = H5T_NATIVE_DOUBLE;
};

}  // namespace

struct ToolSeriesWriter::Impl {
  std::string path;
  hid_t file = H5I_INVALID_HID;
  struct Tool {
    Id group;
    Id row_count;
    std::vector<Column> columns;  // in the order of write()
  };
  std::vector<Tool> tools;

  [[noreturn]] void fail(const std::string& what) const {
    H5Eclear2(H5E_DEFAULT);
    throw Error(path + ": HDF5 " + what + " failed");
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void ok(herr_t r, const std::string& what) const {
    if (r < 0) fail(what);
  }
  void string_attr(hid_t loc, const char* name, const std::string& value) const {
    Id type(check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
    ok(H5Tset_size(type, value.size() + 1), "H5Tset_size");
    Id space(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    Id a(check(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), std::string("H5Acreate2 '") + name + "'"),
         H5Aclose);
    ok(H5Awrite(a, type, value.c_str()), "H5Awrite");
  }
  Id scalar_attr(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* value) const {
    Id space(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    Id a(check(H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), std::string("H5Acreate2 '") + name + "'"),
         H5Aclose);
    ok(H5Awrite(a, mem_type, value), "H5Awrite");
    return a;
  }
  Column column(hid_t group, const std::string& name, hsize_t cols, const std::string& units, bool integer = false) const {
    const int rank = cols > 0 ? 2 : 1;
    const hsize_t dims[2] = {0, cols}, maxdims[2] = {H5S_UNLIMITED, cols}, chunk[2] = {256, cols};
    Id space(check(H5Screate_simple(rank, dims, maxdims), "H5Screate_simple"), H5Sclose);
    Id dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
    ok(H5Pset_chunk(dcpl, rank, chunk), "H5Pset_chunk");
    ok(H5Pset_obj_track_times(dcpl, false), "H5Pset_obj_track_times");
    Column c;
    c.cols = cols;
    c.mem_type = integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
    c.dataset = Id(check(H5Dcreate2(group, name.c_str(), integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, space, H5P_DEFAULT,
                                    dcpl, H5P_DEFAULT),
                         "H5Dcreate2 '" + name + "'"),
                   H5Dclose);
    string_attr(c.dataset, "units", units);
    return c;
  }
  // Appends row `row` (0-based) of the dataset.
  void append(const Column& c, hsize_t row, const void* data) const {
    const int rank = c.cols > 0 ? 2 : 1;
    const hsize_t dims[2] = {row + 1, c.cols};
    ok(H5Dset_extent(c.dataset, dims), "H5Dset_extent");
    Id fspace(check(H5Dget_space(c.dataset), "H5Dget_space"), H5Sclose);
    const hsize_t start[2] = {row, 0}, count[2] = {1, c.cols};
    ok(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr), "H5Sselect_hyperslab");
    const hsize_t mdims[1] = {c.cols > 0 ? c.cols : 1};
    Id mspace(check(H5Screate_simple(1, mdims, nullptr), "H5Screate_simple"), H5Sclose);
    ok(H5Dwrite(c.dataset, c.mem_type, mspace, fspace, H5P_DEFAULT, data), "H5Dwrite");
    (void)rank;
  }
};

ToolSeriesWriter::ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, double interval)
    : impl_(std::make_unique<Impl>()), means_(sim.tools().size()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Impl& m = *impl_;
  m.path = path;
  m.file = file;
  for (std::size_t k = 0; k < sim.tools().size(); ++k) {
    const ToolBody& tool = sim.tools()[k];
    const std::string name = "/tools/" + tool.name() + "/series";
    Id lcpl(m.check(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate"), H5Pclose);
    m.ok(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group");
    Impl::Tool t;
    t.group = Id(m.check(H5Gcreate2(file, name.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2 '" + name + "'"),
                 H5Gclose);
    m.scalar_attr(t.group, "interval_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &interval);
    const tool::CavityTest* cavity = sim.tool_cavity(k);
    const double struck = cavity ? cavity->struck_capacity() : 0.0, heaped = cavity ? cavity->heaped_capacity() : 0.0;
    m.scalar_attr(t.group, "struck_capacity_m3", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &struck);
    m.scalar_attr(t.group, "heaped_capacity_m3", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &heaped);
    const std::int64_t zero = 0;
    t.row_count = m.scalar_attr(t.group, "row_count", H5T_STD_I64LE, H5T_NATIVE_INT64, &zero);
    // The order here is the order of write().
    t.columns.push_back(m.column(t.group, "time", 0, "s"));
    t.columns.push_back(m.column(t.group, "position", 3, "m"));
    t.columns.push_back(m.column(t.group, "orientation", 4, "1"));
    for (const char* f : {"force", "force_body", "mean_force", "mean_force_body"})
      t.columns.push_back(m.column(t.group, f, 3, "N"));
    for (const char* f : {"torque", "torque_body", "mean_torque", "mean_torque_body"})
      t.columns.push_back(m.column(t.group, f, 3, "N m"));
    t.columns.push_back(m.column(t.group, "mean_duration", 0, "s"));
    t.columns.push_back(m.column(t.group, "work", 0, "J"));
    t.columns.push_back(m.column(t.group, "fill_count", 0, "1", true));
    t.columns.push_back(m.column(t.group, "fill_mass", 0, "kg"));
    t.columns.push_back(m.column(t.group, "fill_solid_volume", 0, "m^3"));
    t.columns.push_back(m.column(t.group, "fill_bulk_volume", 0, "m^3"));
    t.columns.push_back(m.column(t.group, "fill_ratio_struck", 0, "1"));
    t.columns.push_back(m.column(t.group, "fill_ratio_heaped", 0, "1"));
    t.columns.push_back(m.column(t.group, "energy_per_solid_volume", 0, "J/m^3"));
    t.columns.push_back(m.column(t.group, "energy_per_bulk_volume", 0, "J/m^3"));
    m.string_attr(t.columns[2].dataset, "order", "w x y z");
    m.tools.push_back(std::move(t));
  }
  m.ok(H5Fflush(file, H5F_SCOPE_LOCAL), "H5Fflush");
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

void ToolSeriesWriter::write(const Simulation& sim) {
  Impl& m = *impl_;
  if (m.tools.empty() && !means_.empty()) throw Error(m.path + ": tool series are closed");
  if (sim.tools().size() != m.tools.size()) throw Error(m.path + ": the number of tools changed during the run");
  const hsize_t row = static_cast<hsize_t>(rows_);
  for (std::size_t k = 0; k < m.tools.size(); ++k) {
    const ToolBody& tool = sim.tools()[k];
    const Impl::Tool& t = m.tools[k];
    const tool::WrenchAverager& a = means_[k];
    const Eigen::Isometry3d& T = tool.state().T_world_body;
    const Eigen::Matrix3d Rt = T.linear().transpose();
    const Eigen::Quaterniond q(T.linear());
    const tool::FillResult fill = sim.tool_fill(k);
    auto v3 = [](const Vec3& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
    const double time = sim.time(), duration = a.duration(), work = tool.work;
    const std::array<double, 4> quat{q.w(), q.x(), q.y(), q.z()};
    const std::array<std::array<double, 3>, 9> vecs{
        v3(T.translation()),         v3(tool.force_world),        v3(Rt * tool.force_world),
        v3(a.mean_force_world()),    v3(a.mean_force_body()),     v3(tool.torque_world),
        v3(Rt * tool.torque_world),  v3(a.mean_torque_world()),   v3(a.mean_torque_body())};
    const double per_solid = metrics::energy_per_volume(work, fill.solid_volume);
    const double per_bulk = metrics::energy_per_volume(work, fill.bulk_volume);
    const std::int64_t count = fill.count;
    std::size_t c = 0;
    m.append(t.columns[c++], row, &time);
    m.append(t.columns[c++], row, vecs[0].data());
    m.append(t.columns[c++], row, quat.data());
    for (int i : {1, 2, 3, 4, 5, 6, 7, 8}) m.append(t.columns[c++], row, vecs[i].data());
    m.append(t.columns[c++], row, &duration);
    m.append(t.columns[c++], row, &work);
    m.append(t.columns[c++], row, &count);
    for (const double v : {fill.mass, fill.solid_volume, fill.bulk_volume, fill.ratio_struck, fill.ratio_heaped,
                           per_solid, per_bulk})
      m.append(t.columns[c++], row, &v);
    const std::int64_t rows = rows_ + 1;
    m.ok(H5Awrite(t.row_count, H5T_NATIVE_INT64, &rows), "H5Awrite row_count");
    means_[k].reset();
  }
  ++rows_;
  m.ok(H5Fflush(m.file, H5F_SCOPE_LOCAL), "H5Fflush");
}

}  // namespace soil_dem::io
