#include "soil_dem/labtest/torsional_shear.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "soil_dem/labtest/oedometer.h"
#include "soil_dem/labtest/servo.h"

namespace soil_dem::labtest {

namespace {

// As in the other tests: the servo's gain follows the platen's contact stiffness, refreshed this often.
constexpr long kGainInterval = 10;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

std::size_t wall_index(const std::vector<Wall>& walls, const std::string& name, WallKind kind, const char* key) {
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].name != name) continue;
    if (walls[w].kind != kind)
      throw Error(std::string("labtest.") + key + ": wall '" + name + "' must be a " +
                  (kind == WallKind::plane ? "plane" : "cylinder"));
    return w;
  }
  throw Error(std::string("labtest.") + key + ": no wall '" + name + "'");
}

MaterialId first_grain_material(const ParticleState& ps) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) return ps.material[i];
  return 0;
}

// Holds the top platen on the vertical stress (servo) and turns it as told; the bottom stays put.
class PlatenDriver {
 public:
  PlatenDriver(Simulation& sim, const LabtestConfig& cfg) : sim_(sim) {
    const TorsionalConfig& t = cfg.torsional;
    const auto& walls = sim.walls();
    cylinder_ = wall_index(walls, t.cylinder, WallKind::cylinder, "cylinder");
    bottom_ = wall_index(walls, t.bottom, WallKind::plane, "bottom");
    top_ = wall_index(walls, t.top, WallKind::plane, "top");
    radius_ = walls[cylinder_].radius;
    area_ = M_PI * radius_ * radius_;
    grains_ = grain_stats(sim.particles(), false, 0);
    const double max_speed = cfg.servo.max_speed ? *cfg.servo.max_speed : 1e-4 * grains_.mean_diameter / sim.dt();
    servo_ = StressServo(cfg.servo.fraction, max_speed);
    servo_.set_target(t.vertical_stress);
    sim_.set_wall_controller(top_, [this](const Wall& wall, double) -> Vec3 {
      const double v = servo_on_ ? servo_.command(wall.normal_load() / area_, area_) : speed_;
      return v * wall.normal;
    });
  }
  ~PlatenDriver() {
    sim_.set_wall_controller(top_, nullptr);
    sim_.set_wall_angular_velocity(top_, Vec3::Zero());
  }
  PlatenDriver(const PlatenDriver&) = delete;
  PlatenDriver& operator=(const PlatenDriver&) = delete;

  void approach(double speed) {
    servo_on_ = false;
    speed_ = speed;
  }
  void hold() { servo_on_ = true; }
  // The platen turns about its normal at `omega` (rad/s) during the next step.
  void turn(double omega) { sim_.set_wall_angular_velocity(top_, omega * top().normal); }

  void step() {
    if (servo_on_ && steps_ % kGainInterval == 0) refresh_gain();
    sim_.step();
    ++steps_;
  }

  const Wall& top() const { return sim_.walls()[top_]; }
  const Wall& bottom() const { return sim_.walls()[bottom_]; }
  double height() const { return (top().point - bottom().point).dot(bottom().normal); }
  double top_force() const { return top().normal_load(); }
  double vertical_stress() const { return top_force() / area_; }
  // The platen's torque on the sample about its normal: the opposite of the particles' on it.
  double torque() const { return -top().torque.dot(top().normal); }
  double rotation() const { return top().rotation - bottom().rotation; }
  double lateral_stress() const { return cylinder_radial_load(sim_, cylinder_) / (2 * M_PI * radius_ * height()); }
  double porosity() const { return 1.0 - grains_.solid_volume / (area_ * height()); }
  double radius() const { return radius_; }
  double area() const { return area_; }
  double max_speed() const { return servo_.max_speed(); }
  const GrainStats& grains() const { return grains_; }
  double stress_error() const { return std::abs(vertical_stress() - servo_.target()) / servo_.target(); }

