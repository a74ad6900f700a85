#include "soil_dem/labtest/oedometer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "soil_dem/labtest/contact_stress.h"
#include "soil_dem/labtest/servo.h"

namespace soil_dem::labtest {

namespace {

// As in the element tests: the servo's gain follows the contact stiffness, refreshed this often.
constexpr long kGainInterval = 10;
// The lateral load needs the contact list, which costs about a step to build: sampled this often.
constexpr long kLateralInterval = 10;
// Random close packing of spheres: no sample seats denser.
constexpr double kCloseSolidFraction = 0.64;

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

double kinetic_ratio(const Simulation& sim) {
  const EnergyReport e = sim.energies();
  return e.elastic > 0 ? e.kinetic() / e.elastic : std::numeric_limits<double>::infinity();
}

// Drives the top plate through a wall controller for its lifetime: a servo while seating, a set
// speed while loading and unloading.
class PlateDriver {
 public:
  PlateDriver(Simulation& sim, const LabtestConfig& cfg) : sim_(sim), cfg_(cfg.oedometer) {
    const auto& walls = sim.walls();
    cylinder_ = wall_index(walls, cfg_.cylinder, WallKind::cylinder, "cylinder");
    bottom_ = wall_index(walls, cfg_.bottom, WallKind::plane, "bottom");
    top_ = wall_index(walls, cfg_.top, WallKind::plane, "top");
    radius_ = walls[cylinder_].radius;
    area_ = M_PI * radius_ * radius_;
    grains_ = grain_stats(sim.particles(), false, 0);
    const double max_speed = cfg.servo.max_speed ? *cfg.servo.max_speed : 1e-4 * grains_.mean_diameter / sim.dt();
    servo_ = StressServo(cfg.servo.fraction, max_speed);
    sim_.set_wall_controller(top_, [this](const Wall& wall, double) -> Vec3 {
      const double v = servo_on_ ? servo_.command(wall.normal_load() / area_, area_) : speed_;
      return v * wall.normal;
    });
  }
  ~PlateDriver() { sim_.set_wall_controller(top_, nullptr); }
  PlateDriver(const PlateDriver&) = delete;
  PlateDriver& operator=(const PlateDriver&) = delete;

  void seat(double stress) {
    servo_on_ = true;
    servo_.set_target(stress);
  }
  void drive(double inward_speed) {
    servo_on_ = false;
    speed_ = inward_speed;
  }

  void step() {
    if (servo_on_ && steps_ % kGainInterval == 0) refresh_gain();
    sim_.step();
    ++steps_;
  }

  const Wall& top() const { return sim_.walls()[top_]; }
  const Wall& bottom() const { return sim_.walls()[bottom_]; }
  double height() const { return (top().point - bottom().point).dot(bottom().normal); }
  double top_force() const { return top().normal_load(); }
  double bottom_force() const { return bottom().normal_load(); }
  double lateral_stress() const { return cylinder_radial_load(sim_, cylinder_) / (2 * M_PI * radius_ * height()); }
  double porosity() const { return 1.0 - grains_.solid_volume / (area_ * height()); }
  double radius() const { return radius_; }
  double max_speed() const { return servo_.max_speed(); }
  double area() const { return area_; }
  const GrainStats& grains() const { return grains_; }
  double seating_error() const { return std::abs(top_force() / area_ - servo_.target()) / servo_.target(); }

 private:
  void refresh_gain() {
    const ParticleState& ps = sim_.particles();
    MaterialId grain = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.active(i)) {
        grain = ps.material[i];
        break;
      }
    const Wall& wall = top();
    const double floor =
        share_stiffness(sim_.pairs()(grain, wall.material), 0.5 * grains_.mean_diameter, servo_.target());
    servo_.set_stiffness(std::max(wall_contact_stiffness(wall, ps, sim_.pairs()), floor), sim_.dt());
  }

