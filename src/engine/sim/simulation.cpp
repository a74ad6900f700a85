// The facade: builds a scene into a model and an initial state (particles generated or read from
// a bed, walls, tools, bonds, the time step), then steps them in the current phase.
#include "soil_dem/sim/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <variant>

#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/tool/tool_setup.h"
#include "clump_kernels.h"
#include "compiled_law.h"
#include "step_workspace.h"

namespace soil_dem {

namespace {

Vec3 to_vec(const scene::Vec3Config& v) { return Vec3(v.x, v.y, v.z); }

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string fmt(const Vec3& v) { return "(" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + ")"; }


// Takes the particles of a saved bed, with the file's material ids mapped onto the scene's.
void adopt_bed(io::BedData& bed, const scene::SceneConfig& scene, ParticleState& state, ClumpState& clumps) {
  std::vector<bool> used(bed.material_names.size(), false);
  for (MaterialId m : bed.particles.material) used[m] = true;
  std::vector<MaterialId> map;
  for (std::size_t k = 0; k < bed.material_names.size(); ++k) {
    const std::string& name = bed.material_names[k];
    MaterialId m = 0;
    while (m < scene.materials.size() && scene.materials[m].name != name) ++m;
    if (!used[k]) m = 0;  // no particle refers to it
    else if (m == scene.materials.size())
      throw Error(scene.source + ": particles.from_file: material '" + name + "' of bed '" + scene.bed_file +
                  "' is not defined in materials");
    map.push_back(m);
  }
  if (bed.plane_strain != scene.simulation.plane_strain)
    throw Error(scene.source + ": particles.from_file: bed '" + scene.bed_file + "' was saved with plane_strain " +
                (bed.plane_strain ? "true" : "false") + ", the scene has simulation.plane_strain " +
                (scene.simulation.plane_strain ? "true" : "false"));
  for (auto& m : bed.particles.material) m = map[m];
  state = bed.particles;
  clumps = bed.clumps;
}

// A bed's bonds keep the stiffness and strength they were made with, so they are adopted only
// when the scene's pair table would have made them alike: a difference is most likely a scene
// edited by mistake, and silently running the old calibration (or a mix) would be worse.
void check_bed_bonds(const BondSet& bonds, const ParticleState& state, const PairTable& pairs,
                     const scene::SceneConfig& scene) {
  for (std::size_t k = 0; k < bonds.bonds.size(); ++k) {
    const Bond& b = bonds.bonds[k];
    const std::string& a = scene.materials[state.material[b.i]].name;
    const std::string& c = scene.materials[state.material[b.j]].name;
    const PairParams& p = pairs(state.material[b.i], state.material[b.j]);
    const std::string where = scene.source + ": particles.from_file: bed '" + scene.bed_file + "' bond " +
                              std::to_string(k) + " (particles " + std::to_string(state.id[b.i]) + " and " +
                              std::to_string(state.id[b.j]) + ", materials '" + a + "' and '" + c + "')";
    const std::string keep = "; a bed's bonds keep the parameters they were made with: load it with the "
                             "scene's bond as saved, or bond afresh from a bed saved without bonds";
    if (!p.uses<contact::ParallelBond>())
      throw Error(where + ": interactions [" + a + ", " + c + "] has no bond" + keep);
    const double r_min = std::min(state.radius[b.i], state.radius[b.j]);
    const contact::ParallelBond::Params& bond = p.get<contact::ParallelBond>();
    const struct {
      const char* key;
      double bed, scene;
      const char* unit;
    } keys[] = {{"normal_stiffness", b.kn, bond.kn, " Pa/m"},
                {"shear_stiffness", b.ks, bond.ks, " Pa/m"},
                {"tensile_strength", b.tensile_strength, bond.tensile_strength, " Pa"},
                {"shear_strength", b.shear_strength, bond.shear_strength, " Pa"},
                {"radius_multiplier", b.radius / r_min, bond.radius_multiplier, ""}};
    for (const auto& key : keys)
      if (std::abs(key.bed - key.scene) > 1e-12 * std::abs(key.scene))
        throw Error(where + " has " + key.key + " " + fmt(key.bed) + key.unit + ", the scene's interactions [" +
                    a + ", " + c + "].bond." + key.key + " is " + fmt(key.scene) + key.unit + keep);
  }
}

// Bonds from the gaps of the state (or a bed's), and the time step they leave: bonds are stiffer
// than the contacts in most cemented samples and can set it. Returns whether the report changed.
bool bond_state(const SceneModel& model, SimulationState& state, StepWorkspace& ws, TimeStepReport& report,
                const BondSet* adopted) {
  const ParticleState& ps = state.particles;
  const bool with_clumps = state.clumps.size() > 0;
  const std::vector<std::int32_t>* body = with_clumps ? &detail::bodies_of(state, ws) : nullptr;
  state.bonds = adopted ? *adopted : create_bonds(ps, model.pairs, model.threads, body);
  if (adopted && body) {
    // A bed saved before members of one clump were kept apart may hold such bonds: inert (the
    // body is rigid) but counted and stiff in the time step. They are dropped, as never made.
    const auto& of = *body;
    const auto inside = [&](const Bond& b) { return of[b.i] >= 0 && of[b.i] == of[b.j]; };
    auto& bonds = state.bonds;
    const auto end = std::remove_if(bonds.bonds.begin(), bonds.bonds.end(), inside);
    bonds.created -= static_cast<long>(bonds.bonds.end() - end);
    bonds.bonds.erase(end, bonds.bonds.end());
  }
  if (state.bonds.empty()) return false;
  const double bond_dt = bond_critical_step(ps, state.bonds, model.pairs, report.velocity_scale, &state.clumps);
  bool changed = false;
  if (bond_dt < report.stability) {
    report.stability = bond_dt;
    report.stability_source = "parallel bonds (" + std::to_string(state.bonds.bonds.size()) + ")";
    changed = true;
  }
  if (bond_dt < report.critical) {
    report.critical = bond_dt;
    report.critical_source = report.stability_source;
    const scene::TimeStepConfig& ts = model.scene.simulation.time_step;
    if (!ts.dt) report.dt = ts.fraction_of_critical.value_or(0.2) * bond_dt;
    report.unstable = report.dt > bond_dt;
    if (report.unstable && !ts.allow_unstable)
      throw Error(model.scene.source + ": simulation.time_step: dt " + fmt(report.dt) +
                  " s exceeds the critical step " + fmt(bond_dt) +
                  " s of the parallel bonds; lower dt or use fraction_of_critical, or set "
                  "simulation.time_step.allow_unstable: true for a study");
    changed = true;
  }
  return changed;
}

}  // namespace

Simulation::Simulation(const scene::SceneConfig& scene, RunOptions options)
    : model_(std::make_shared<SceneModel>()), phase_(*model_) {
  // The model is filled here and frozen when the constructor ends; nothing else writes it.
  SceneModel& m = const_cast<SceneModel&>(*model_);
  SimulationState& s = state_;
  ParticleState& ps = s.particles;
  m.scene = scene;
  m.options = options;
  m.threads = options.threads > 0 ? options.threads
              : scene.simulation.threads > 0 ? scene.simulation.threads
                                             : omp_get_max_threads();
  m.pairs = build_pair_table(m.scene);
  std::optional<io::BedData> bed;
  if (!m.scene.bed_file.empty()) {
    bed = io::read_bed(m.scene.bed_file);
    adopt_bed(*bed, m.scene, ps, s.clumps);
  } else {
    generate_particles(m.scene, ps, &s.clumps);
  }
  if (m.scene.simulation.plane_strain) {
    // The particle pass keeps these exactly zero from here on (step_kernels.h, kPlane).
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ps.position[i].y() = 0.0;
      ps.velocity[i].y() = 0.0;
      ps.angular_velocity[i].x() = 0.0;
      ps.angular_velocity[i].z() = 0.0;
    }
    ClumpState& c = s.clumps;
    for (std::size_t b = 0; b < c.size(); ++b) {  // bodies: in plane, turning about y
      c.position[b].y() = 0.0;
      c.velocity[b].y() = 0.0;
      c.angular_momentum[b].x() = 0.0;
      c.angular_momentum[b].z() = 0.0;
    }
  }
  s.walls = build_walls(m.scene);
  s.wall_controllers.resize(s.walls.size());
  s.radius_controllers.resize(s.walls.size());
  double tool_time = m.scene.simulation.duration;  // s, over which the tools' speed is sampled
  for (const auto& tc : m.scene.tools) {
    MaterialId material = 0;
    while (material < m.scene.materials.size() && m.scene.materials[material].name != tc.material) ++material;
    if (material == m.scene.materials.size())
      throw Error(m.scene.source + ": tool '" + tc.name + "': unknown material '" + tc.material + "'");
    tool::BuiltTool built = tool::build_tool(tc, material);
    tool_time = std::max(tool_time, built.duration);
    built.body.set_state(built.driver(0.0));
    s.tools.push_back(std::move(built.body));
    s.tool_drivers.push_back(std::move(built.driver));
    s.tool_cavities.push_back(std::move(built.cavity));
  }
  m.gravity = to_vec(m.scene.simulation.gravity);
  m.domain_min = to_vec(m.scene.domain.min);
  m.domain_max = to_vec(m.scene.domain.max);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;  // a bed's particles that left the domain stay where they left it
    const Vec3& x = ps.position[i];
    if (!std::isfinite(x.sum() + ps.velocity[i].sum() + ps.angular_velocity[i].sum()))
      throw Error(m.scene.source + ": particle " + std::to_string(ps.id[i]) +
                  " has a non-finite position or velocity");
    if ((x.array() < m.domain_min.array()).any() || (x.array() > m.domain_max.array()).any())
      throw Error(m.scene.source + ": particle " + std::to_string(ps.id[i]) + " at " + fmt(x) +
                  " m is outside the domain " + fmt(m.domain_min) + " - " + fmt(m.domain_max));
  }
  if (ps.size() == 0) throw Error(m.scene.source + ": scene has no particles");
  // Gravitational energy is measured from the domain corner lowest along gravity, so it is >= 0
  // for every particle inside the domain.
  for (int a = 0; a < 3; ++a)
    m.energy_reference[a] = m.gravity[a] > 0 ? m.domain_max[a] : m.domain_min[a];

  // The fastest point of the scene's tools over the run: each driver sampled at 2001 instants,
  // each sample bounded as the neighbour list bounds a tool's motion (origin speed plus spin
  // times the reach). Tools added later (add_tool: a live driver) count through
  // RunOptions::tool_speed_bound.
  double tool_speed = 0;
  for (std::size_t k = 0; k < s.tools.size(); ++k) {
    const double reach = s.tools[k].bounding_centre().norm() + s.tools[k].bounding_radius();
    constexpr int kSamples = 2000;
    for (int q = 0; q <= kSamples; ++q) {
      const ToolState st = s.tool_drivers[k](tool_time * q / kSamples);
      tool_speed = std::max(tool_speed, st.v_world.norm() + st.w_world.norm() * reach);
    }
  }
  tool_speed = std::max(tool_speed, m.options.tool_speed_bound);
  m.time_step = compute_time_step(m.scene, ps, m.pairs, s.walls, &s.clumps, tool_speed);
  // A bed continues with the step it was integrated with while that step is below this scene's
  // critical step, and the scene asks for no other: it names no step, or a fraction_of_critical
  // (a preset's too) within 5 % of the bed's. The fraction's estimate depends on the current
  // velocities, so the same request estimated on the reloaded bed gives a slightly different
  // step, and the run would not continue bit for bit; presets' fractions differ by 40 % or more.
  // A checkpoint resume always continues with the bed's step.
  const auto keep_bed_step = [&] {
    if (!bed || !(bed->dt > 0) || bed->dt > m.time_step.critical) return;
    const scene::TimeStepConfig& ts = m.scene.simulation.time_step;
    const bool same_request = !ts.chosen || (!ts.dt && std::abs(bed->dt - m.time_step.dt) <= 0.05 * m.time_step.dt);
    if (m.options.continue_bed_time_step || same_request) m.time_step.dt = bed->dt;
  };
  keep_bed_step();

  auto law = std::make_shared<detail::CompiledLaw>();
  law->law = detail::select_law(m.pairs);
  m.law = law;
  NeighborList& nl = s.neighbors;
  nl.history_stride = m.history_stride();
  for (const PairParams& p : m.pairs.all())
    if (p.uses<contact::LinearCapillary>()) nl.range = std::max(nl.range, p.get<contact::LinearCapillary>().rupture);
  nl.threads = m.threads;
  nl.parallel_grain = options.parallel_grain;
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : ps.radius) r_min = std::min(r_min, r);
  nl.skin = m.scene.simulation.skin > 0 ? m.scene.simulation.skin : m.scene.simulation.skin_fraction * r_min;

  workspace_ = make_step_workspace(m, s);
  phase_ = Phase(m);
  detail::rebuild_neighbors(m, phase_, s, *workspace_);
  bool restored = false;
  if (bed) {
    std::vector<std::string> wall_names;
    for (const auto& w : s.walls) wall_names.push_back(w.name);
    // The contact history is meaningful only for the same law (history layout) and walls.
    if (bed->neighbors.history_stride == nl.history_stride && bed->wall_names == wall_names) {
      nl.start = bed->neighbors.start;
      nl.j = bed->neighbors.j;
      nl.history = bed->neighbors.history;
      nl.wall_start = bed->neighbors.wall_start;
      nl.wall = bed->neighbors.wall;
      nl.wall_history = bed->neighbors.wall_history;
      nl.position_at_build = bed->neighbors.position_at_build;
      restored = true;
    }
  }
  if (bed && bed->has_bonds) {
    // The saved bonds, broken ones gone and counters kept; none are made from gaps.
    check_bed_bonds(bed->bonds, ps, m.pairs, m.scene);
    bond_state(m, s, *workspace_, m.time_step, &bed->bonds);
  } else if (!m.scene.deposition.enabled) {
    bond_state(m, s, *workspace_, m.time_step, nullptr);
  }
  // The bonds may have lowered the critical step; the bed's step still wins below it.
  keep_bed_step();
  detail::compute_forces(m, phase_, s, *workspace_, 0.0);  // forces of the initial state, no history advanced
  if (restored) {
    // The evaluation above projects the springs into the current tangent planes; the saved run
    // had done that already, so put back its exact bits, and the forces of its last step.
    nl.history = bed->neighbors.history;
    nl.wall_history = bed->neighbors.wall_history;
    ps.force = bed->particles.force;
    ps.torque = bed->particles.torque;
    if (s.clumps.size() > 0) {
      s.clumps.force = bed->clumps.force;
      s.clumps.torque = bed->clumps.torque;
    }
  }
  reset_ledger(m, phase_, s);
}

