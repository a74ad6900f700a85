// The element tests' six-faced box cell: each face is fixed, stress-controlled (servo) or
// strain-controlled, driven through a wall controller for the cell's lifetime.
#include <array>
#include <cmath>

#include "element_cell.h"
#include "soil_dem/labtest/servo.h"

namespace soil_dem::labtest::detail {

namespace {

enum class FaceMode { fixed, servo, strain };

class BoxCell final : public ElementCell {
 public:
  BoxCell(Simulation& sim, const LabtestConfig& cfg) : sim_(sim), cfg_(cfg) {
    faces_ = find_cell_faces(sim.walls(), cfg.cell);
    cell_ = measure_cell(sim.walls(), faces_);
    grains_ = grain_stats(sim.particles(), sim.scene().simulation.plane_strain, cell_.length.y());
    const double max_speed = cfg.servo.max_speed ? *cfg.servo.max_speed : 1e-4 * grains_.mean_diameter / sim.dt();
    for (auto& s : servo_) s = StressServo(cfg.servo.fraction, max_speed);
    for (int f = 0; f < 6; ++f) {
      sim_.set_wall_controller(faces_[f], [this, f](const Wall& wall, double) -> Vec3 {
        const int axis = f / 2;
        switch (mode_[f]) {
          case FaceMode::servo: return servo_[f].command(face_stress(wall, cell_, axis), cell_.area[axis]) * wall.normal;
          case FaceMode::strain: return speed_[f] * wall.normal;
          case FaceMode::fixed: break;
        }
        return Vec3::Zero();
      });
    }
  }
  ~BoxCell() override {
    for (std::size_t w : faces_) sim_.set_wall_controller(w, nullptr);
  }
  BoxCell(const BoxCell&) = delete;
  BoxCell& operator=(const BoxCell&) = delete;

  void hold_isotropic(double stress) override {
    const bool fixed_y = cfg_.kind == LabtestKind::biaxial && sim_.scene().simulation.plane_strain;
    for (int f = 0; f < 6; ++f) {
      if (fixed_y && f / 2 == 1)
        mode_[f] = FaceMode::fixed;
      else
        set_servo(f, stress, false);
    }
  }

  void start_loading(double confining, double axial_strain_rate) override {
    const bool biaxial = cfg_.kind == LabtestKind::biaxial;
    // The lateral faces follow the sample's dilation: integral action removes their lag.
    for (int f = 0; f < 4; ++f) {
      if (biaxial && f / 2 == 1)
        mode_[f] = FaceMode::fixed;  // plane strain: e2 = 0
      else
        set_servo(f, confining, true);
    }
    const double h0 = cell_.length.z();
    for (int f = 4; f < 6; ++f) {
      mode_[f] = FaceMode::strain;
      speed_[f] = 0.5 * axial_strain_rate * h0;
    }
  }

  void step() override {
    cell_ = measure_cell(sim_.walls(), faces_);
    if (steps_ % kGainInterval == 0) refresh_gains();
    sim_.step();
    ++steps_;
    cell_ = measure_cell(sim_.walls(), faces_);
  }

  double largest_error() const override {
    double e = 0;
    for (int f = 0; f < 6; ++f) {
      if (mode_[f] != FaceMode::servo) continue;
      const double s = face_stress(sim_.walls()[faces_[f]], cell_, f / 2);
      e = std::max(e, std::abs(s - servo_[f].target()) / servo_[f].target());
    }
    return e;
  }

  CellReading reading() const override { return {cell_.length.z(), cell_.volume, cell_.stress}; }

 private:
  void set_servo(int f, double stress, bool integral) {
    mode_[f] = FaceMode::servo;
    servo_[f].set_target(stress);
    servo_[f].set_integral(integral);
  }

  void refresh_gains() {
    const ParticleState& ps = sim_.particles();
    const PairTable& pairs = sim_.pairs();
    const MaterialId grain = grain_material(ps);
    for (int f = 0; f < 6; ++f) {
      if (mode_[f] != FaceMode::servo) continue;
      const Wall& wall = sim_.walls()[faces_[f]];
      const double floor =
          share_stiffness(pairs(grain, wall.material), 0.5 * grains_.mean_diameter, servo_[f].target());
      servo_[f].set_stiffness(std::max(wall_contact_stiffness(wall, ps, pairs), floor), sim_.dt());
    }
  }

  Simulation& sim_;
  const LabtestConfig& cfg_;
  std::array<std::size_t, 6> faces_{};
  std::array<FaceMode, 6> mode_{};
  std::array<StressServo, 6> servo_{};
  std::array<double, 6> speed_{};
  CellMeasure cell_;
  long steps_ = 0;
};

}  // namespace

std::unique_ptr<ElementCell> make_box_cell(Simulation& sim, const LabtestConfig& cfg) {
  return std::make_unique<BoxCell>(sim, cfg);
}

}  // namespace soil_dem::labtest::detail