  Simulation& sim_;
  const OedometerConfig& cfg_;
  std::size_t cylinder_ = 0, bottom_ = 0, top_ = 0;
  double radius_ = 0, area_ = 0;
  GrainStats grains_;
  StressServo servo_;
  bool servo_on_ = false;
  double speed_ = 0;
  long steps_ = 0;
};

bool hold_until_quiet(Simulation& sim, PlateDriver& d, const ConsolidationConfig& c, double max_time,
                      ConsolidationReport& rep) {
  const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
  const double t0 = sim.time();
  for (;;) {
    for (long k = 0; k < check; ++k) d.step();
    rep.steps += check;
    rep.max_error = d.seating_error();
    rep.kinetic_ratio = kinetic_ratio(sim);
    if (rep.max_error <= c.tolerance && rep.kinetic_ratio <= c.kinetic_ratio) return true;
    if (sim.time() - t0 >= max_time) return false;
  }
}

ConsolidationReport seat(Simulation& sim, PlateDriver& d, const LabtestConfig& cfg) {
  const double stress = cfg.oedometer.seating_force_fraction * cfg.oedometer.target_force / d.area();
  ConsolidationReport rep;
  const ConsolidationConfig& c = cfg.consolidation;
  const double t0 = sim.time();
  bool done = false;
  {
    PhaseOverrides o = sim.phase().overrides();
    if (c.friction) o.friction = *c.friction;
    if (c.global_damping) o.global_damping = *c.global_damping;
    ScopedPhase phase(sim, o);
    // The servo's gain is set by the stiffness of the plate's contacts, but a loose sample
    // behind them gives way far more softly: under the servo alone the plate would creep through
    // it (a second of simulated time for the example). It therefore closes in at the servo's
    // top speed until it first carries the seating load, and only then holds it.
    const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
    d.drive(d.max_speed());
    while (d.top_force() < stress * d.area()) {
      if (sim.time() - t0 >= c.max_time) break;
      for (long k = 0; k < check && d.top_force() < stress * d.area(); ++k) {
        d.step();
        ++rep.steps;
      }
    }
    d.seat(stress);
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  if (done && (c.friction || c.global_damping)) {
    sim.particles_edited();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  rep.time = sim.time() - t0;
  const double lateral = d.lateral_stress();
  rep.stress = Vec3(lateral, lateral, d.top_force() / d.area());
  rep.porosity = d.porosity();
  rep.contact_stress = contact_stress(sim, d.area() * d.height()).diagonal();
  if (!done)
    throw Error("labtest.consolidation.max_time: the top plate did not seat the sample at " + fmt(stress) +
                " Pa within " + fmt(c.max_time) + " s: stress error " + fmt(rep.max_error) + " (tolerance " +
                fmt(c.tolerance) + "), kinetic/elastic energy " + fmt(rep.kinetic_ratio) + " (limit " +
                fmt(c.kinetic_ratio) + "); raise max_time or servo.max_speed, or add consolidation.global_damping");
  return rep;
}

struct RowSums {
  OedometerRow sum;
  long n = 0;
  double lateral = 0;
  long lateral_n = 0;
  void add(const OedometerRow& r) {
    sum.displacement += r.displacement;
    sum.axial_strain += r.axial_strain;
    sum.top_force += r.top_force;
    sum.bottom_force += r.bottom_force;
    sum.porosity += r.porosity;
    sum.time += r.time;
    ++n;
  }
  void add_lateral(double s) {
    lateral += s;
    ++lateral_n;
  }
};

}  // namespace

double cylinder_radial_load(const Simulation& sim, std::size_t wall) {
  const Wall& w = sim.walls()[wall];
  const std::int64_t id = -1 - static_cast<std::int64_t>(wall);
  double load = 0;
  for (const ContactRecord& c : sim.contacts()) {
    if (c.id_j != id) continue;
    const Vec3 rel = c.point - w.point;
    const Vec3 radial = rel - rel.dot(w.normal) * w.normal;
    const double rho = radial.norm();
    // The particle is pushed inward; the wall takes the opposite.
    if (rho > 0) load -= c.force_i.dot(radial / rho);
  }
  return load;
}

double oedometer_inertial_number(const Simulation& sim, const LabtestConfig& cfg) {
  const OedometerConfig& o = cfg.oedometer;
  const auto& walls = sim.walls();
  const double r = walls[wall_index(walls, o.cylinder, WallKind::cylinder, "cylinder")].radius;
  const Wall& bottom = walls[wall_index(walls, o.bottom, WallKind::plane, "bottom")];
  const Wall& top = walls[wall_index(walls, o.top, WallKind::plane, "top")];
  const GrainStats g = grain_stats(sim.particles(), false, 0);
  // The seated height is not known before seating; the height of the grains at random close
  // packing bounds it from below, and so the strain rate from above.
  const double area = M_PI * r * r;
  const double h = std::min((top.point - bottom.point).dot(bottom.normal), g.solid_volume / (kCloseSolidFraction * area));
  const double p = kInertialStressFraction * o.target_force / area;
  return inertial_number(o.plate_speed / h, g.mean_diameter, g.density, p);
}

OedometerRun run_oedometer(Simulation& sim, const LabtestConfig& cfg,
                           const std::function<void(const OedometerRow&)>& on_row) {
  const OedometerConfig& o = cfg.oedometer;
  PlateDriver d(sim, cfg);
  OedometerRun run;
  run.grains = d.grains();
  run.radius = d.radius();
  run.area = d.area();
  run.plate_speed = o.plate_speed;
  run.target_force = o.target_force;
  run.seating = seat(sim, d, cfg);
  run.h0 = d.height();
  const double t0 = sim.time();

  auto now = [&](OedometerPhase phase) {
    OedometerRow r;
    r.phase = phase;
    r.displacement = run.h0 - d.height();
    r.axial_strain = r.displacement / run.h0;
    r.top_force = d.top_force();
    r.bottom_force = d.bottom_force();
    r.porosity = d.porosity();
    r.time = sim.time() - t0;
    return r;
  };
  auto finish = [&](OedometerRow r) {
    r.axial_stress = r.top_force / run.area;
    const double p = (r.axial_stress + 2 * r.lateral_stress) / 3;
    const double rate = r.phase == OedometerPhase::seated ? 0.0 : o.plate_speed / (run.h0 - r.displacement);
    r.inertial_number = p > 0 ? inertial_number(rate, run.grains.mean_diameter, run.grains.density, p)
                              : std::numeric_limits<double>::infinity();
    run.rows.push_back(r);
    if (on_row) on_row(r);
  };
  {
    OedometerRow r0 = now(OedometerPhase::seated);
    r0.lateral_stress = d.lateral_stress();
    finish(r0);
  }

  RowSums acc;
  auto close_row = [&](OedometerPhase phase) {
    if (acc.n == 0) return;
    OedometerRow m = acc.sum;
    const double k = 1.0 / static_cast<double>(acc.n);
    m.phase = phase;
    m.displacement *= k;
    m.axial_strain *= k;
    m.top_force *= k;
    m.bottom_force *= k;
    m.porosity *= k;
    m.time *= k;
    m.lateral_stress = acc.lateral_n ? acc.lateral / static_cast<double>(acc.lateral_n) : d.lateral_stress();
    finish(m);
    acc = RowSums{};
  };

  // Loading: to the target force, or fail at half the seated height.
  d.drive(o.plate_speed);
  double last = 0;
  long step = 0;
  for (;;) {
    d.step();
    ++run.loading_steps;
    const OedometerRow r = now(OedometerPhase::loading);
    acc.add(r);
    if (++step % kLateralInterval == 0) acc.add_lateral(d.lateral_stress());
    if (r.top_force >= o.target_force) {
      run.peak_force = r.top_force;
      run.peak_strain = r.axial_strain;
      close_row(OedometerPhase::loading);
      break;
    }
    if (r.axial_strain - last >= o.record_strain_interval - 1e-15) {
      close_row(OedometerPhase::loading);
      last = r.axial_strain;
    }
    if (r.axial_strain >= 0.5)
      throw Error("labtest.target_force: the top plate carried " + fmt(r.top_force) + " N of the " +
                  fmt(o.target_force) + " N targeted after compressing the sample by half its seated height " +
                  fmt(run.h0) + " m");
  }
  run.peak_row = run.rows.size() - 1;

  // Unloading: back at the same speed until the force has fallen to its set share.
  d.drive(-o.plate_speed);
  last = run.peak_strain;
  step = 0;
  const double end_force = o.unload_force_fraction * o.target_force;
  for (;;) {
    d.step();
    ++run.unloading_steps;
    const OedometerRow r = now(OedometerPhase::unloading);
    acc.add(r);
    if (++step % kLateralInterval == 0) acc.add_lateral(d.lateral_stress());
    if (r.top_force <= end_force) {
      close_row(OedometerPhase::unloading);
      break;
    }
    if (last - r.axial_strain >= o.record_strain_interval - 1e-15) {
      close_row(OedometerPhase::unloading);
      last = r.axial_strain;
    }
    if (r.axial_strain <= run.peak_strain - 0.5)
      throw Error("labtest.unload_force_fraction: the top plate still carried " + fmt(r.top_force) +
                  " N after moving back by half the seated height (unloading ends below " + fmt(end_force) + " N)");
  }
  return run;
}

}  // namespace soil_dem::labtest
