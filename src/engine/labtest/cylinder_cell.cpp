#include "soil_dem/labtest/cylinder_cell.h"

#include <cmath>

namespace soil_dem::labtest {

namespace {

std::size_t find(const std::vector<Wall>& walls, const std::string& name, WallKind kind, const char* key) {
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].name != name) continue;
    if (walls[w].kind != kind)
      throw Error(std::string("labtest.cell.") + key + ": wall '" + name + "' must be a " +
                  (kind == WallKind::plane ? "plane" : "cylinder"));
    return w;
  }
  throw Error(std::string("labtest.cell.") + key + ": no wall '" + name + "'");
}

}  // namespace

CylinderCellWalls find_cylinder_cell(const std::vector<Wall>& walls, const CylinderCellConfig& cfg) {
  CylinderCellWalls c;
  c.cylinder = find(walls, cfg.cylinder, WallKind::cylinder, "cylinder");
  c.bottom = find(walls, cfg.bottom, WallKind::plane, "bottom");
  c.top = find(walls, cfg.top, WallKind::plane, "top");
  return c;
}

CylinderMeasure measure_cylinder(const std::vector<Wall>& walls, const CylinderCellWalls& cell) {
  const Wall& cyl = walls[cell.cylinder];
  const Wall& bottom = walls[cell.bottom];
  const Wall& top = walls[cell.top];
  CylinderMeasure m;
  m.radius = cyl.radius;
  m.height = (top.point - bottom.point).dot(bottom.normal);
  m.lateral_area = 2 * M_PI * m.radius * m.height;
  m.end_area = M_PI * m.radius * m.radius;
  m.volume = m.end_area * m.height;
  m.radial_stress = m.lateral_area > 0 ? cyl.radial_load / m.lateral_area : 0;
  m.axial_stress = 0.5 * (bottom.normal_load() + top.normal_load()) / m.end_area;
  return m;
}

double platen_stress(const Wall& platen, const CylinderMeasure& cell) { return platen.normal_load() / cell.end_area; }

}  // namespace soil_dem::labtest
