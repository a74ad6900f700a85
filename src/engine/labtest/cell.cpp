#include "soil_dem/labtest/cell.h"

#include <cmath>

namespace soil_dem::labtest {

std::array<std::size_t, 6> find_cell_faces(const std::vector<Wall>& walls, const std::string& cell) {
  static const char* kFaces[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  std::array<std::size_t, 6> out{};
  for (int f = 0; f < 6; ++f) {
    const std::string name = cell + "." + kFaces[f];
    bool found = false;
    for (std::size_t w = 0; w < walls.size() && !found; ++w) {
      if (walls[w].name == name) {
        out[f] = w;
        found = true;
      }
    }
    if (!found) throw Error("labtest.cell: the cell '" + cell + "' has no face '" + name + "'");
  }
  return out;
}

CellMeasure measure_cell(const std::vector<Wall>& walls, const std::array<std::size_t, 6>& faces) {
  CellMeasure c;
  for (int a = 0; a < 3; ++a) c.length[a] = walls[faces[2 * a + 1]].point[a] - walls[faces[2 * a]].point[a];
  c.area = Vec3(c.length.y() * c.length.z(), c.length.x() * c.length.z(), c.length.x() * c.length.y());
  c.volume = c.length.x() * c.length.y() * c.length.z();
  for (int a = 0; a < 3; ++a)
    c.stress[a] = 0.5 * (walls[faces[2 * a]].normal_load() + walls[faces[2 * a + 1]].normal_load()) / c.area[a];
  return c;
}

double face_stress(const Wall& wall, const CellMeasure& cell, int axis) {
  return wall.normal_load() / cell.area[axis];
}

GrainStats grain_stats(const ParticleState& ps, bool plane_strain, double thickness) {
  GrainStats g;
  double mass = 0, diameters = 0, volume = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const double r = ps.radius[i];
    // In plane strain a sphere stands for a disc through the cell's thickness.
    volume += plane_strain ? M_PI * r * r * thickness : 4.0 / 3.0 * M_PI * r * r * r;
    mass += ps.mass[i];
    diameters += 2 * r;
    ++g.count;
  }
  g.solid_volume = volume;
  g.mean_diameter = g.count ? diameters / static_cast<double>(g.count) : 0;
  // The density of the grains themselves, whatever the plane-strain volume convention.
  double sphere_volume = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) sphere_volume += 4.0 / 3.0 * M_PI * std::pow(ps.radius[i], 3);
  g.density = sphere_volume > 0 ? mass / sphere_volume : 0;
  return g;
}

}  // namespace soil_dem::labtest
