// ASCII PLY of a tool mesh (body frame, m) with the per-triangle surface loads as face
// properties (float): normal_stress_Pa, tangential_stress_Pa, friction_work_J, time_at_limit_s,
// wear_volume_m3 (see surface_writer.h). Opens in ParaView (PLY reader) for colouring by face.
#pragma once

#include <string>

#include "soil_dem/tool/tool_body.h"

namespace soil_dem::io {

// Creates (truncates) `path`. Throws soil_dem::Error naming the file when it cannot be written.
void write_tool_surface_ply(const std::string& path, const ToolBody& tool);

}  // namespace soil_dem::io
