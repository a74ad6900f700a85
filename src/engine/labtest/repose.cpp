#include "soil_dem/labtest/repose.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "soil_dem/tool/tool_body.h"

namespace soil_dem::labtest {

namespace {

// The tube's sphero-radius in mean grain diameters: thin against the grains, thick enough that
// no grain slips between facets.
constexpr double kSpheroFraction = 0.1;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// An open prism of `facets` faces whose dilated inner surface lies at `radius` from the axis
// at each face's middle; body origin on the axis at the bottom rim.
tool::TriangleMesh tube_mesh(double radius, double height, int facets, double rs) {
  tool::TriangleMesh m;
  const double corner = (radius + rs) / std::cos(M_PI / facets);
  for (int k = 0; k < facets; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / facets;
    m.vertices.emplace_back(corner * std::cos(a), corner * std::sin(a), 0.0);
    m.vertices.emplace_back(corner * std::cos(a), corner * std::sin(a), height);
  }
  for (int k = 0; k < facets; ++k) {
    const auto b0 = static_cast<std::uint32_t>(2 * k), t0 = b0 + 1;
    const auto b1 = static_cast<std::uint32_t>(2 * ((k + 1) % facets)), t1 = b1 + 1;
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
  }
  return m;
}

MaterialId material_id(const Simulation& sim, const std::string& name) {
  const auto& mats = sim.scene().materials;
  for (std::size_t k = 0; k < mats.size(); ++k)
    if (mats[k].name == name) return static_cast<MaterialId>(k);
  throw Error("labtest.material: no material '" + name + "'");
}

double floor_level(const Simulation& sim, const std::string& name) {
  for (const Wall& w : sim.walls())
    if (w.name == name) return w.point.z();
  throw Error("labtest.floor: no wall '" + name + "'");
}

// Mean translational kinetic energy per moving grain, J. The spin is left out: a grain on the
// floor spinning about the vertical meets no torque in the contact laws (no twisting
// resistance), keeps its spin forever and does not change the heap.
double kinetic_per_grain(const Simulation& sim) {
  long moving = 0;
  const ParticleState& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) moving += ps.moving(i) ? 1 : 0;
  return sim.energies().kinetic_translational / static_cast<double>(std::max(moving, 1L));
}

void check_grains_inside(const Simulation& sim, const ReposeConfig& r) {
  const ParticleState& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const double off = std::hypot(ps.position[i].x() - r.centre_x, ps.position[i].y() - r.centre_y);
    if (off + ps.radius[i] > r.radius * (1 + 1e-9))
      throw Error("labtest.radius: grain " + std::to_string(i) + " at " + fmt(off) + " m from the tube's axis (radius " +
                  fmt(ps.radius[i]) + " m) lies outside the tube of radius " + fmt(r.radius) +
                  " m: generate the grains inside it (a cylinder region of radius at most radius - largest grain radius)");
  }
}

}  // namespace

