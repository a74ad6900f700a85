#include "soil_dem/labtest/element_test.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "soil_dem/labtest/contact_stress.h"
#include "soil_dem/labtest/servo.h"

namespace soil_dem::labtest {

namespace {

// The servo gains follow the contact stiffness, which changes as contacts form and load; every
// this many steps is often enough (a stiffness change within it is far below the 1/fraction margin).
constexpr long kGainInterval = 10;

enum class FaceMode { fixed, servo, strain };

// Drives the six faces through wall controllers for its lifetime.
class CellDriver {
 public:
  CellDriver(Simulation& sim, const LabtestConfig& cfg) : sim_(sim) {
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
  ~CellDriver() {
    for (std::size_t w : faces_) sim_.set_wall_controller(w, nullptr);
  }
  CellDriver(const CellDriver&) = delete;
  CellDriver& operator=(const CellDriver&) = delete;

  void set_servo(int face, double stress, bool integral = false) {
    mode_[face] = FaceMode::servo;
    servo_[face].set_target(stress);
    servo_[face].set_integral(integral);
  }
  void set_fixed(int face) { mode_[face] = FaceMode::fixed; }
  void set_strain(int face, double inward_speed) {
    mode_[face] = FaceMode::strain;
    speed_[face] = inward_speed;
  }

  void step() {
    cell_ = measure_cell(sim_.walls(), faces_);
    if (steps_ % kGainInterval == 0) refresh_gains();
    sim_.step();
    ++steps_;
    cell_ = measure_cell(sim_.walls(), faces_);
  }

  const CellMeasure& cell() const { return cell_; }
  const GrainStats& grains() const { return grains_; }
  double face_stress_now(int f) const { return face_stress(sim_.walls()[faces_[f]], cell_, f / 2); }
  bool is_servo(int f) const { return mode_[f] == FaceMode::servo; }
  double target(int f) const { return servo_[f].target(); }
  double porosity() const {
    const double vs = cell_.volume > 0 ? grains_.solid_volume : 0;
    return cell_.volume > 0 ? 1.0 - vs / cell_.volume : 0;
  }

 private:
  void refresh_gains() {
    const ParticleState& ps = sim_.particles();
    const PairTable& pairs = sim_.pairs();
    MaterialId grain = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.active(i)) {
        grain = ps.material[i];
        break;
      }
    for (int f = 0; f < 6; ++f) {
      if (mode_[f] != FaceMode::servo) continue;
      const Wall& wall = sim_.walls()[faces_[f]];
      const double floor =
          share_stiffness(pairs(grain, wall.material), 0.5 * grains_.mean_diameter, servo_[f].target());
      servo_[f].set_stiffness(std::max(wall_contact_stiffness(wall, ps, pairs), floor), sim_.dt());
    }
  }

