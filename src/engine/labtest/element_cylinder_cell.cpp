// The triaxial test's cylindrical cell: the radius of the cylinder is servo-controlled (its
// radial velocity), the two platens are stress-controlled while consolidating and close at the
// axial strain rate while loading. The radial servo follows the same rule as a box face
// (labtest/servo.h): a change dR of the radius changes the push of the particles on it by at
// most K dR, K the sum of its contact stiffnesses, so v_r = -fraction (sigma - sigma_r) A / (K dt)
// with A = 2 pi R H removes at most `fraction` of the force error per step.
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "element_cell.h"
#include "soil_dem/labtest/cylinder_cell.h"
#include "soil_dem/labtest/servo.h"

namespace soil_dem::labtest::detail {

namespace {

enum class Mode { servo, strain };
constexpr int kSide = 0, kBottom = 1, kTop = 2;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

class CylinderCell final : public ElementCell {
 public:
  CylinderCell(Simulation& sim, const LabtestConfig& cfg) : sim_(sim), cfg_(cfg.cylinder_cell) {
    walls_ = find_cylinder_cell(sim.walls(), cfg.cylinder_cell);
    cell_ = measure_cylinder(sim.walls(), walls_);
    grains_ = grain_stats(sim.particles(), false, 0);
    const ParticleState& ps = sim.particles();
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.active(i)) largest_ = std::max(largest_, 2 * ps.radius[i]);
    check_width("generated");
    const double max_speed = cfg.servo.max_speed ? *cfg.servo.max_speed : 1e-4 * grains_.mean_diameter / sim.dt();
    for (auto& s : servo_) s = StressServo(cfg.servo.fraction, max_speed);
    sim_.set_wall_radius_controller(walls_.cylinder, [this](const Wall&, double) -> double {
      // The servo's speed is into the sample: the radius shrinks.
      return -servo_[kSide].command(cell_.radial_stress, cell_.lateral_area);
    });
    for (int k : {kBottom, kTop}) {
      sim_.set_wall_controller(index(k), [this, k](const Wall& wall, double) -> Vec3 {
        if (mode_[k] == Mode::strain) return speed_[k] * wall.normal;
        return servo_[k].command(platen_stress(wall, cell_), cell_.end_area) * wall.normal;
      });
    }
  }
  ~CylinderCell() override {
    sim_.set_wall_radius_controller(walls_.cylinder, nullptr);
    sim_.set_wall_controller(walls_.bottom, nullptr);
    sim_.set_wall_controller(walls_.top, nullptr);
  }
  CylinderCell(const CylinderCell&) = delete;
  CylinderCell& operator=(const CylinderCell&) = delete;

  void hold_isotropic(double stress) override {
    for (int k = 0; k < 3; ++k) {
      mode_[k] = Mode::servo;
      servo_[k].set_target(stress);
      servo_[k].set_integral(false);
    }
  }

  void start_loading(double confining, double axial_strain_rate) override {
    servo_[kSide].set_target(confining);
    servo_[kSide].set_integral(true);
    for (int k : {kBottom, kTop}) {
      mode_[k] = Mode::strain;
      speed_[k] = 0.5 * axial_strain_rate * cell_.height;
    }
  }

  void step() override {
    cell_ = measure_cylinder(sim_.walls(), walls_);
    if (steps_ % kGainInterval == 0) refresh_gains();
    sim_.step();
    ++steps_;
    cell_ = measure_cylinder(sim_.walls(), walls_);
  }

  void check_consolidated() const override { check_width("consolidated"); }

  double largest_error() const override {
    double e = 0;
    for (int k = 0; k < 3; ++k) {
      if (mode_[k] != Mode::servo) continue;
      const double s = k == kSide ? cell_.radial_stress : platen_stress(sim_.walls()[index(k)], cell_);
      e = std::max(e, std::abs(s - servo_[k].target()) / servo_[k].target());
    }
    return e;
  }

  CellReading reading() const override {
    return {cell_.height, cell_.volume, Vec3(cell_.radial_stress, cell_.radial_stress, cell_.axial_stress)};
  }

 private:
  // Too few grains across and the radial push is that of a few force chains, not a continuum
  // stress; the consolidated sample is the narrowest before loading.
  void check_width(const char* state) const {
    const double across = largest_ > 0 ? 2 * cell_.radius / largest_ : 0;
    if (across < cfg_.min_particles_across)
      throw Error("labtest.cell.min_particles_across: the " + std::string(state) + " sample in cylinder '" +
                  cfg_.cylinder + "' (radius " + fmt(cell_.radius) + " m) is " + fmt(across) +
                  " largest grain diameters (" + fmt(largest_) + " m) across, fewer than " +
                  fmt(cfg_.min_particles_across) + "; use a wider cylinder or smaller grains");
  }

  std::size_t index(int k) const { return k == kSide ? walls_.cylinder : k == kBottom ? walls_.bottom : walls_.top; }

  void refresh_gains() {
    const ParticleState& ps = sim_.particles();
    const PairTable& pairs = sim_.pairs();
    const MaterialId grain = grain_material(ps);
    for (int k = 0; k < 3; ++k) {
      if (mode_[k] != Mode::servo) continue;
      const Wall& wall = sim_.walls()[index(k)];
      const double floor =
          share_stiffness(pairs(grain, wall.material), 0.5 * grains_.mean_diameter, servo_[k].target());
      servo_[k].set_stiffness(std::max(wall_contact_stiffness(wall, ps, pairs), floor), sim_.dt());
    }
  }

  Simulation& sim_;
  const CylinderCellConfig& cfg_;
  double largest_ = 0;  // m, diameter of the largest grain
  CylinderCellWalls walls_;
  std::array<Mode, 3> mode_{};
  std::array<StressServo, 3> servo_{};
  std::array<double, 3> speed_{};
  CylinderMeasure cell_;
  long steps_ = 0;
};

}  // namespace

std::unique_ptr<ElementCell> make_cylinder_cell(Simulation& sim, const LabtestConfig& cfg) {
  return std::make_unique<CylinderCell>(sim, cfg);
}

}  // namespace soil_dem::labtest::detail