 private:
  void refresh_gain() {
    const ParticleState& ps = sim_.particles();
    const Wall& wall = top();
    const PairParams& p = sim_.pairs()(first_grain_material(ps), wall.material);
    const double floor = share_stiffness(p, 0.5 * grains_.mean_diameter, servo_.target());
    servo_.set_stiffness(std::max(wall_contact_stiffness(wall, ps, sim_.pairs()), floor), sim_.dt());
  }

  Simulation& sim_;
  std::size_t cylinder_ = 0, bottom_ = 0, top_ = 0;
  double radius_ = 0, area_ = 0;
  GrainStats grains_;
  StressServo servo_;
  bool servo_on_ = false;
  double speed_ = 0;
  long steps_ = 0;
};

double kinetic_ratio(const Simulation& sim) {
  const EnergyReport e = sim.energies();
  return e.elastic > 0 ? e.kinetic() / e.elastic : std::numeric_limits<double>::infinity();
}

bool hold_until_quiet(Simulation& sim, PlatenDriver& d, const ConsolidationConfig& c, double max_time,
                      ConsolidationReport& rep) {
  const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
  const double t0 = sim.time();
  for (;;) {
    for (long k = 0; k < check; ++k) d.step();
    rep.steps += check;
    rep.max_error = d.stress_error();
    rep.kinetic_ratio = kinetic_ratio(sim);
    if (rep.max_error <= c.tolerance && rep.kinetic_ratio <= c.kinetic_ratio) return true;
    if (sim.time() - t0 >= max_time) return false;
  }
}

// The platen closes in at the servo's top speed until it first carries the stress (a loose sample
// gives way far more softly than the platen's contacts suggest), then the servo holds it until
// the sample is quiet; with consolidation overrides, once with them and once without.
ConsolidationReport seat(Simulation& sim, PlatenDriver& d, const LabtestConfig& cfg) {
  const double stress = cfg.torsional.vertical_stress;
  const ConsolidationConfig& c = cfg.consolidation;
  ConsolidationReport rep;
  const double t0 = sim.time();
  bool done = false;
  {
    PhaseOverrides o = sim.phase().overrides();
    if (c.friction) o.friction = *c.friction;
    if (c.global_damping) o.global_damping = *c.global_damping;
    ScopedPhase phase(sim, o);
    const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
    d.approach(d.max_speed());
    while (d.vertical_stress() < stress && sim.time() - t0 < c.max_time) {
      for (long k = 0; k < check && d.vertical_stress() < stress; ++k) {
        d.step();
        ++rep.steps;
      }
    }
    d.hold();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  if (done && (c.friction || c.global_damping)) {
    sim.particles_edited();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  rep.time = sim.time() - t0;
  const double lateral = d.lateral_stress();
  rep.stress = Vec3(lateral, lateral, d.vertical_stress());
  rep.porosity = d.porosity();
  if (!done)
    throw Error("labtest.consolidation.max_time: the top platen did not seat the sample at " + fmt(stress) +
                " Pa within " + fmt(c.max_time) + " s: stress error " + fmt(rep.max_error) + " (tolerance " +
                fmt(c.tolerance) + "), kinetic/elastic energy " + fmt(rep.kinetic_ratio) + " (limit " +
                fmt(c.kinetic_ratio) + "); raise max_time or servo.max_speed, or add consolidation.global_damping");
  return rep;
}

void check_particles_across(const PlatenDriver& d, const TorsionalConfig& t) {
  const double across = 2 * d.radius() / d.grains().mean_diameter;
  if (across < t.min_particles_across)
    throw Error("labtest.min_particles_across: the cylinder is " + fmt(across) +
                " mean grain diameters across, fewer than " + fmt(t.min_particles_across) +
                ": the torque of so few grains is no shear stress of a continuum; use a wider cylinder or smaller grains");
}

}  // namespace

double torsional_frequency_bound(const Simulation& sim, const LabtestConfig& cfg) {
  const TorsionalConfig& t = cfg.torsional;
  const auto& walls = sim.walls();
  const double r = walls[wall_index(walls, t.cylinder, WallKind::cylinder, "cylinder")].radius;
  const Wall& bottom = walls[wall_index(walls, t.bottom, WallKind::plane, "bottom")];
  const Wall& top = walls[wall_index(walls, t.top, WallKind::plane, "top")];
  const double h = (top.point - bottom.point).dot(bottom.normal);
  const ParticleState& ps = sim.particles();
  double mass = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) mass += ps.mass[i];
  const scene::MaterialConfig& m = sim.scene().materials.at(first_grain_material(ps));
  const double g_solid = m.youngs_modulus / (2 * (1 + m.poisson_ratio));
  // The seated sample is shorter and denser; its height is at least the grains' at random close
  // packing, and its bulk density at most the solid's: the bound uses the lower height and the
  // lower density, both of which raise it.
  const double h_min = std::min(h, grain_stats(ps, false, 0).solid_volume / (0.64 * M_PI * r * r));
  const double rho_bulk = mass / (M_PI * r * r * h);
  return std::sqrt(g_solid / rho_bulk) / (2 * h_min);
}

