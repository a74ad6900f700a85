// The triaxial test's cylindrical cell: a cylinder wall around the sample whose radius is
// servo-controlled, closed by two plane platens normal to its axis (z). What it measures:
// radius, height, volume pi R^2 H, and the stresses from the wall forces, as the box faces'
// (compressive load over the loaded area). Compression positive.
#pragma once

#include <cstddef>
#include <vector>

#include "soil_dem/geometry/wall.h"
#include "soil_dem/labtest/labtest_config.h"

namespace soil_dem::labtest {

struct CylinderCellWalls {
  std::size_t cylinder = 0, bottom = 0, top = 0;  // indices into the runtime walls
};

// Throws Error naming labtest.cell.<key> when a wall is missing or of the wrong kind.
CylinderCellWalls find_cylinder_cell(const std::vector<Wall>& walls, const CylinderCellConfig& cfg);

struct CylinderMeasure {
  double radius = 0;        // m
  double height = 0;        // m, distance between the platens along the axis
  double lateral_area = 0;  // m^2, 2 pi R H: the part of the cylinder the sample can touch
  double end_area = 0;      // m^2, pi R^2
  double volume = 0;        // m^3, pi R^2 H
  double radial_stress = 0;  // Pa, the particles' outward push on the cylinder over the lateral area
  double axial_stress = 0;   // Pa, mean of the two platens' loads over the end area
};

CylinderMeasure measure_cylinder(const std::vector<Wall>& walls, const CylinderCellWalls& cell);

// Normal stress on one platen: its compressive load over the end area, Pa.
double platen_stress(const Wall& platen, const CylinderMeasure& cell);

}  // namespace soil_dem::labtest
