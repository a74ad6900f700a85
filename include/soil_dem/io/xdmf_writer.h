// XDMF (eXtensible Data Model and Format, version 3) sidecar of an HDF5 frames file, so that
// ParaView (and VisIt) open the particle frames as a time series of point clouds: one
// Polyvertex grid per frame with the vectors velocity, angular_velocity, force and the scalars
// radius, material, id. The sidecar references the datasets by path; it is rewritten after each
// frame (it is small), so it is complete whenever the HDF5 file is.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::io {

struct XdmfFrame {
  std::string group;   // "/frames/000012"
  double time = 0;     // s
  std::size_t rows = 0;  // particles in the frame
};

// Writes `xmf_path` (via a temporary file and rename, so a reader never sees half a file).
// `h5_reference` is the HDF5 file name as the sidecar refers to it (relative to the sidecar's
// folder). Throws soil_dem::Error naming the file when it cannot be written.
void write_xdmf(const std::string& xmf_path, const std::string& h5_reference, const std::vector<XdmfFrame>& frames);

// "dir/frames.h5" -> "dir/frames.xmf".
std::string xdmf_path_for(const std::string& h5_path);

}  // namespace soil_dem::io
