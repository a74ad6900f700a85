#include "soil_dem/session/dig_log.h"

#include <hdf5.h>

#include <array>
#include <cstdio>

#include "soil_dem/io/hdf5_writer.h"

namespace soil_dem::session {

namespace {

// An extendable rows x cols float64 dataset (cols 0: one-dimensional) appended row by row.
class Column {
 public:
  Column(hid_t parent, const std::string& name, hsize_t cols, const char* units, const std::string& file)
      : cols_(cols), name_(name), file_(file) {
    const int rank = cols ? 2 : 1;
    const hsize_t dims[2] = {0, cols};
    const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
    const hsize_t chunk[2] = {256, cols ? cols : 1};
    const hid_t space = H5Screate_simple(rank, dims, maxdims);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, rank, chunk);
    H5Pset_obj_track_times(dcpl, false);
    id_ = H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    H5Sclose(space);
    if (id_ < 0) throw Error(file_ + ": HDF5 cannot create dataset '" + name + "'");
    if (units) string_attribute(id_, "units", units);
  }
  ~Column() {
    if (id_ >= 0) H5Dclose(id_);
  }
  Column(const Column&) = delete;
  Column& operator=(const Column&) = delete;

  void append(const double* row) {
    const hsize_t width = cols_ ? cols_ : 1;
    const int rank = cols_ ? 2 : 1;
    const hsize_t new_dims[2] = {rows_ + 1, cols_};
    const hsize_t start[2] = {rows_, 0};
    const hsize_t count[2] = {1, cols_};
    bool ok = H5Dset_extent(id_, new_dims) >= 0;
    const hid_t fspace = H5Dget_space(id_);
    ok = ok && fspace >= 0 && H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0;
    const hsize_t mdims[1] = {width};
    const hid_t mspace = H5Screate_simple(1, mdims, nullptr);
    ok = ok && H5Dwrite(id_, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, row) >= 0;
    H5Sclose(mspace);
    if (fspace >= 0) H5Sclose(fspace);
    (void)rank;
    if (!ok) throw Error(file_ + ": HDF5 cannot append to dataset '" + name_ + "'");
    ++rows_;
  }

  static void string_attribute(hid_t loc, const std::string& name, const std::string& value) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = value.c_str();
    if (attr >= 0) {
      H5Awrite(attr, type, &p);
      H5Aclose(attr);
    }
    H5Sclose(space);
    H5Tclose(type);
  }

 private:
  hid_t id_ = -1;
  hsize_t cols_ = 0;
  hsize_t rows_ = 0;
  std::string name_, file_;
};

hid_t make_group(hid_t parent, const std::string& name, const std::string& file) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  const hid_t g = H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (g < 0) throw Error(file + ": HDF5 cannot create group '" + name + "'");
  return g;
}

}  // namespace

struct DigLog::Impl {
  std::unique_ptr<io::Hdf5FrameWriter> frames;
  std::vector<hid_t> groups;
  std::unique_ptr<Column> js_time, js_pos, js_vel, js_eff;
  std::unique_ptr<Column> b_time, b_pos, b_quat, b_fw, b_tw, b_fb, b_tb;
  std::unique_ptr<Column> f_time, f_count, f_mass, f_solid, f_bulk, f_struck, f_heaped;
  std::unique_ptr<Column> e_time, e_work, e_power, e_epv;
  std::unique_ptr<Column> r_time;
  long rows = 0;
  bool closed = false;
  std::vector<double> buf;

  ~Impl() { release(); }
  void release() {
    js_time.reset(), js_pos.reset(), js_vel.reset(), js_eff.reset();
    b_time.reset(), b_pos.reset(), b_quat.reset(), b_fw.reset(), b_tw.reset(), b_fb.reset(), b_tb.reset();
    f_time.reset(), f_count.reset(), f_mass.reset(), f_solid.reset(), f_bulk.reset(), f_struck.reset(),
        f_heaped.reset();
    e_time.reset(), e_work.reset(), e_power.reset(), e_epv.reset();
    r_time.reset();
    for (hid_t g : groups) H5Gclose(g);
    groups.clear();
  }
};

