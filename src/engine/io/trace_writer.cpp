#include "soil_dem/io/trace_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "soil_dem/sim/simulation.h"
#include "append_file.h"

namespace soil_dem::io {

const char* TraceWriter::header() {
  return "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,fz_N";
}

TraceWriter::TraceWriter(const scene::TraceOutput& cfg, const std::string& path, const Simulation& sim)
    : path_(path) {
  const ParticleState& s = sim.particles();
  rebuild_index(s);
  for (const long id : cfg.ids) {
    if (index_of_.count(id) == 0) {
      std::string range;
      if (s.size() == 0) {
        range = "the scene has no particles";
      } else {
        const auto [lo, hi] = std::minmax_element(s.id.begin(), s.id.end());
        range = "valid ids are " + std::to_string(*lo) + ".." + std::to_string(*hi);
      }
      throw Error(path_ + ": traces: particle id " + std::to_string(id) + " does not exist (" + range +
                  ")");
    }
    ids_.push_back(id);
  }
  file_ = std::fopen(path_.c_str(), "w");
  if (!file_) throw Error(path_ + ": cannot create trace file: " + std::strerror(errno));
  if (std::fprintf(file_, "%s\n", header()) < 0 || std::fflush(file_) != 0) {
    const std::string why = std::strerror(errno);
    close();
    throw Error(path_ + ": cannot write trace header: " + why);
  }
}

TraceWriter::TraceWriter(const scene::TraceOutput& cfg, const std::string& path, const Simulation& sim,
                         long long bytes, long rows)
    : ids_(cfg.ids.begin(), cfg.ids.end()), path_(path), rows_(rows) {
  rebuild_index(sim.particles());
  file_ = reopen_at(path_, bytes, "trace file");
}

long long TraceWriter::bytes() const { return written_bytes(file_); }

TraceWriter::~TraceWriter() { close(); }

void TraceWriter::close() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

void TraceWriter::rebuild_index(const ParticleState& s) {
  index_of_.clear();
  index_of_.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) index_of_.emplace(s.id[i], i);
  indexed_count_ = s.size();
}

void TraceWriter::write(const Simulation& sim) {
  if (!file_) throw Error(path_ + ": trace file is closed");
  const ParticleState& s = sim.particles();
  if (s.size() != indexed_count_) rebuild_index(s);
  line_.clear();
  char buf[512];
  bool rebuilt = false;
  for (const std::int64_t id : ids_) {
    auto it = index_of_.find(id);
    // Storage may have been reordered without a change of size: check and re-index once.
    if ((it == index_of_.end() || it->second >= s.size() || s.id[it->second] != id) && !rebuilt) {
      rebuild_index(s);
      rebuilt = true;
      it = index_of_.find(id);
    }
    if (it == index_of_.end()) continue;  // compacted away after removal
    const std::size_t i = it->second;
    if (!s.active(i)) continue;
    const Vec3& x = s.position[i];
    const Vec3& v = s.velocity[i];
    const Vec3& w = s.angular_velocity[i];
    const Vec3& f = s.force[i];
    std::snprintf(buf, sizeof buf,
                  "%.10g,%lld,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n",
                  sim.time(), static_cast<long long>(id), x.x(), x.y(), x.z(), v.x(), v.y(), v.z(),
                  w.x(), w.y(), w.z(), f.x(), f.y(), f.z());
    line_ += buf;
    ++rows_;
  }
  if ((!line_.empty() && std::fputs(line_.c_str(), file_) == EOF) || std::fflush(file_) != 0) {
    throw Error(path_ + ": cannot write trace rows: " + std::strerror(errno));
  }
}

}  // namespace soil_dem::io