  Simulation& sim_;
  std::array<std::size_t, 6> faces_{};
  std::array<FaceMode, 6> mode_{};
  std::array<StressServo, 6> servo_{};
  std::array<double, 6> speed_{};
  CellMeasure cell_;
  GrainStats grains_;
  long steps_ = 0;
};

double largest_error(const CellDriver& d) {
  double e = 0;
  for (int f = 0; f < 6; ++f)
    if (d.is_servo(f)) e = std::max(e, std::abs(d.face_stress_now(f) - d.target(f)) / d.target(f));
  return e;
}

double kinetic_ratio(const Simulation& sim) {
  const EnergyReport e = sim.energies();
  return e.elastic > 0 ? e.kinetic() / e.elastic : std::numeric_limits<double>::infinity();
}

// Steps until every servo face is within tolerance and the sample is quasi-static, checked every
// check_interval; returns false when `max_time` (s, of this call) runs out first.
bool hold_until_quiet(Simulation& sim, CellDriver& d, const ConsolidationConfig& c, double max_time,
                      ConsolidationReport& rep) {
  const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
  const double t0 = sim.time();
  for (;;) {
    for (long k = 0; k < check; ++k) d.step();
    rep.steps += check;
    rep.max_error = largest_error(d);
    rep.kinetic_ratio = kinetic_ratio(sim);
    if (rep.max_error <= c.tolerance && rep.kinetic_ratio <= c.kinetic_ratio) return true;
    if (sim.time() - t0 >= max_time) return false;
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

ConsolidationReport consolidate_with(Simulation& sim, CellDriver& d, const LabtestConfig& cfg, double confining) {
  // A 3-D sample is consolidated isotropically in either test; plane-strain discs never touch
  // the y faces, which therefore stay where they are.
  const bool fixed_y = cfg.kind == LabtestKind::biaxial && sim.scene().simulation.plane_strain;
  for (int f = 0; f < 6; ++f) {
    if (fixed_y && f / 2 == 1)
      d.set_fixed(f);
    else
      d.set_servo(f, confining);
  }
  ConsolidationReport rep;
  const ConsolidationConfig& c = cfg.consolidation;
  const double t0 = sim.time();
  bool done = false;
  {
    // Lowered friction packs the sample denser; the scene's own settings then hold it.
    PhaseOverrides o = sim.phase().overrides();
    if (c.friction) o.friction = *c.friction;
    if (c.global_damping) o.global_damping = *c.global_damping;
    ScopedPhase phase(sim, o);
    done = hold_until_quiet(sim, d, c, c.max_time, rep);
  }
  if (done && (c.friction || c.global_damping)) {
    // The restored friction re-evaluates with the next forces; hold until quiet under it.
    sim.particles_edited();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  rep.time = sim.time() - t0;
  rep.stress = d.cell().stress;
  rep.porosity = d.porosity();
  rep.contact_stress = contact_stress(sim, d.cell().volume).diagonal();
  if (!done)
    throw Error("labtest.consolidation.max_time: the sample did not consolidate to " + fmt(confining) +
                " Pa within " + fmt(c.max_time) + " s: largest face stress error " + fmt(rep.max_error) +
                " (tolerance " + fmt(c.tolerance) + "), kinetic/elastic energy " + fmt(rep.kinetic_ratio) +
                " (limit " + fmt(c.kinetic_ratio) +
                "); raise max_time or servo.max_speed, or add consolidation.global_damping");
  return rep;
}

struct RowAccumulator {
  TestRow sum;
  long n = 0;
  void add(const TestRow& r) {
    sum.axial_strain += r.axial_strain;
    sum.volumetric_strain += r.volumetric_strain;
    sum.s1 += r.s1;
    sum.s2 += r.s2;
    sum.s3 += r.s3;
    sum.porosity += r.porosity;
    sum.time += r.time;
    ++n;
  }
  TestRow mean() const {
    TestRow m = sum;
    const double k = 1.0 / static_cast<double>(n);
    m.axial_strain *= k;
    m.volumetric_strain *= k;
    m.s1 *= k;
    m.s2 *= k;
    m.s3 *= k;
    m.porosity *= k;
    m.time *= k;
    return m;
  }
};

}  // namespace

double inertial_number(double strain_rate, double mean_diameter, double density, double pressure) {
  return strain_rate * mean_diameter * std::sqrt(density / pressure);
}

double initial_inertial_number(const Simulation& sim, const LabtestConfig& cfg) {
  const auto faces = find_cell_faces(sim.walls(), cfg.cell);
  const CellMeasure cell = measure_cell(sim.walls(), faces);
  const GrainStats g = grain_stats(sim.particles(), sim.scene().simulation.plane_strain, cell.length.y());
  return inertial_number(cfg.axial_strain_rate, g.mean_diameter, g.density, cfg.confining_pressures.front());
}

ConsolidationReport consolidate(Simulation& sim, const LabtestConfig& cfg, double confining) {
  CellDriver d(sim, cfg);
  return consolidate_with(sim, d, cfg, confining);
}

TestRun run_element_test(Simulation& sim, const LabtestConfig& cfg, double confining,
                         const std::function<void(const TestRow&)>& on_row) {
  CellDriver d(sim, cfg);
  TestRun run;
  run.kind = cfg.kind;
  run.confining = confining;
  run.axial_strain_rate = cfg.axial_strain_rate;
  run.grains = d.grains();
  run.consolidation = consolidate_with(sim, d, cfg, confining);

  const bool biaxial = cfg.kind == LabtestKind::biaxial;
  const double h0 = d.cell().length.z(), v0 = d.cell().volume;
  // The lateral faces follow the sample's dilation: integral action removes their lag.
  for (int f = 0; f < 4; ++f) {
    if (biaxial && f / 2 == 1)
      d.set_fixed(f);  // plane strain: e2 = 0
    else
      d.set_servo(f, confining, true);
  }
  // Both end faces move, each at half the rate: the sample's middle stays put.
  d.set_strain(4, 0.5 * cfg.axial_strain_rate * h0);
  d.set_strain(5, 0.5 * cfg.axial_strain_rate * h0);
  const double t0 = sim.time();
  auto row_now = [&]() {
    const CellMeasure& c = d.cell();
    TestRow r;
    r.axial_strain = (h0 - c.length.z()) / h0;
    r.volumetric_strain = (v0 - c.volume) / v0;
    r.s1 = c.stress.z();
    r.s2 = c.stress.y();
    r.s3 = biaxial ? c.stress.x() : 0.5 * (c.stress.x() + c.stress.y());
    r.porosity = d.porosity();
    r.time = sim.time() - t0;
    return r;
  };
  const bool discs = sim.scene().simulation.plane_strain;
  auto finish_row = [&](TestRow r) {
    if (!biaxial) r.s2 = r.s3;
    r.q = r.s1 - r.s3;
    // Plane-strain discs carry no out-of-plane stress (s2 = 0 on the untouched y faces): their
    // mean stress is the in-plane one.
    r.p = discs ? 0.5 * (r.s1 + r.s3) : (r.s1 + r.s2 + r.s3) / 3.0;
    r.inertial_number = r.p > 0 ? inertial_number(cfg.axial_strain_rate, run.grains.mean_diameter,
                                                 run.grains.density, r.p)
                                : std::numeric_limits<double>::infinity();
    run.rows.push_back(r);
    if (on_row) on_row(r);
  };
  finish_row(row_now());
  RowAccumulator acc;
  double next = cfg.record_strain_interval;
  const long max_steps = static_cast<long>(std::ceil(1.5 * cfg.max_axial_strain / (cfg.axial_strain_rate * sim.dt())));
  for (;;) {
    d.step();
    ++run.steps;
    const TestRow r = row_now();
    acc.add(r);
    if (r.axial_strain >= next - 1e-12 || r.axial_strain >= cfg.max_axial_strain) {
      finish_row(acc.mean());
      acc = RowAccumulator{};
      next += cfg.record_strain_interval;
    }
    if (r.axial_strain >= cfg.max_axial_strain) {
      run.final_face_stress = d.cell().stress;
      run.final_contact_stress = contact_stress(sim, d.cell().volume).diagonal();
      break;
    }
    if (run.steps > max_steps)
      throw Error("labtest: the axial strain reached only " + fmt(r.axial_strain) + " after " +
                  std::to_string(run.steps) + " steps (the end faces are driven at the axial strain rate)");
  }
  return run;
}

}  // namespace soil_dem::labtest