TorsionalAmplitude analyse_amplitude(const std::vector<TorsionalRow>& rows, int amplitude, int cycles, int analysed) {
  std::vector<const TorsionalRow*> used;
  for (const TorsionalRow& r : rows)
    if (r.amplitude == amplitude && r.cycle >= cycles - analysed) used.push_back(&r);
  TorsionalAmplitude a;
  if (used.size() < 4) return a;
  double g_lo = used[0]->shear_strain, g_hi = g_lo, t_lo = used[0]->shear_stress, t_hi = t_lo, sv = 0;
  // W_D: the loop integral of tau d gamma (trapezoids), closed from the last row to the first;
  // the mean over the analysed cycles.
  double loop = 0;
  for (std::size_t k = 0; k < used.size(); ++k) {
    const TorsionalRow& p = *used[k];
    const TorsionalRow& q = *used[(k + 1) % used.size()];
    loop += 0.5 * (p.shear_stress + q.shear_stress) * (q.shear_strain - p.shear_strain);
    g_lo = std::min(g_lo, p.shear_strain);
    g_hi = std::max(g_hi, p.shear_strain);
    t_lo = std::min(t_lo, p.shear_stress);
    t_hi = std::max(t_hi, p.shear_stress);
    sv += p.vertical_stress;
  }
  a.strain_amplitude = 0.5 * (g_hi - g_lo);
  a.stress_amplitude = 0.5 * (t_hi - t_lo);
  a.shear_modulus = a.strain_amplitude > 0 ? a.stress_amplitude / a.strain_amplitude : 0;
  a.loop_area = loop / analysed;
  a.strain_energy = 0.5 * a.stress_amplitude * a.strain_amplitude;
  a.damping_ratio = a.strain_energy > 0 ? a.loop_area / (4 * M_PI * a.strain_energy) : 0;
  a.mean_vertical_stress = sv / static_cast<double>(used.size());
  return a;
}

