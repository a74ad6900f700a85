// The sample's cell: the six faces of a box wall, and what they measure (lengths, face areas,
// stresses from the wall forces, volume). Strains and stresses are compression positive.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem::labtest {

// Indices into the runtime walls of the faces xmin, xmax, ymin, ymax, zmin, zmax of the box wall
// named `cell` (geometry/wall.h names them "<cell>.xmin", ...). Throws Error when one is missing.
std::array<std::size_t, 6> find_cell_faces(const std::vector<Wall>& walls, const std::string& cell);

struct CellMeasure {
  Vec3 length = Vec3::Zero();  // m, distance between opposite faces per axis
  Vec3 area = Vec3::Zero();    // m^2, area of the faces normal to each axis
  Vec3 stress = Vec3::Zero();  // Pa, mean normal stress of the two faces of each axis
  double volume = 0;           // m^3
};

CellMeasure measure_cell(const std::vector<Wall>& walls, const std::array<std::size_t, 6>& faces);

// Normal stress on one face: its compressive load over the area of its axis, Pa.
double face_stress(const Wall& wall, const CellMeasure& cell, int axis);

// Volume of the spheres (m^3) and their mean diameter by number (m), over the active particles.
struct GrainStats {
  double solid_volume = 0;
  double mean_diameter = 0;
  double density = 0;  // kg/m^3, mass over solid volume
  std::size_t count = 0;
};
GrainStats grain_stats(const ParticleState& particles, bool plane_strain, double thickness);

}  // namespace soil_dem::labtest