Simulation::~Simulation() = default;

void Simulation::step() { advance(*model_, phase_, state_, *workspace_); }

void Simulation::run_until(double t) {
  while (state_.time < t - 0.5 * model_->dt()) step();
}

void Simulation::set_phase(PhaseOverrides overrides) { phase_ = Phase(*model_, std::move(overrides)); }

void Simulation::make_bonds(const BondSet* adopted) {
  TimeStepReport report = model_->time_step;
  if (!bond_state(*model_, state_, *workspace_, report, adopted)) return;
  auto next = std::make_shared<SceneModel>(*model_);
  next->time_step = report;
  model_ = std::move(next);
  set_phase(phase_.overrides());
}

void Simulation::save_bed(const std::string& path) const {
  std::vector<std::string> materials, walls;
  for (const auto& m : model_->scene.materials) materials.push_back(m.name);
  for (const auto& w : state_.walls) walls.push_back(w.name);
  io::write_bed({model_->scene.name, dt(), time(), model_->plane_strain(), materials, state_.particles,
                 state_.neighbors, walls, state_.clumps, state_.bonds},
                path);
}

void Simulation::particles_edited() {
  if (state_.clumps.size() > 0) detail::place_members(state_.clumps, state_.particles, true);
  evaluate_forces(*model_, phase_, state_, *workspace_);
  restart_guard(*model_, phase_, state_);
}

