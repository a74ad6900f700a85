#include "soil_dem/session/dig_log.h"

#include <hdf5.h>

#include <cstdio>

#include "soil_dem/io/hdf5_writer.h"
#include "soil_dem/io/surface_writer.h"
#include "soil_dem/io/tool_series_writer.h"
#include "../io/h5.h"

namespace soil_dem::session {

struct DigLog::Impl {
  Impl(const std::string& path, const DigSession& s) : hdf(path), session(s) {}
  io::h5::File hdf;
  const DigSession& session;
  std::unique_ptr<io::Hdf5FrameWriter> frames;
  std::unique_ptr<io::ToolSeriesWriter> tool_series;
  io::h5::Id log;
  std::vector<io::h5::Id> groups;
  io::h5::Column js_time, js_pos, js_vel, js_eff;
  io::h5::Column r_time;
  tool::WrenchAverager efforts;  // the joint torques of the steps since the last row
  long rows = 0;
  long row_step = -1;  // session step of the last row in this run (-1: none)
  bool closed = false;

  // The datasets and groups close before the frames writer closes the file.
  void release() {
    for (io::h5::Column* c : {&js_time, &js_pos, &js_vel, &js_eff, &r_time}) *c = io::h5::Column();
    groups.clear();
    log.close();
    tool_series->close();
  }
};

DigLog::DigLog(const std::string& path, const DigSession& s, const DigLogOptions& options)
    : impl_(std::make_unique<Impl>(path, s)) {
  Impl& m = *impl_;
  const io::h5::File& h = m.hdf;
  scene::FrameOutput cfg;
  cfg.file = path;
  cfg.compression = options.compression;
  cfg.interval = options.frame_interval;
  m.frames = std::make_unique<io::Hdf5FrameWriter>(cfg, path, s.simulation());
  const hid_t file = static_cast<hid_t>(m.frames->file_id());

  m.log = h.create_group(file, "log");
  h.attr(m.log, "format", "soil_dem node log 1");
  h.attr(m.log, "scene_file", s.simulation().scene().source);
  h.attr(m.log, "scene_yaml", options.scene_text);
  for (const auto& [name, value] : options.parameters) h.attr(m.log, "param:" + name, value);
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

  // The session's engine holds the bucket as its one tool.
  m.tool_series = std::make_unique<io::ToolSeriesWriter>(m.frames->file_id(), path, s.simulation(),
                                                        options.series_interval);
  const auto bucket_series = static_cast<hid_t>(m.tool_series->group(0));
  h.attr(bucket_series, "world_frame", s.world_frame());
  h.attr(bucket_series, "body_frame", s.robot().bucket_link());

  const auto group = [&](hid_t parent, const char* name) {
    m.groups.push_back(h.create_group(parent, name));
    return m.groups.back().get();
  };
  const hid_t series = group(file, "series");
  const hsize_t nj = s.robot().num_joints();
  const hid_t js = group(series, "joint_states");
  {
    std::string joined;
    for (const auto& n : s.robot().joint_names()) joined += (joined.empty() ? "" : ",") + n;
    h.attr(js, "joint_names", joined);
  }
  m.js_time = io::h5::Column(h, js, "time", 0, "s");
  m.js_pos = io::h5::Column(h, js, "position", nj, "rad");
  m.js_vel = io::h5::Column(h, js, "velocity", nj, "rad/s");
  m.js_eff = io::h5::Column(h, js, "effort", nj, "N m (N for prismatic joints)");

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

void DigLog::write_frame() {
  const DigSession& s = impl_->session;
  impl_->frames->write(s.simulation(), s.time(), s.steps());
}

void DigLog::accumulate() {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const DigSession& s = m.session;
  const ToolBody& b = s.bucket();
  m.tool_series->accumulate(s.simulation(), s.dt());
  m.efforts.add(b.force_world, b.torque_world, b.state().T_world_body, s.dt(), s.joint_efforts());
}

void DigLog::append() {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const DigSession& s = m.session;
  if (s.steps() == m.row_step) return;
  const double t = s.time();
  const tool::JointState js = s.joint_state();
  m.js_time.append(&t);
  m.js_pos.append(js.position.data());
  m.js_vel.append(js.velocity.data());
  // Rows need one value per joint: without a step since the last row, the current efforts.
  const Eigen::VectorXd mean = m.efforts.mean_joint_torques();
  const Eigen::VectorXd& effort = mean.size() == js.position.size() ? mean : s.joint_efforts();
  m.js_eff.append(effort.data());
  m.efforts.reset();
  // Last: it flushes the file, the joint row with it.
  m.tool_series->write(s.simulation(), t, [&s](std::size_t) { return s.fill(); });
  m.row_step = s.steps();
  ++m.rows;
}

void DigLog::append_reset() {
  Impl& m = *impl_;
  if (m.closed) throw Error(path() + ": log is closed");
  const double t = m.session.time();
  m.r_time.append(&t);
  m.tool_series->restart_means();
  m.efforts.reset();
  m.row_step = -1;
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
  // As `soil_dem run` does at its end: reopens the closed file.
  io::write_tool_surface_hdf5(path(), m.session.bucket());
}

const std::string& DigLog::path() const { return impl_->frames->path(); }
const std::string& DigLog::xdmf_path() const { return impl_->frames->xdmf_path(); }
long DigLog::frames() const { return impl_->frames->frames(); }
long DigLog::rows() const { return impl_->rows; }

}  // namespace soil_dem::session
