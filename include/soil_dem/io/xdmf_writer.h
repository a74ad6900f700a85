// XDMF (eXtensible Data Model and Format, version 3) sidecar of an HDF5 frames file, so that
// ParaView (and VisIt) open the particle frames as a time series of point clouds: one
// Polyvertex grid per frame with the vectors velocity, angular_velocity, force and the scalars
// radius, material, id. The sidecar references the datasets by path.
//
// It grows by appending: each frame's grid is written over the closing tags, which follow it
// again, so a frame costs the same at the 10th and the 100,000th frame (rewriting the whole file
// per frame made an hour-long log quadratic in time and, through the heap, in memory:
// docs/stability.md#memory-of-long-runs). The sidecar is written after the HDF5 frame is flushed,
// so it never references a frame the HDF5 file lacks.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace soil_dem::io {

struct XdmfFrame {
  std::string group;   // "/frames/000012"
  double time = 0;     // s
  std::size_t rows = 0;  // particles in the frame
};

class XdmfSidecar {
 public:
  // Writes `xmf_path` whole with the frames given (none for a new file, those kept on a resume),
  // via a temporary file and rename. `h5_reference` is the HDF5 file name as the sidecar refers
  // to it (relative to the sidecar's folder). Throws soil_dem::Error naming the file when it
  // cannot be written.
  XdmfSidecar(std::string xmf_path, std::string h5_reference, const std::vector<XdmfFrame>& frames = {});
  ~XdmfSidecar();
  XdmfSidecar(const XdmfSidecar&) = delete;
  XdmfSidecar& operator=(const XdmfSidecar&) = delete;

  // Appends one frame's grid and flushes the file.
  void append(const XdmfFrame& frame);
  long frames() const { return frames_; }

 private:
  std::string path_;
  std::string h5_;
  std::FILE* file_ = nullptr;
  long tail_offset_ = 0;  // where the closing tags begin
  long frames_ = 0;
  std::string buffer_;    // one frame's text, reused
};

// "dir/frames.h5" -> "dir/frames.xmf".
std::string xdmf_path_for(const std::string& h5_path);

}  // namespace soil_dem::io
