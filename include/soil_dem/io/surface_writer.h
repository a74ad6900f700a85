// Per-triangle surface loads of a tool ("Excavator buckets" n.d., sec. 4.5; docs/references.md) in
// HDF5 (C API). Layout of the group /tools/<name>/surface:
//   attributes: elapsed_s, wear_coefficient, wear_hardness_Pa
//   vertices (V x 3, float64, m, tool body (bucket) frame), triangles (T x 3, uint32),
//   normal_stress_Pa, tangential_stress_Pa, friction_work_J, time_at_limit_s, wear_volume_m3
//   (T each, float64); every dataset with a unit has a `units` attribute.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/tool/tool_body.h"

namespace soil_dem::io {

// One per-triangle field of the surface export.
struct SurfaceField {
  std::string name;   // e.g. "normal_stress_Pa"
  std::string units;  // e.g. "Pa"
  std::vector<double> values;  // one per triangle
};

// The exported fields, in the order above: normal_stress_Pa, tangential_stress_Pa,
// friction_work_J, time_at_limit_s, wear_volume_m3.
std::vector<SurfaceField> surface_fields(const ToolBody& tool);

// Writes (replaces) /tools/<tool.name()>/surface in the HDF5 file at `path`, which is opened
// read-write when it exists and created otherwise. Throws soil_dem::Error naming the file and
// the HDF5 operation on failure.
void write_tool_surface_hdf5(const std::string& path, const ToolBody& tool);

}  // namespace soil_dem::io