DigLog::DigLog(const std::string& path, const DigSession& s, int compression,
               const std::vector<std::pair<std::string, std::string>>& parameters, const std::string& scene_text)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  scene::FrameOutput cfg;
  cfg.file = path;
  cfg.compression = compression;
  m.frames = std::make_unique<io::Hdf5FrameWriter>(cfg, path, s.simulation());
  const hid_t file = static_cast<hid_t>(m.frames->file_id());

  const hid_t log = make_group(file, "log", path);
  m.groups.push_back(log);
  Column::string_attribute(log, "scene_file", s.simulation().scene().source);
  Column::string_attribute(log, "scene_yaml", scene_text);
  for (const auto& [name, value] : parameters) Column::string_attribute(log, "param:" + name, value);
  Column::string_attribute(log, "urdf_source", s.urdf_source());
  Column::string_attribute(log, "urdf_xml", s.urdf_text());
  {
    const std::vector<std::string> names = s.robot().joint_names();
    std::string joints;
    char value[64];
    for (std::size_t j = 0; j < names.size(); ++j) {
      std::snprintf(value, sizeof value, "%.17g", s.initial_position()[static_cast<Eigen::Index>(j)]);
      joints += (j ? "; " : "") + names[j] + "=" + value;
    }
    Column::string_attribute(log, "initial_joint_positions", joints);
  }

  const hid_t series = make_group(file, "series", path);
  m.groups.push_back(series);
  const hsize_t nj = s.robot().num_joints();
  const hid_t js = make_group(series, "joint_states", path);
  m.groups.push_back(js);
  {
    const std::vector<std::string> names = s.robot().joint_names();
    std::string joined;
    for (const auto& n : names) joined += (joined.empty() ? "" : ",") + n;
    Column::string_attribute(js, "joint_names", joined);
  }
  m.js_time = std::make_unique<Column>(js, "time", 0, "s", path);
  m.js_pos = std::make_unique<Column>(js, "position", nj, "rad", path);
  m.js_vel = std::make_unique<Column>(js, "velocity", nj, "rad/s", path);
  m.js_eff = std::make_unique<Column>(js, "effort", nj, "N m (N for prismatic joints)", path);

  const hid_t b = make_group(series, "bucket", path);
  m.groups.push_back(b);
  Column::string_attribute(b, "frame", s.world_frame());
  Column::string_attribute(b, "body_frame", s.robot().bucket_link());
  m.b_time = std::make_unique<Column>(b, "time", 0, "s", path);
  m.b_pos = std::make_unique<Column>(b, "position", 3, "m", path);
  m.b_quat = std::make_unique<Column>(b, "orientation", 4, "1 (quaternion x y z w)", path);
  m.b_fw = std::make_unique<Column>(b, "force_world", 3, "N", path);
  m.b_tw = std::make_unique<Column>(b, "torque_world", 3, "N m", path);
  m.b_fb = std::make_unique<Column>(b, "force_body", 3, "N", path);
  m.b_tb = std::make_unique<Column>(b, "torque_body", 3, "N m", path);

  const hid_t f = make_group(series, "fill", path);
  m.groups.push_back(f);
  m.f_time = std::make_unique<Column>(f, "time", 0, "s", path);
  m.f_count = std::make_unique<Column>(f, "count", 0, "1", path);
  m.f_mass = std::make_unique<Column>(f, "mass", 0, "kg", path);
  m.f_solid = std::make_unique<Column>(f, "solid_volume", 0, "m^3", path);
  m.f_bulk = std::make_unique<Column>(f, "bulk_volume", 0, "m^3", path);
  m.f_struck = std::make_unique<Column>(f, "ratio_struck", 0, "1", path);
  m.f_heaped = std::make_unique<Column>(f, "ratio_heaped", 0, "1", path);

  const hid_t e = make_group(series, "energy", path);
  m.groups.push_back(e);
  m.e_time = std::make_unique<Column>(e, "time", 0, "s", path);
  m.e_work = std::make_unique<Column>(e, "work", 0, "J", path);
  m.e_power = std::make_unique<Column>(e, "power", 0, "W", path);
  m.e_epv = std::make_unique<Column>(e, "energy_per_solid_volume", 0, "J/m^3", path);

  const hid_t r = make_group(series, "resets", path);
  m.groups.push_back(r);
  m.r_time = std::make_unique<Column>(r, "time", 0, "s", path);
  flush();
}

