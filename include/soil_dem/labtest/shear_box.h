// The split box of the direct shear test as two mesh tools. The box must be finite (an infinite
// plane cannot end at the shear plane), and the engine's finite rigid geometry is the tool: a
// sphero-dilated triangle mesh that a driver moves (tool/tool_body.h). The halves therefore need
// no new wall kind, and scenes without them run the unchanged wall code.
#pragma once

#include "soil_dem/labtest/direct_shear_config.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem::labtest {

// The open lower half (floor and four sides) and the open upper half (four sides), in the frame
// of the box (x = y = 0 at its centre, the lower floor at z = 0). The core meshes are set back by
// `sphero_radius` (m) so that the dilated surfaces are where the box says: inner faces at
// x = +-length/2 and y = +-width/2, the floor at z = 0, the lower rim at lower_height and the
// upper half's bottom rim at lower_height + gap. Normals point into the box. Each rim carries a
// flat frame `frame` (m) wide, facing the other half (the top of a thick wall): it must exceed
// the lower half's travel, so that the opening it leaves stays covered.
tool::TriangleMesh lower_half_mesh(const ShearBoxConfig& box, double sphero_radius, double frame);
tool::TriangleMesh upper_half_mesh(const ShearBoxConfig& box, double gap, double sphero_radius, double frame);

}  // namespace soil_dem::labtest
