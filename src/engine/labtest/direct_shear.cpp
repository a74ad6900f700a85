#include "soil_dem/labtest/direct_shear.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "soil_dem/labtest/contact_stress.h"
#include "soil_dem/labtest/servo.h"
#include "soil_dem/labtest/shear_box.h"

namespace soil_dem::labtest {

namespace {

// As in the other tests: the servo's gain follows the cap's contact stiffness, refreshed this often.
constexpr long kGainInterval = 10;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

std::size_t cap_index(const std::vector<Wall>& walls, const std::string& name) {
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].name == name) {
      if (walls[w].kind != WallKind::plane) throw Error("labtest.top: wall '" + name + "' must be a plane");
      return w;
    }
  throw Error("labtest.top: no wall '" + name + "'");
}

double kinetic_ratio(const Simulation& sim) {
  const EnergyReport e = sim.energies();
  return e.elastic > 0 ? e.kinetic() / e.elastic : std::numeric_limits<double>::infinity();
}

// The lower half's travel, read by its tool driver: at rest until `start`, then at `speed`
// along +x. Shared with the driver, which the simulation keeps after the test.
struct HalfMotion {
  double start = std::numeric_limits<double>::infinity();
  double speed = 0;
};

// The grain-size checks of the box, before anything is added to the simulation.
void check_sample(const ParticleState& ps, const GrainStats& g, const DirectShearConfig& d, double cap_z) {
  const ShearBoxConfig& b = d.box;
  for (const auto& [key, size] : {std::pair<const char*, double>{"length", b.length}, {"width", b.width}})
    if (size < kMinGrainsAcross * g.mean_diameter)
      throw Error(std::string("labtest.box.") + key + ": the box is " + fmt(size / g.mean_diameter) +
                  " mean grain diameters (" + fmt(g.mean_diameter) + " m) across; at least " +
                  fmt(kMinGrainsAcross) + " are needed (allowed: >= " + fmt(kMinGrainsAcross * g.mean_diameter) +
                  " m), or the strength is that of a few grain columns");
  double r_min = std::numeric_limits<double>::infinity();
  const double tol = 1e-9;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const Vec3& x = ps.position[i];
    const double r = ps.radius[i];
    r_min = std::min(r_min, r);
    if (std::abs(x.x()) + r > 0.5 * b.length + tol || std::abs(x.y()) + r > 0.5 * b.width + tol ||
        x.z() - r < -tol || x.z() + r > cap_z + tol)
      throw Error("labtest.box: a grain at (" + fmt(x.x()) + ", " + fmt(x.y()) + ", " + fmt(x.z()) +
                  ") m, radius " + fmt(r) + " m, is not inside the box (|x| <= " + fmt(0.5 * b.length) +
                  ", |y| <= " + fmt(0.5 * b.width) + ", 0 <= z <= the cap at " + fmt(cap_z) +
                  " m): generate the sample inside it");
  }
  if (d.gap >= r_min)
    throw Error("labtest.gap: " + fmt(d.gap) + " m lets the smallest grains (diameter " + fmt(2 * r_min) +
                " m) leave between the halves (allowed: below half their diameter, " + fmt(r_min) + " m)");
}

// Drives the cap (a wall controller) and the lower half (a tool) for its lifetime.
class ShearDriver {
 public:
  ShearDriver(Simulation& sim, const LabtestConfig& cfg) : sim_(sim), cfg_(cfg.direct_shear) {
    if (sim.step_count() != 0 || !sim.tools().empty())
      throw Error("labtest: the direct shear test needs a fresh simulation without tools");
    if (sim.model().options.tool_speed_bound < cfg_.shear_speed)
      throw Error("labtest.shear_speed: the simulation was built for tools up to " +
                  fmt(sim.model().options.tool_speed_bound) + " m/s (RunOptions::tool_speed_bound)");
    cap_ = cap_index(sim.walls(), cfg_.top);
    grains_ = grain_stats(sim.particles(), false, 0);
    check_sample(sim.particles(), grains_, cfg_, cap().point.z());
    area0_ = cfg_.box.length * cfg_.box.width;
    const double max_speed = cfg.servo.max_speed ? *cfg.servo.max_speed : 1e-4 * grains_.mean_diameter / sim.dt();
    servo_ = StressServo(cfg.servo.fraction, max_speed);
    const double rs = kBoxSpheroFraction * grains_.mean_diameter;
    const double frame = cfg_.max_displacement + grains_.mean_diameter;
    const MaterialId material = cap().material;
    motion_ = std::make_shared<HalfMotion>();
    lower_ = sim.add_tool(ToolBody("direct_shear.lower", lower_half_mesh(cfg_.box, rs, frame), rs, material),
                          [m = motion_](double t) {
                            ToolState s;
                            if (t > m->start) {
                              s.T_world_body.translation() = Vec3(m->speed * (t - m->start), 0, 0);
                              s.v_world = Vec3(m->speed, 0, 0);
                            }
                            return s;
                          });
    upper_ = sim.add_tool(ToolBody("direct_shear.upper", upper_half_mesh(cfg_.box, cfg_.gap, rs, frame), rs, material),
                 [](double) { return ToolState{}; });
    sim_.set_wall_controller(cap_, [this](const Wall& wall, double) -> Vec3 {
      const double v = servo_on_ ? servo_.command(wall.normal_load() / area0_, area0_) : speed_;
      return v * wall.normal;
    });
  }
  ~ShearDriver() { sim_.set_wall_controller(cap_, nullptr); }
  ShearDriver(const ShearDriver&) = delete;
  ShearDriver& operator=(const ShearDriver&) = delete;

