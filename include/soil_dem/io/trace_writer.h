// Particle traces as CSV: one row per (write time, traced particle), columns
//   time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,fz_N
// Particles are addressed by ParticleState::id, not by storage index. Removed particles get no
// rows. Every write is flushed at once.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem {
class Simulation;
struct ParticleState;
}

namespace soil_dem::io {

class TraceWriter {
 public:
  // Throws soil_dem::Error naming the id and the valid id range if a traced id does not exist,
  // or if the file cannot be written.
  TraceWriter(const scene::TraceOutput& cfg, const std::string& path, const Simulation& sim);
  // Resumes a run (io/checkpoint.h): reopens `path` cut to `bytes`, which held `rows` rows.
  TraceWriter(const scene::TraceOutput& cfg, const std::string& path, const Simulation& sim, long long bytes,
              long rows);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void write(const Simulation& sim);
  void close();

  const std::string& path() const { return path_; }
  long rows() const { return rows_; }
  long long bytes() const;  // written so far

  static const char* header();

 private:
  void rebuild_index(const ParticleState& state);

  std::vector<std::int64_t> ids_;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::unordered_map<std::int64_t, std::size_t> index_of_;  // id -> storage index
  std::size_t indexed_count_ = 0;
  long rows_ = 0;
  std::string line_;
};

}  // namespace soil_dem::io