ReposeRun run_repose(Simulation& sim, const LabtestConfig& cfg, const std::function<void(const ReposeRun&)>& on_filled) {
  const ReposeConfig& r = cfg.repose;
  ReposeRun run;
  run.seed = sim.scene().simulation.seed;
  run.floor = floor_level(sim, r.floor);
  {
    const GrainStats g = grain_stats(sim.particles(), false, 0);
    const double across = 2 * r.radius / g.mean_diameter;
    if (across < r.min_particles_across)
      throw Error("labtest.radius: the tube is " + fmt(across) + " mean diameters across (2 radius / d = 2 x " +
                  fmt(r.radius) + " / " + fmt(g.mean_diameter) + " m), fewer than labtest.min_particles_across = " +
                  fmt(r.min_particles_across) + ": the wall would set the heap (allowed: radius at least " +
                  fmt(0.5 * r.min_particles_across * g.mean_diameter) + " m)");
  }
  check_grains_inside(sim, r);

  const double d0 = grain_stats(sim.particles(), false, 0).mean_diameter;
  const double rs = kSpheroFraction * d0;
  ToolBody body("repose_tube", tube_mesh(r.radius, r.height, r.facets, rs), rs, material_id(sim, r.material));
  // The lift's end is known only once the fill is measured; the driver reads it from here.
  auto stop = std::make_shared<double>(0.0);
  const double x0 = r.centre_x, y0 = r.centre_y, z0 = run.floor, v = r.lift_speed;
  sim.add_tool(std::move(body), [=](double t) {
    ToolState s;
    s.T_world_body = Eigen::Isometry3d::Identity();
    const double tl = std::clamp(t, 0.0, *stop);
    s.T_world_body.translation() = Vec3(x0, y0, z0 + v * tl);
    s.v_world = Vec3(0, 0, t >= 0 && t < *stop ? v : 0.0);
    return s;
  });
  sim.particles_edited();

  // The fill: the scene's deposition with the tube held in place (deposit() restarts the clock).
  run.fill_time = sim.deposit(sim.scene().deposition, "filling");
  const ParticleState& ps = sim.particles();
  run.grains = grain_stats(ps, false, 0);
  const double d = run.grains.mean_diameter;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) run.fill_height = std::max(run.fill_height, ps.position[i].z() + ps.radius[i] - run.floor);
  if (run.fill_height > r.height)
    throw Error("labtest.height: the fill stands " + fmt(run.fill_height) + " m above the floor, above the tube's rim at " +
                fmt(r.height) + " m: grains spilled over (give a taller tube or fewer grains)");
  if (!(run.fill_height > 0)) throw Error("labtest.radius: no grain lies in the tube after the fill");
  const double gravity = sim.gravity().norm();
  run.fill_porosity = 1 - run.grains.solid_volume / (M_PI * r.radius * r.radius * run.fill_height);
  run.inertial_number = v / std::sqrt(std::max(1 - run.fill_porosity, 1e-3) * gravity * run.fill_height);
  run.froude = v / std::sqrt(gravity * r.radius);
  run.lift_distance = run.fill_height + r.lift_clearance * d;
  if (on_filled) on_filled(run);

  *stop = run.lift_distance / v;
  const long steps0 = sim.step_count();
  while (sim.time() < *stop) sim.step();
  run.lift_time = sim.time();

  double mass = 0;
  long n = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.moving(i)) mass += ps.mass[i], ++n;
  const double threshold = r.kinetic_ratio * (mass / std::max(n, 1L)) * gravity * d;
  const double t_lifted = sim.time();
  // The lift's last step may catch the flow at a pause: the heap is judged one interval on at the earliest.
  double ke = 0;
  for (;;) {
    sim.run_until(sim.time() + r.check_interval);
    ke = kinetic_per_grain(sim);
    if (ke < threshold) break;
    if (sim.time() - t_lifted >= r.settle_max_time)
      throw Error("labtest.settle_max_time: the heap had not settled " + fmt(r.settle_max_time) +
                  " s after the lift (mean translational kinetic energy per grain " + fmt(ke) + " J, settled below " +
                  fmt(threshold) + " J = kinetic_ratio m g d): allow more time or raise labtest.kinetic_ratio");
  }
  run.settle_time = sim.time() - t_lifted;
  run.kinetic_ratio = ke / ((mass / std::max(n, 1L)) * gravity * d);
  run.steps = sim.step_count() - steps0;
  run.removed = sim.removed_particles();

  ProfileSettings& s = run.settings;
  s.centre_x = r.centre_x;
  s.centre_y = r.centre_y;
  s.floor = run.floor;
  s.sectors = r.sectors;
  s.bin_width = r.bin_width > 0 ? r.bin_width : d;
  s.toe_height = r.toe_height * d;
  s.fit_from = r.fit_from;
  s.fit_to = r.fit_to;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.active(i)) centres.push_back(ps.position[i]), radii.push_back(ps.radius[i]);
  run.profile = heap_profile(centres, radii, s);
  if (2 * run.profile.fitted < r.sectors)
    throw Error("labtest.bin_width: the heap's flank holds fewer than 3 bins between fit_from and fit_to in " +
                std::to_string(r.sectors - run.profile.fitted) + " of " + std::to_string(r.sectors) +
                " sectors (heap " + fmt(run.profile.height) + " m high, mean foot radius " +
                fmt(run.profile.mean_foot_radius) + " m, bins " + fmt(s.bin_width) +
                " m): no angle can be fitted (use narrower bins, fewer sectors, or more grains)");
  return run;
}

}  // namespace soil_dem::labtest