tool::FillResult Simulation::tool_fill(std::size_t k) const {
  const SimulationState& s = state_;
  if (k >= s.tools.size()) throw Error("tool_fill: no tool " + std::to_string(k));
  if (!s.tool_cavities[k]) return {};
  if (s.clumps.size() == 0) return tool::fill_inside(*s.tool_cavities[k], s.tools[k].state().T_world_body, s.particles);
  if (clump_volume_.size() != s.clumps.size()) {  // bodies keep their mass: computed once
    clump_volume_.resize(s.clumps.size());
    for (std::size_t b = 0; b < s.clumps.size(); ++b)
      clump_volume_[b] = s.clumps.mass[b] /
                         scene().materials[s.particles.material[s.clumps.member[s.clumps.member_start[b]]]].density;
  }
  return tool::fill_inside(*s.tool_cavities[k], s.tools[k].state().T_world_body, s.particles,
                           tool::ClumpGrains{&s.clumps, &clump_volume_});
}

std::size_t Simulation::add_tool(ToolBody tool, ToolDriver driver, std::optional<tool::CavityTest> cavity) {
  if (tool.material() >= model_->pairs.materials())
    throw Error("tool '" + tool.name() + "': material id " + std::to_string(tool.material()) +
                " is not defined");
  tool.set_state(driver(state_.time));
  state_.tools.push_back(std::move(tool));
  state_.tool_drivers.push_back(std::move(driver));
  state_.tool_cavities.push_back(std::move(cavity));
  // Re-evaluate the forces of the current state with the tool in it (no time passes), so the
  // first step starts from consistent forces and the energy counters include the tool contacts.
  evaluate_forces(*model_, phase_, state_, *workspace_);
  if (state_.steps == 0) reset_ledger(*model_, phase_, state_);
  else restart_guard(*model_, phase_, state_);
  return state_.tools.size() - 1;
}

