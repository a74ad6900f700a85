// Particle frames in HDF5 (C API). Layout ("soil_dem frames 1"):
//   /                       attributes: format, scene_name, scene_source, dt_s, critical_dt_s,
//                           gravity_m_s2[3], seed, particle_count_initial, units,
//                           material_names[], material_density_kg_m3[],
//                           material_youngs_modulus_Pa[], material_poisson_ratio[], wall_names[],
//                           frame_interval_s, compression
//   /frames                 attribute frame_count (kept up to date after every frame)
//   /frames/000000, ...     attributes time_s, step; datasets (active particles only, N rows):
//       position (N x 3, m), velocity (N x 3, m/s), angular_velocity (N x 3, rad/s),
//       force (N x 3, N), radius (N, m), material (N, uint16), id (N, int64), flags (N, uint8),
//       wall_force (W x 3, N: reaction of the particles on each wall, in wall_names order)
//     contacts/ (only with `contacts: true`): id_i, id_j (M, int64; id_j = -1 - wall index for
//       a wall contact), point (M x 3, m), force (M x 3, N, on i), overlap (M, m)
// Every dataset is chunked along rows, shuffled and gzip-compressed at the configured level (0:
// chunked without any filter); every dataset with a physical unit has a `units` attribute. The file
// is flushed (H5Fflush) after every complete frame, so a run stopped by an error leaves a
// readable file with all frames written so far.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

class Hdf5FrameWriter {
 public:
  // Creates (truncates) `path` and writes the root attributes. Throws soil_dem::Error naming
  // the file and the HDF5 operation on failure.
  Hdf5FrameWriter(const scene::FrameOutput& cfg, const std::string& path, const Simulation& sim);
  // Resumes a run (io/checkpoint.h): reopens `path`, keeps its first `frames` frames and drops
  // any written after the checkpoint.
  Hdf5FrameWriter(const scene::FrameOutput& cfg, const std::string& path, const Simulation& sim, long frames);
  ~Hdf5FrameWriter();
  Hdf5FrameWriter(const Hdf5FrameWriter&) = delete;
  Hdf5FrameWriter& operator=(const Hdf5FrameWriter&) = delete;

  // Writes one complete frame group, updates /frames frame_count, flushes the file and appends it
  // to the XDMF sidecar (io/xdmf_writer.h, beside the file: frames.h5 -> frames.xmf).
  void write(const Simulation& sim);
  // Same, stamped with the given time and step (a front end whose clock runs on across engine
  // runs, e.g. after a reset of the ROS node).
  void write(const Simulation& sim, double time_s, long step);
  void close();

  const std::string& path() const { return path_; }
  const std::string& xdmf_path() const { return xdmf_path_; }
  long frames() const { return frames_; }
  // The open file's HDF5 id (hid_t), for writers that add groups to the same file (the tool
  // series, session/dig_log.h); it is flushed with every frame. Negative after close().
  std::int64_t file_id() const;

  struct Impl;

 private:
  std::string path_;
  std::string xdmf_path_;
  long frames_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace soil_dem::io