  void hold(double stress, bool integral) {
    servo_on_ = true;
    servo_.set_target(stress);
    servo_.set_integral(integral);
  }
  void close_in() {
    servo_on_ = false;
    speed_ = servo_.max_speed();
  }
  void start_shear(double speed) {
    motion_->speed = speed;
    motion_->start = sim_.time();
  }

  void step() {
    if (servo_on_ && steps_ % kGainInterval == 0) refresh_gain();
    sim_.step();
    ++steps_;
  }

  const Wall& cap() const { return sim_.walls()[cap_]; }
  double height() const { return cap().point.z(); }
  double normal_force() const { return cap().normal_load(); }
  double shear_force() const { return -sim_.tools()[lower_].force_world.x(); }
  // The restraint's load, as a laboratory's load cell on the upper half reads it: the upper
  // half's and the cap's (cap friction) share along +x.
  double restraint_force() const { return sim_.tools()[upper_].force_world.x() + cap().force.x(); }
  double displacement() const { return sim_.tools()[lower_].state().T_world_body.translation().x(); }
  double area0() const { return area0_; }
  double porosity() const { return 1.0 - grains_.solid_volume / (area0_ * height()); }
  double normal_error() const { return std::abs(normal_force() / area0_ - servo_.target()) / servo_.target(); }
  const GrainStats& grains() const { return grains_; }

 private:
  void refresh_gain() {
    const ParticleState& ps = sim_.particles();
    MaterialId grain = 0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.active(i)) {
        grain = ps.material[i];
        break;
      }
    const double floor =
        share_stiffness(sim_.pairs()(grain, cap().material), 0.5 * grains_.mean_diameter, servo_.target());
    servo_.set_stiffness(std::max(wall_contact_stiffness(cap(), ps, sim_.pairs()), floor), sim_.dt());
  }

  Simulation& sim_;
  const DirectShearConfig& cfg_;
  std::size_t cap_ = 0, lower_ = 0, upper_ = 0;
  GrainStats grains_;
  double area0_ = 0;
  StressServo servo_;
  std::shared_ptr<HalfMotion> motion_;
  bool servo_on_ = false;
  double speed_ = 0;
  long steps_ = 0;
};

bool hold_until_quiet(Simulation& sim, ShearDriver& d, const ConsolidationConfig& c, double max_time,
                      ConsolidationReport& rep) {
  const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
  const double t0 = sim.time();
  for (;;) {
    for (long k = 0; k < check; ++k) d.step();
    rep.steps += check;
    rep.max_error = d.normal_error();
    rep.kinetic_ratio = kinetic_ratio(sim);
    if (rep.max_error <= c.tolerance && rep.kinetic_ratio <= c.kinetic_ratio) return true;
    if (sim.time() - t0 >= max_time) return false;
  }
}