void Simulation::set_wall_controller(std::size_t wall, WallController controller) {
  state_.wall_controllers.at(wall) = std::move(controller);
}

void Simulation::set_wall_radius_controller(std::size_t wall, RadiusController controller) {
  Wall& w = state_.walls.at(wall);
  if (w.kind != WallKind::cylinder)
    throw Error("wall '" + w.name + "': only a cylinder has a radius to control");
  // Without a controller the radius stays where it is.
  if (!controller) w.radial_velocity = 0;
  state_.radius_controllers.at(wall) = std::move(controller);
}

void Simulation::set_wall_angular_velocity(std::size_t wall, const Vec3& omega) {
  Wall& w = state_.walls.at(wall);
  if (omega.cross(w.normal).norm() > 1e-9 * omega.norm())
    throw Error("wall '" + w.name + "': its angular velocity must be parallel to its " +
                (w.kind == WallKind::plane ? "normal" : "axis") + " (the surface would move)");
  w.angular_velocity = omega;
}

EnergyReport Simulation::energies() const { return soil_dem::energies(*model_, phase_, state_); }
ContactStats Simulation::contact_stats() const { return soil_dem::contact_stats(state_); }
std::vector<ContactRecord> Simulation::contacts() const { return contact_records(*model_, phase_, state_); }
std::size_t Simulation::memory_bytes() const { return soil_dem::memory_bytes(state_, *workspace_); }

}  // namespace soil_dem