TorsionalRun run_torsional_shear(Simulation& sim, const LabtestConfig& cfg,
                                 const std::function<void(const TorsionalRow&)>& on_row) {
  const TorsionalConfig& t = cfg.torsional;
  const double bound = torsional_frequency_bound(sim, cfg);
  if (t.frequency > t.frequency_ratio_limit * bound)
    throw Error("labtest.frequency: " + fmt(t.frequency) + " Hz is dynamic for any sample of this cell: above " +
                fmt(t.frequency_ratio_limit) + " (labtest.frequency_ratio_limit) of " + fmt(bound) +
                " Hz, the highest natural frequency its grains allow (their solid's shear wave over twice the height)");
  PlatenDriver d(sim, cfg);
  check_particles_across(d, t);
  TorsionalRun run;
  run.grains = d.grains();
  run.radius = d.radius();
  run.equivalent_radius = t.radius_fraction * d.radius();
  run.seating = seat(sim, d, cfg);
  run.h0 = d.height();
  run.mean_stress = (run.seating.stress.z() + 2 * run.seating.stress.x()) / 3;

  // The loops are measured without global damping: Cundall's damping is itself hysteretic (a
  // force against the velocity's sign) and would add its own loop area to the sample's.
  PhaseOverrides o = sim.phase().overrides();
  o.global_damping = 0.0;
  ScopedPhase phase(sim, o);
  const double dt = sim.dt();
  // A whole number of steps per row, so that every cycle ends at theta = 0 to rounding and the
  // next amplitude starts from it; the frequency run is that of the rounded period (reported).
  const long steps_per_row = std::max(1L, std::lround(1.0 / (t.frequency * t.records_per_cycle * dt)));
  run.frequency = 1.0 / (static_cast<double>(steps_per_row * t.records_per_cycle) * dt);
  const double omega_f = 2 * M_PI * run.frequency;
  const double polar = 2 * M_PI * std::pow(run.radius, 3) / 3;  // tau = T / polar
  const double t0 = sim.time();
  for (std::size_t a = 0; a < t.shear_strain_amplitudes.size(); ++a) {
    const double gamma_a = t.shear_strain_amplitudes[a];
    const double theta_a = gamma_a * run.h0 / run.equivalent_radius;
    // Each amplitude starts at theta = 0; the platen's angle follows theta_a sin(omega t)
    // exactly at every step's end (the step's angular velocity is the angle's increment over dt).
    long k = 0;
    for (int c = 0; c < t.cycles; ++c) {
      for (int row = 0; row < t.records_per_cycle; ++row) {
        TorsionalRow sum;
        for (long s = 0; s < steps_per_row; ++s, ++k) {
          const double th0 = theta_a * std::sin(omega_f * k * dt);
          const double th1 = theta_a * std::sin(omega_f * (k + 1) * dt);
          d.turn((th1 - th0) / dt);
          d.step();
          sum.rotation += d.rotation();
          sum.torque += d.torque();
          sum.vertical_stress += d.vertical_stress();
          sum.height += d.height();
          sum.time += sim.time() - t0;
        }
        const double n = static_cast<double>(steps_per_row);
        TorsionalRow r;
        r.amplitude = static_cast<int>(a);
        r.cycle = c;
        r.time = sum.time / n;
        r.rotation = sum.rotation / n;
        r.torque = sum.torque / n;
        r.vertical_stress = sum.vertical_stress / n;
        r.height = sum.height / n;
        r.shear_strain = r.rotation * run.equivalent_radius / r.height;
        r.shear_stress = r.torque / polar;
        if (!std::isfinite(r.shear_stress) || !std::isfinite(r.shear_strain))
          throw Error("labtest.frequency: the torque or the rotation became non-finite at amplitude " + fmt(gamma_a));
        run.rows.push_back(r);
        if (on_row) on_row(r);
      }
    }
    run.steps += k;
    d.turn(0.0);
    TorsionalAmplitude am = analyse_amplitude(run.rows, static_cast<int>(a), t.cycles, t.analysed_cycles);
    am.target_strain = gamma_a;
    const double rho_bulk = run.grains.solid_volume * run.grains.density / (M_PI * run.radius * run.radius * run.h0);
    if (am.shear_modulus > 0) am.natural_frequency = std::sqrt(am.shear_modulus / rho_bulk) / (2 * run.h0);
    am.frequency_ratio = am.natural_frequency > 0 ? run.frequency / am.natural_frequency : std::numeric_limits<double>::infinity();
    am.inertial_number = inertial_number(omega_f * gamma_a, run.grains.mean_diameter, run.grains.density,
                                         std::max(run.mean_stress, 1e-300));
    run.amplitudes.push_back(am);
  }
  return run;
}

}  // namespace soil_dem::labtest
