// The cells of the element tests behind one interface, so that the consolidation and the axial
// loading (element_test.cpp) do not depend on the cell's shape: the six-faced box
// (element_box_cell.cpp) or the cylinder with a servo-controlled radius
// (element_cylinder_cell.cpp). Internal to src/engine/labtest.
#pragma once

#include <memory>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest::detail {

// The servo gains follow the contact stiffness, which changes as contacts form and load; every
// this many steps is often enough (a stiffness change within it is far below the 1/fraction margin).
constexpr long kGainInterval = 10;

struct CellReading {
  double height = 0;           // m, along z (the loading axis)
  double volume = 0;           // m^3
  Vec3 stress = Vec3::Zero();  // Pa per axis; the cylinder's radial stress stands for x and y
};

class ElementCell {
 public:
  virtual ~ElementCell() = default;
  // Consolidation: every boundary holds `stress` (Pa) by its proportional servo; plane-strain
  // discs in the biaxial test never touch the y faces, which stay.
  virtual void hold_isotropic(double stress) = 0;
  // Loading: the platens close at `axial_strain_rate` (1/s) times the current height, half
  // each, so the sample's middle stays put; the lateral boundary holds `confining` (Pa) with
  // integral action (biaxial: the y faces stop).
  virtual void start_loading(double confining, double axial_strain_rate) = 0;
  virtual void step() = 0;
  // Throws Error naming the offending key when the consolidated sample does not suit the cell.
  virtual void check_consolidated() const {}
  // Largest |sigma - target| / target over the stress-controlled boundaries now.
  virtual double largest_error() const = 0;
  virtual CellReading reading() const = 0;
  const GrainStats& grains() const { return grains_; }
  double porosity() const {
    const double v = reading().volume;
    return v > 0 ? 1.0 - grains_.solid_volume / v : 0;
  }

 protected:
  GrainStats grains_;
};

std::unique_ptr<ElementCell> make_box_cell(Simulation& sim, const LabtestConfig& cfg);
std::unique_ptr<ElementCell> make_cylinder_cell(Simulation& sim, const LabtestConfig& cfg);
inline std::unique_ptr<ElementCell> make_element_cell(Simulation& sim, const LabtestConfig& cfg) {
  return cfg.cell_shape == CellShape::cylinder ? make_cylinder_cell(sim, cfg) : make_box_cell(sim, cfg);
}

// The material of the grains (the first active particle's): the servo's stiffness floor is that
// of a grain on the wall.
inline MaterialId grain_material(const ParticleState& ps) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) return ps.material[i];
  return 0;
}

}  // namespace soil_dem::labtest::detail