namespace soil_dem {

RunRecord Simulation::run_record() const {
  const SimulationState& s = state_;
  RunRecord r;
  r.time = s.time;
  r.steps = s.steps;
  r.removed = s.removed;
  r.removed_clumps = s.removed_clumps;
  r.neighbor_builds = s.neighbors.builds;
  r.force_rebuild = s.force_rebuild;
  r.ledger = s.ledger;
  for (const Wall& w : s.walls)
    r.walls.push_back({w.name, w.point, w.normal, w.velocity, w.force, w.displacement, w.work, w.angular_velocity,
                       w.rotation, w.torque, w.radius, w.radial_velocity, w.radial_displacement, w.radial_load});
  for (const ToolBody& t : s.tools) {
    ToolRecord tr;
    tr.name = t.name();
    tr.state = t.state();
    tr.force = t.force_world;
    tr.torque = t.torque_world;
    tr.work = t.work;
    tr.contacts = t.contacts;
    tr.contact_history = t.contact_history;
    tr.surface_load = t.surface_load;
    tr.displacement_bound = t.displacement_bound;
    tr.candidates = t.candidates;
    tr.candidate_triangle_start = t.candidate_triangle_start;
    tr.candidate_triangles = t.candidate_triangles;
    r.tools.push_back(std::move(tr));
  }
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.flags[i] & kAsleep) r.sleep.asleep.push_back(static_cast<ParticleIndex>(i));
  r.sleep.rest = s.sleep.rest;
  r.sleep.balance_ref = s.sleep.balance_ref;
  r.sleep.sleeps = s.sleep.sleeps;
  r.sleep.wakes = s.sleep.wakes;
  r.sleep.steps = s.sleep.steps;
  r.sleep.asleep_steps = s.sleep.asleep_steps;
  return r;
}