ConsolidationReport consolidate(Simulation& sim, ShearDriver& d, const LabtestConfig& cfg, double stress) {
  ConsolidationReport rep;
  const ConsolidationConfig& c = cfg.consolidation;
  const DirectShearConfig& ds = cfg.direct_shear;
  const double shear_plane = ds.box.lower_height + ds.gap;
  const double t0 = sim.time();
  bool done = false;
  {
    PhaseOverrides o = sim.phase().overrides();
    if (c.friction) o.friction = *c.friction;
    if (c.global_damping) o.global_damping = *c.global_damping;
    ScopedPhase phase(sim, o);
    // As in the oedometer: the servo's gain is that of the cap's stiff contacts, under which a
    // loose sample would be crept through; the cap closes in at the servo's top speed until it
    // first carries the load, then holds it.
    d.close_in();
    while (d.normal_force() < stress * d.area0() && sim.time() - t0 < c.max_time) {
      d.step();
      ++rep.steps;
      if (d.height() <= shear_plane + d.grains().mean_diameter)
        throw Error("labtest.top: the cap came down to " + fmt(d.height()) + " m without carrying " +
                    fmt(stress) + " Pa: the sample does not fill the box above the shear plane at " +
                    fmt(shear_plane) + " m; generate more grains or lower labtest.box.lower_height");
    }
    d.hold(stress, false);
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  if (done && (c.friction || c.global_damping)) {
    sim.particles_edited();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  rep.time = sim.time() - t0;
  rep.stress = Vec3(0, 0, d.normal_force() / d.area0());
  rep.porosity = d.porosity();
  rep.contact_stress = contact_stress(sim, d.area0() * d.height()).diagonal();
  if (!done)
    throw Error("labtest.consolidation.max_time: the cap did not consolidate the sample at " + fmt(stress) +
                " Pa within " + fmt(c.max_time) + " s: stress error " + fmt(rep.max_error) + " (tolerance " +
                fmt(c.tolerance) + "), kinetic/elastic energy " + fmt(rep.kinetic_ratio) + " (limit " +
                fmt(c.kinetic_ratio) + "); raise max_time or servo.max_speed, or add consolidation.global_damping");
  if (d.height() < shear_plane + 2 * d.grains().mean_diameter)
    throw Error("labtest.top: the consolidated sample reaches " + fmt(d.height()) +
                " m, less than two mean diameters above the shear plane at " + fmt(shear_plane) +
                " m; generate more grains or lower labtest.box.lower_height");
  return rep;
}

double shear_inertial_number(const DirectShearConfig& d, const GrainStats& g, double sigma) {
  return inertial_number(d.shear_speed / (d.shear_band_thickness * g.mean_diameter), g.mean_diameter, g.density, sigma);
}

}  // namespace

double direct_shear_inertial_number(const Simulation& sim, const LabtestConfig& cfg) {
  const DirectShearConfig& d = cfg.direct_shear;
  return shear_inertial_number(d, grain_stats(sim.particles(), false, 0), d.normal_stresses.front());
}

DirectShearRun run_direct_shear(Simulation& sim, const LabtestConfig& cfg, double normal_stress,
                                const std::function<void(const DirectShearRow&)>& on_row) {
  const DirectShearConfig& ds = cfg.direct_shear;
  ShearDriver d(sim, cfg);
  DirectShearRun run;
  run.normal_stress = normal_stress;
  run.grains = d.grains();
  run.area0 = d.area0();
  run.shear_speed = ds.shear_speed;
  run.consolidation = consolidate(sim, d, cfg, normal_stress);
  run.h0 = d.height();
  const double rim = ds.box.lower_height + ds.gap + ds.box.upper_height;
  const double t0 = sim.time();

  auto finish = [&](DirectShearRow r) {
    r.area = ds.box.width * (ds.box.length - r.displacement);
    r.shear_stress = r.shear_force / r.area;
    r.normal_stress = r.normal_force / r.area;
    r.stress_ratio = r.normal_force > 0 ? r.shear_force / r.normal_force : 0;
    r.inertial_number = r.normal_stress > 0 ? shear_inertial_number(ds, run.grains, r.normal_stress)
                                            : std::numeric_limits<double>::infinity();
    if (!run.rows.empty())
      run.max_normal_error =
          std::max(run.max_normal_error, std::abs(r.normal_force / run.area0 - normal_stress) / normal_stress);
    run.rows.push_back(r);
    if (on_row) on_row(r);
  };
  auto now = [&] {
    DirectShearRow r;
    r.displacement = d.displacement();
    r.shear_force = d.shear_force();
    r.restraint_force = d.restraint_force();
    r.normal_force = d.normal_force();
    r.dilation = d.height() - run.h0;
    r.porosity = d.porosity();
    r.time = sim.time() - t0;
    return r;
  };
  finish(now());

  // The cap must keep rising with a dilating sample: integral action removes the proportional
  // servo's lag (servo.h).
  d.hold(normal_stress, true);
  d.start_shear(ds.shear_speed);
  const long removed = sim.removed_particles();
  DirectShearRow sum;
  long n = 0;
  double last = 0;
  for (;;) {
    d.step();
    ++run.steps;
    const DirectShearRow r = now();
    sum.displacement += r.displacement;
    sum.shear_force += r.shear_force;
    sum.restraint_force += r.restraint_force;
    sum.normal_force += r.normal_force;
    sum.dilation += r.dilation;
    sum.porosity += r.porosity;
    sum.time += r.time;
    ++n;
    const bool end = r.displacement >= ds.max_displacement;
    if (end || r.displacement - last >= ds.record_interval - 1e-15) {
      const double k = 1.0 / static_cast<double>(n);
      DirectShearRow m = sum;
      m.displacement *= k;
      m.shear_force *= k;
      m.restraint_force *= k;
      m.normal_force *= k;
      m.dilation *= k;
      m.porosity *= k;
      m.time *= k;
      finish(m);
      sum = DirectShearRow{};
      n = 0;
      last = r.displacement;
    }
    if (d.height() >= rim - 0.5 * run.grains.mean_diameter)
      throw Error("labtest.box.upper_height: the dilating sample lifted the cap to " + fmt(d.height()) +
                  " m, within half a grain of the upper half's rim at " + fmt(rim) +
                  " m; grains would escape: raise upper_height");
    if (end) break;
  }
  // A grain that left the domain left the box: the curve would be that of another sample.
  if (sim.removed_particles() > removed)
    throw Error("labtest.box: " + std::to_string(sim.removed_particles() - removed) +
                " grains left the box while shearing (through the gap or over the rim); lower labtest.gap or "
                "raise labtest.box.upper_height");
  return run;
}

}  // namespace soil_dem::labtest