DigLog::~DigLog() {
  try {
    close();
  } catch (...) {
    // a destructor must not throw; what was flushed is on disk
  }
}

void DigLog::write_frame(const DigSession& s) {
  impl_->frames->write(s.simulation(), s.time(), s.steps());
}

void DigLog::append(const DigSession& s, const WrenchAverage& w) {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = s.time();
  const tool::JointState js = s.joint_state();
  m.js_time->append(&t);
  m.js_pos->append(js.position.data());
  m.js_vel->append(js.velocity.data());
  // Rows need one value per joint; a wrench without efforts (none were averaged) logs the current.
  const Eigen::VectorXd& effort =
      w.joint_efforts.size() == js.position.size() ? w.joint_efforts : s.joint_efforts();
  m.js_eff->append(effort.data());

  const Eigen::Isometry3d T = s.bucket_pose();
  const Eigen::Quaterniond q(T.linear());
  const std::array<double, 3> p{T.translation().x(), T.translation().y(), T.translation().z()};
  const std::array<double, 4> qa{q.x(), q.y(), q.z(), q.w()};
  m.b_time->append(&t);
  m.b_pos->append(p.data());
  m.b_quat->append(qa.data());
  m.b_fw->append(w.force_world.data());
  m.b_tw->append(w.torque_world.data());
  m.b_fb->append(w.force_body.data());
  m.b_tb->append(w.torque_body.data());

  const double work = s.work(), power = s.bucket_power(), epv = s.energy_per_solid_volume();
  m.e_time->append(&t);
  m.e_work->append(&work);
  m.e_power->append(&power);
  m.e_epv->append(&epv);
  if (++m.rows % 50 == 0) flush();
}

void DigLog::append_fill(const DigSession& s) {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = s.time();
  const tool::FillResult& f = s.fill();
  const double count = static_cast<double>(f.count);
  m.f_time->append(&t);
  m.f_count->append(&count);
  m.f_mass->append(&f.mass);
  m.f_solid->append(&f.solid_volume);
  m.f_bulk->append(&f.bulk_volume);
  m.f_struck->append(&f.ratio_struck);
  m.f_heaped->append(&f.ratio_heaped);
}

void DigLog::append_reset(const DigSession& s) {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = s.time();
  m.r_time->append(&t);
  flush();
}

void DigLog::flush() {
  const hid_t file = static_cast<hid_t>(impl_->frames->file_id());
  if (file >= 0 && H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw Error(path() + ": HDF5 H5Fflush failed");
}

void DigLog::set_attribute(const std::string& name, const std::string& value) {
  Impl& m = *impl_;
  if (m.closed || m.groups.empty()) throw Error(path() + ": log is closed");
  const hid_t log = m.groups.front();
  if (H5Aexists(log, name.c_str()) > 0) H5Adelete(log, name.c_str());
  Column::string_attribute(log, name, value);
}

void DigLog::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  flush();
  m.release();
  m.frames->close();
}

const std::string& DigLog::path() const { return impl_->frames->path(); }
const std::string& DigLog::xdmf_path() const { return impl_->frames->xdmf_path(); }
long DigLog::frames() const { return impl_->frames->frames(); }
long DigLog::rows() const { return impl_->rows; }

}  // namespace soil_dem::session
