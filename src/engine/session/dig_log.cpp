#include "soil_dem/session/dig_log.h"

#include <hdf5.h>

#include <array>
#include <cstdio>

#include "soil_dem/io/hdf5_writer.h"
#include "../io/h5.h"

namespace soil_dem::session {

struct DigLog::Impl {
  explicit Impl(const std::string& path) : hdf(path) {}
  io::h5::File hdf;
  std::unique_ptr<io::Hdf5FrameWriter> frames;
  io::h5::Id log;
  std::vector<io::h5::Id> groups;
  io::h5::Column js_time, js_pos, js_vel, js_eff;
  io::h5::Column b_time, b_pos, b_quat, b_fw, b_tw, b_fb, b_tb;
  io::h5::Column f_time, f_count, f_mass, f_solid, f_bulk, f_struck, f_heaped;
  io::h5::Column e_time, e_work, e_power, e_epv;
  io::h5::Column r_time;
  long rows = 0;
  bool closed = false;

  // The datasets and groups close before the frames writer closes the file.
  void release() {
    for (io::h5::Column* c : {&js_time, &js_pos, &js_vel, &js_eff, &b_time, &b_pos, &b_quat, &b_fw, &b_tw, &b_fb,
                              &b_tb, &f_time, &f_count, &f_mass, &f_solid, &f_bulk, &f_struck, &f_heaped, &e_time,
                              &e_work, &e_power, &e_epv, &r_time})
      *c = io::h5::Column();
    groups.clear();
    log.close();
  }
};

DigLog::DigLog(const std::string& path, const DigSession& s, int compression,
               const std::vector<std::pair<std::string, std::string>>& parameters, const std::string& scene_text)
    : impl_(std::make_unique<Impl>(path)) {
  Impl& m = *impl_;
  const io::h5::File& h = m.hdf;
  scene::FrameOutput cfg;
  cfg.file = path;
  cfg.compression = compression;
  m.frames = std::make_unique<io::Hdf5FrameWriter>(cfg, path, s.simulation());
  const hid_t file = static_cast<hid_t>(m.frames->file_id());

  m.log = h.create_group(file, "log");
  h.attr(m.log, "scene_file", s.simulation().scene().source);
  h.attr(m.log, "scene_yaml", scene_text);
  for (const auto& [name, value] : parameters) h.attr(m.log, "param:" + name, value);
  h.attr(m.log, "urdf_source", s.urdf_source());
  h.attr(m.log, "urdf_xml", s.urdf_text());
  {
    const std::vector<std::string> names = s.robot().joint_names();
    std::string joints;
    char value[64];
    for (std::size_t j = 0; j < names.size(); ++j) {
      std::snprintf(value, sizeof value, "%.17g", s.initial_position()[static_cast<Eigen::Index>(j)]);
      joints += (j ? "; " : "") + names[j] + "=" + value;
    }
    h.attr(m.log, "initial_joint_positions", joints);
  }
  const auto group = [&](hid_t parent, const char* name) {
    m.groups.push_back(h.create_group(parent, name));
    return m.groups.back().get();
  };

  const hid_t series = group(file, "series");
  const hsize_t nj = s.robot().num_joints();
  const hid_t js = group(series, "joint_states");
  {
    const std::vector<std::string> names = s.robot().joint_names();
    std::string joined;
    for (const auto& n : names) joined += (joined.empty() ? "" : ",") + n;
    h.attr(js, "joint_names", joined);
  }
  m.js_time = io::h5::Column(h, js, "time", 0, "s");
  m.js_pos = io::h5::Column(h, js, "position", nj, "rad");
  m.js_vel = io::h5::Column(h, js, "velocity", nj, "rad/s");
  m.js_eff = io::h5::Column(h, js, "effort", nj, "N m (N for prismatic joints)");

  const hid_t b = group(series, "bucket");
  h.attr(b, "frame", s.world_frame());
  h.attr(b, "body_frame", s.robot().bucket_link());
  m.b_time = io::h5::Column(h, b, "time", 0, "s");
  m.b_pos = io::h5::Column(h, b, "position", 3, "m");
  m.b_quat = io::h5::Column(h, b, "orientation", 4, "1 (quaternion x y z w)");
  m.b_fw = io::h5::Column(h, b, "force_world", 3, "N");
  m.b_tw = io::h5::Column(h, b, "torque_world", 3, "N m");
  m.b_fb = io::h5::Column(h, b, "force_body", 3, "N");
  m.b_tb = io::h5::Column(h, b, "torque_body", 3, "N m");

  const hid_t f = group(series, "fill");
  m.f_time = io::h5::Column(h, f, "time", 0, "s");
  m.f_count = io::h5::Column(h, f, "count", 0, "1");
  m.f_mass = io::h5::Column(h, f, "mass", 0, "kg");
  m.f_solid = io::h5::Column(h, f, "solid_volume", 0, "m^3");
  m.f_bulk = io::h5::Column(h, f, "bulk_volume", 0, "m^3");
  m.f_struck = io::h5::Column(h, f, "ratio_struck", 0, "1");
  m.f_heaped = io::h5::Column(h, f, "ratio_heaped", 0, "1");

  const hid_t e = group(series, "energy");
  m.e_time = io::h5::Column(h, e, "time", 0, "s");
  m.e_work = io::h5::Column(h, e, "work", 0, "J");
  m.e_power = io::h5::Column(h, e, "power", 0, "W");
  m.e_epv = io::h5::Column(h, e, "energy_per_solid_volume", 0, "J/m^3");

  const hid_t r = group(series, "resets");
  m.r_time = io::h5::Column(h, r, "time", 0, "s");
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
  m.js_time.append(&t);
  m.js_pos.append(js.position.data());
  m.js_vel.append(js.velocity.data());
  // Rows need one value per joint; a wrench without efforts (none were averaged) logs the current.
  const Eigen::VectorXd& effort =
      w.joint_efforts.size() == js.position.size() ? w.joint_efforts : s.joint_efforts();
  m.js_eff.append(effort.data());

  const Eigen::Isometry3d T = s.bucket_pose();
  const Eigen::Quaterniond q(T.linear());
  const std::array<double, 3> p{T.translation().x(), T.translation().y(), T.translation().z()};
  const std::array<double, 4> qa{q.x(), q.y(), q.z(), q.w()};
  m.b_time.append(&t);
  m.b_pos.append(p.data());
  m.b_quat.append(qa.data());
  m.b_fw.append(w.force_world.data());
  m.b_tw.append(w.torque_world.data());
  m.b_fb.append(w.force_body.data());
  m.b_tb.append(w.torque_body.data());

  const double work = s.work(), power = s.bucket_power(), epv = s.energy_per_solid_volume();
  m.e_time.append(&t);
  m.e_work.append(&work);
  m.e_power.append(&power);
  m.e_epv.append(&epv);
  if (++m.rows % 50 == 0) flush();
}

void DigLog::append_fill(const DigSession& s) {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = s.time();
  const tool::FillResult& f = s.fill();
  const double count = static_cast<double>(f.count);
  m.f_time.append(&t);
  m.f_count.append(&count);
  m.f_mass.append(&f.mass);
  m.f_solid.append(&f.solid_volume);
  m.f_bulk.append(&f.bulk_volume);
  m.f_struck.append(&f.ratio_struck);
  m.f_heaped.append(&f.ratio_heaped);
}

void DigLog::append_reset(const DigSession& s) {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = s.time();
  m.r_time.append(&t);
  flush();
}

void DigLog::flush() {
  const hid_t file = static_cast<hid_t>(impl_->frames->file_id());
  if (file >= 0) impl_->hdf.ok(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
}

void DigLog::set_attribute(const std::string& name, const std::string& value) {
  Impl& m = *impl_;
  if (m.closed || !m.log.valid()) throw Error(path() + ": log is closed");
  m.hdf.attr(m.log, name, value);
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