void Simulation::resume(const RunRecord& r) {
  SimulationState& s = state_;
  const std::string where = model_->scene.source + ": resume: ";
  if (r.walls.size() != s.walls.size())
    throw Error(where + "the checkpoint has " + std::to_string(r.walls.size()) + " walls, the scene " +
                std::to_string(s.walls.size()));
  if (r.tools.size() != s.tools.size())
    throw Error(where + "the checkpoint has " + std::to_string(r.tools.size()) + " tools, the scene " +
                std::to_string(s.tools.size()));
  const std::size_t n = s.particles.size();
  const std::size_t stride = static_cast<std::size_t>(s.neighbors.history_stride);
  for (std::size_t k = 0; k < r.walls.size(); ++k)
    if (r.walls[k].name != s.walls[k].name)
      throw Error(where + "wall " + std::to_string(k) + " is '" + r.walls[k].name + "' in the checkpoint, '" +
                  s.walls[k].name + "' in the scene");
  for (std::size_t k = 0; k < r.tools.size(); ++k) {
    const ToolRecord& t = r.tools[k];
    const ToolBody& body = s.tools[k];
    if (t.name != body.name())
      throw Error(where + "tool " + std::to_string(k) + " is '" + t.name + "' in the checkpoint, '" + body.name() +
                  "' in the scene");
    const std::size_t triangles = body.mesh().triangles.size();
    bool fits = t.contact_history.size() == t.contacts.size() * stride &&
                t.surface_load.normal_impulse.size() == body.surface_load.normal_impulse.size();
    for (const ToolContact& c : t.contacts) fits = fits && c.particle < n && c.triangle < triangles;
    for (const ParticleIndex p : t.candidates) fits = fits && p < n;
    for (const std::uint32_t tri : t.candidate_triangles) fits = fits && tri < triangles;
    if (!fits)
      throw Error(where + "tool '" + t.name + "': the checkpoint's contacts or candidates do not fit this scene's " +
                  std::to_string(n) + " particles and " + std::to_string(triangles) + " triangles");
  }
  s.time = r.time;
  s.steps = r.steps;
  s.removed = r.removed;
  s.removed_clumps = r.removed_clumps;
  s.neighbors.builds = r.neighbor_builds;
  s.force_rebuild = r.force_rebuild;
  s.ledger = r.ledger;
  for (std::size_t k = 0; k < r.walls.size(); ++k) {
    Wall& w = s.walls[k];
    const WallRecord& wr = r.walls[k];
    w.point = wr.point;
    w.normal = wr.normal;
    w.velocity = wr.velocity;
    w.force = wr.force;
    w.displacement = wr.displacement;
    w.work = wr.work;
    w.angular_velocity = wr.angular_velocity;
    w.rotation = wr.rotation;
    w.torque = wr.torque;
    w.radius = wr.radius;
    w.radial_velocity = wr.radial_velocity;
    w.radial_displacement = wr.radial_displacement;
    w.radial_load = wr.radial_load;
  }
  for (std::size_t k = 0; k < r.tools.size(); ++k) {
    ToolBody& t = s.tools[k];
    const ToolRecord& tr = r.tools[k];
    t.set_state(tr.state);
    t.force_world = tr.force;
    t.torque_world = tr.torque;
    t.work = tr.work;
    t.contacts = tr.contacts;
    t.contact_history = tr.contact_history;
    t.surface_load = tr.surface_load;
    t.displacement_bound = tr.displacement_bound;
    t.candidates = tr.candidates;
    t.candidate_triangle_start = tr.candidate_triangle_start;
    t.candidate_triangles = tr.candidate_triangles;
  }
  if ((!r.sleep.rest.empty() && r.sleep.rest.size() != n) ||
      std::any_of(r.sleep.asleep.begin(), r.sleep.asleep.end(), [&](ParticleIndex i) { return i >= n; }))
    throw Error(where + "the checkpoint's sleeping grains do not fit this scene's " + std::to_string(n) + " particles");
  for (auto& fl : s.particles.flags) fl = static_cast<std::uint8_t>(fl & ~kAsleep);
  for (const ParticleIndex i : r.sleep.asleep) s.particles.flags[i] |= kAsleep;
  s.sleep.rest = r.sleep.rest;
  s.sleep.balance_ref = r.sleep.balance_ref;
  if (s.sleep.balance_ref.size() != s.sleep.rest.size())
    s.sleep.balance_ref.assign(s.sleep.rest.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  s.sleep.wake.assign(r.sleep.rest.size(), 0);
  s.sleep.asleep = static_cast<long>(r.sleep.asleep.size());
  s.sleep.sleeps = r.sleep.sleeps;
  s.sleep.wakes = r.sleep.wakes;
  s.sleep.steps = r.sleep.steps;
  s.sleep.asleep_steps = r.sleep.asleep_steps;
}

}  // namespace soil_dem
