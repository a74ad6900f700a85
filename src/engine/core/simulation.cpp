#include "soil_dem/core/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <variant>

#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/tool/tool_setup.h"
#include "soil_dem/core/parallel.h"
#include "clump_kernels.h"
#include "step_kernels.h"

namespace soil_dem {

namespace {

using namespace contact;

// The compositions scenes use. Rolling resistance needs the tangential spring (its stiffness),
// so there are three tangential/rolling variants per normal law: nine dry kernels, and six cohesive
// ones (with and without the capillary bridge), fifteen in all.
using LawVariant = std::variant<
    ContactLaw<LinearNormal, NoTangential, NoRolling>,
    ContactLaw<LinearNormal, CoulombTangential, NoRolling>,
    ContactLaw<LinearNormal, CoulombTangential, SpringRolling>,
    ContactLaw<HertzNormal, NoTangential, NoRolling>,
    ContactLaw<HertzNormal, CoulombTangential, NoRolling>,
    ContactLaw<HertzNormal, CoulombTangential, SpringRolling>,
    ContactLaw<MixedNormal, NoTangential, NoRolling>,
    ContactLaw<MixedNormal, CoulombTangential, NoRolling>,
    ContactLaw<MixedNormal, CoulombTangential, SpringRolling>,
    // Cohesive scenes only (Luding and/or capillary pairs); dry scenes never reach these.
    ContactLaw<CohesiveNormal, NoTangential, NoRolling>,
    ContactLaw<CohesiveNormal, CoulombTangential, NoRolling>,
    ContactLaw<CohesiveNormal, CoulombTangential, SpringRolling>,
    ContactLaw<CohesiveNormal, NoTangential, NoRolling, LinearCapillary>,
    ContactLaw<CohesiveNormal, CoulombTangential, NoRolling, LinearCapillary>,
    ContactLaw<CohesiveNormal, CoulombTangential, SpringRolling, LinearCapillary>>;

template <class N, class C = NoCohesion>
LawVariant pick_tangential(bool friction, bool rolling) {
  if (rolling) return ContactLaw<N, CoulombTangential, SpringRolling, C>{};
  if (friction) return ContactLaw<N, CoulombTangential, NoRolling, C>{};
  return ContactLaw<N, NoTangential, NoRolling, C>{};
}

LawVariant select_law(const scene::SceneConfig& scene) {
  bool hertz = false, linear = false, friction = false, rolling = false;
  bool luding = false, capillary = false;
  for (const auto& ic : scene.interactions) {
    (ic.normal == scene::NormalLaw::hertz ? hertz : linear) = true;
    friction |= ic.friction > 0;
    rolling |= ic.rolling_friction > 0;
    luding |= ic.cohesion.model == scene::CohesionModel::luding;
    capillary |= ic.cohesion.model == scene::CohesionModel::capillary;
  }
  if (capillary) return pick_tangential<CohesiveNormal, LinearCapillary>(friction, rolling);
  if (luding) return pick_tangential<CohesiveNormal>(friction, rolling);
  if (hertz && linear) return pick_tangential<MixedNormal>(friction, rolling);
  if (linear) return pick_tangential<LinearNormal>(friction, rolling);
  return pick_tangential<HertzNormal>(friction, rolling);
}

int history_size(const LawVariant& law) {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kHistory; }, law);
}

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

// The body of each particle (-1 for free spheres).
void index_bodies(const ClumpState& c, std::size_t particles, std::vector<std::int32_t>& body) {
  body.assign(particles, -1);
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
      body[c.member[k]] = static_cast<std::int32_t>(b);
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
    if (p.bond_gap < 0)
      throw Error(where + ": interactions [" + a + ", " + c + "] has no bond" + keep);
    const double r_min = std::min(state.radius[b.i], state.radius[b.j]);
    const struct {
      const char* key;
      double bed, scene;
      const char* unit;
    } keys[] = {{"normal_stiffness", b.kn, p.bond_kn, " Pa/m"},
                {"shear_stiffness", b.ks, p.bond_ks, " Pa/m"},
                {"tensile_strength", b.tensile_strength, p.bond_tensile_strength, " Pa"},
                {"shear_strength", b.shear_strength, p.bond_shear_strength, " Pa"},
                {"radius_multiplier", b.radius / r_min, p.bond_radius_multiplier, ""}};
    for (const auto& key : keys)
      if (std::abs(key.bed - key.scene) > 1e-12 * std::abs(key.scene))
        throw Error(where + " has " + key.key + " " + fmt(key.bed) + key.unit + ", the scene's interactions [" +
                    a + ", " + c + "].bond." + key.key + " is " + fmt(key.scene) + key.unit + keep);
  }
}

}  // namespace

struct Simulation::Impl {
  LawVariant law;
  std::vector<std::vector<Vec3>> force_buffers;
  std::vector<std::vector<Vec3>> torque_buffers;
  std::vector<detail::ThreadAccumulator> accumulators;
  std::vector<std::vector<Vec3>> wall_forces;
  std::vector<std::vector<double>> wall_works;
  Vec3 domain_min, domain_max;
  std::vector<std::int32_t> clump_of;  // body of each particle, -1 for free spheres
  std::vector<Eigen::Matrix3d> body_inv_inertia;  // world frame, per body, this evaluation
  std::vector<double> clump_volume;    // m^3 per body (mass over the members' density), for fills
  double friction = 0;  // J booked by the contacts since the counters were reset (ThreadAccumulator)
};

Simulation::Simulation(const scene::SceneConfig& scene, RunOptions options)
    : scene_(scene), options_(options), impl_(std::make_unique<Impl>()) {
  threads_ = options.threads > 0 ? options.threads
             : scene.simulation.threads > 0 ? scene.simulation.threads
                                            : omp_get_max_threads();
  pairs_ = build_pair_table(scene_);
  std::optional<io::BedData> bed;
  if (!scene_.bed_file.empty()) {
    bed = io::read_bed(scene_.bed_file);
    adopt_bed(*bed, scene_, state_, clumps_);
  } else {
    generate_particles(scene_, state_, &clumps_);
  }
  if (scene_.simulation.plane_strain) {
    // The particle pass keeps these exactly zero from here on (step_kernels.h, kPlane).
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_.position[i].y() = 0.0;
      state_.velocity[i].y() = 0.0;
      state_.angular_velocity[i].x() = 0.0;
      state_.angular_velocity[i].z() = 0.0;
    }
    for (std::size_t b = 0; b < clumps_.size(); ++b) {  // bodies: in plane, turning about y
      clumps_.position[b].y() = 0.0;
      clumps_.velocity[b].y() = 0.0;
      clumps_.angular_momentum[b].x() = 0.0;
      clumps_.angular_momentum[b].z() = 0.0;
    }
  }
  walls_ = build_walls(scene_);
  controllers_.resize(walls_.size());
  double tool_time = scene_.simulation.duration;  // s, over which the tools' speed is sampled
  for (const auto& tc : scene_.tools) {
    MaterialId material = 0;
    while (material < scene_.materials.size() && scene_.materials[material].name != tc.material) ++material;
    if (material == scene_.materials.size())
      throw Error(scene_.source + ": tool '" + tc.name + "': unknown material '" + tc.material + "'");
    tool::BuiltTool built = tool::build_tool(tc, material);
    tool_time = std::max(tool_time, built.duration);
    built.body.set_state(built.driver(0.0));
    tools_.push_back(std::move(built.body));
    tool_drivers_.push_back(std::move(built.driver));
    tool_cavities_.push_back(std::move(built.cavity));
  }
  gravity_ = to_vec(scene_.simulation.gravity);
  impl_->domain_min = to_vec(scene_.domain.min);
  impl_->domain_max = to_vec(scene_.domain.max);
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const Vec3& x = state_.position[i];
    if (!std::isfinite(x.sum() + state_.velocity[i].sum() + state_.angular_velocity[i].sum()))
      throw Error(scene_.source + ": particle " + std::to_string(state_.id[i]) +
                  " has a non-finite position or velocity");
    if ((x.array() < impl_->domain_min.array()).any() || (x.array() > impl_->domain_max.array()).any())
      throw Error(scene_.source + ": particle " + std::to_string(state_.id[i]) + " at " + fmt(x) +
                  " m is outside the domain " + fmt(impl_->domain_min) + " - " +
                  fmt(impl_->domain_max));
  }
  if (state_.size() == 0) throw Error(scene_.source + ": scene has no particles");
  // Gravitational energy is measured from the domain corner lowest along gravity, so it is >= 0
  // for every particle inside the domain.
  for (int a = 0; a < 3; ++a)
    energy_reference_[a] = gravity_[a] > 0 ? impl_->domain_max[a] : impl_->domain_min[a];

  // The fastest point of the scene's tools over the run: each driver sampled at 2001 instants,
  // each sample bounded as the neighbour list bounds a tool's motion (origin speed plus spin
  // times the reach). Tools added later (add_tool: a live driver) count through
  // RunOptions::tool_speed_bound.
  double tool_speed = 0;
  for (std::size_t k = 0; k < tools_.size(); ++k) {
    const double reach = tools_[k].bounding_centre().norm() + tools_[k].bounding_radius();
    constexpr int kSamples = 2000;
    for (int q = 0; q <= kSamples; ++q) {
      const ToolState st = tool_drivers_[k](tool_time * q / kSamples);
      tool_speed = std::max(tool_speed, st.v_world.norm() + st.w_world.norm() * reach);
    }
  }
  tool_speed = std::max(tool_speed, options_.tool_speed_bound);
  dt_report_ = compute_time_step(scene_, state_, pairs_, walls_, &clumps_, tool_speed);
  dt_ = dt_report_.dt;
  // A bed continues with the step it was integrated with while that step is below this scene's
  // critical step (the fraction_of_critical estimate depends on the current velocities, so a
  // reloaded bed would otherwise get another step and not continue identically). An explicit
  // simulation.time_step.dt wins.
  if (bed && !scene_.simulation.time_step.dt && bed->dt > 0 && bed->dt <= dt_report_.critical)
    dt_ = dt_report_.dt = bed->dt;

  impl_->law = select_law(scene_);
  neighbors_.history_stride = history_size(impl_->law);
  for (const PairParams& p : pairs_.all())
    if (p.cohesion == scene::CohesionModel::capillary)
      neighbors_.range = std::max(neighbors_.range, p.capillary_rupture);
  neighbors_.threads = threads_;
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : state_.radius) r_min = std::min(r_min, r);
  neighbors_.skin = scene_.simulation.skin > 0 ? scene_.simulation.skin : 0.2 * r_min;

  impl_->force_buffers.assign(threads_, {});
  impl_->torque_buffers.assign(threads_, {});
  for (int t = 1; t < threads_; ++t) {
    impl_->force_buffers[t].assign(state_.size(), Vec3::Zero());
    impl_->torque_buffers[t].assign(state_.size(), Vec3::Zero());
  }
  impl_->accumulators.assign(threads_, {});
  impl_->wall_forces.assign(threads_, std::vector<Vec3>(walls_.size(), Vec3::Zero()));
  impl_->wall_works.assign(threads_, std::vector<double>(walls_.size(), 0.0));

  rebuild_neighbors();
  bool restored = false;
  if (bed) {
    std::vector<std::string> wall_names;
    for (const auto& w : walls_) wall_names.push_back(w.name);
    // The contact history is meaningful only for the same law (history layout) and walls.
    if (bed->neighbors.history_stride == neighbors_.history_stride && bed->wall_names == wall_names) {
      NeighborList& nl = neighbors_;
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
    check_bed_bonds(bed->bonds, state_, pairs_, scene_);
    make_bonds(&bed->bonds);
  } else if (!scene_.deposition.enabled) {
    make_bonds();
  }
  // The bonds may have lowered the critical step; the bed's step still wins below it.
  if (bed && !scene_.simulation.time_step.dt && bed->dt > 0 && bed->dt <= dt_report_.critical)
    dt_ = dt_report_.dt = bed->dt;
  compute_forces(0.0);  // forces of the initial state, without advancing any history
  if (restored) {
    // The evaluation above projects the springs into the current tangent planes; the saved run
    // had done that already, so put back its exact bits, and the forces of its last step.
    neighbors_.history = bed->neighbors.history;
    neighbors_.wall_history = bed->neighbors.wall_history;
    state_.force = bed->particles.force;
    state_.torque = bed->particles.torque;
    if (clumps_.size() > 0) {
      clumps_.force = bed->clumps.force;
      clumps_.torque = bed->clumps.torque;
    }
  }
  reset_energy_counters();
}

void Simulation::save_bed(const std::string& path) const { io::write_bed(*this, path); }

void Simulation::particles_edited() {
  if (clumps_.size() > 0) detail::place_members(clumps_, state_, true);
  rebuild_neighbors();
  for (std::size_t i = 0; i < state_.size(); ++i) {
    state_.force[i].setZero();
    state_.torque[i].setZero();
  }
  compute_forces(0.0);
  guard_energy_ = growth_energy_ = energies().total();
  guard_wall_work_ = growth_work_ = wall_work_;
}

void Simulation::make_bonds(const BondSet* adopted) {
  const bool with_clumps = clumps_.size() > 0;
  if (with_clumps && impl_->clump_of.size() != state_.size()) index_bodies(clumps_, state_.size(), impl_->clump_of);
  const std::vector<std::int32_t>* body = with_clumps ? &impl_->clump_of : nullptr;
  bonds_ = adopted ? *adopted : create_bonds(state_, pairs_, threads_, body);
  if (adopted && body) {
    // A bed saved before members of one clump were kept apart may hold such bonds: inert (the
    // body is rigid) but counted and stiff in the time step. They are dropped, as never made.
    const auto& of = *body;
    const auto inside = [&](const Bond& b) { return of[b.i] >= 0 && of[b.i] == of[b.j]; };
    const auto end = std::remove_if(bonds_.bonds.begin(), bonds_.bonds.end(), inside);
    bonds_.created -= static_cast<long>(bonds_.bonds.end() - end);
    bonds_.bonds.erase(end, bonds_.bonds.end());
  }
  if (bonds_.empty()) return;
  // Bonds are stiffer than the contacts in most cemented samples: they can set the time step.
  const double bond_dt = bond_critical_step(state_, bonds_, pairs_, dt_report_.velocity_scale, &clumps_);
  if (bond_dt < dt_report_.stability) {
    dt_report_.stability = bond_dt;
    dt_report_.stability_source = "parallel bonds (" + std::to_string(bonds_.bonds.size()) + ")";
  }
  if (bond_dt < dt_report_.critical) {
    dt_report_.critical = bond_dt;
    dt_report_.critical_source = dt_report_.stability_source;
    const scene::TimeStepConfig& ts = scene_.simulation.time_step;
    if (!ts.dt) dt_report_.dt = ts.fraction_of_critical.value_or(0.2) * bond_dt;
    dt_report_.unstable = dt_report_.dt > bond_dt;
    if (dt_report_.unstable && !ts.allow_unstable)
      throw Error(scene_.source + ": simulation.time_step: dt " + fmt(dt_report_.dt) +
                  " s exceeds the critical step " + fmt(bond_dt) +
                  " s of the parallel bonds; lower dt or use fraction_of_critical, or set "
                  "simulation.time_step.allow_unstable: true for a study");
    dt_ = dt_report_.dt;
  }
}

std::string Simulation::contact_law_name() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::name(); }, impl_->law);
}

void Simulation::reset_energy_counters() {
  contact_damping_ = global_damping_ = contact_work_ = wall_work_ = 0;
  impl_->friction = 0;
  for (auto& w : walls_) w.work = 0;
  const auto stored = stored_energy();
  stored_reference_ = stored.normal + stored.tangential + stored.bond;
  fracture_reference_ = bonds_.released_energy;
  guard_energy_ = growth_energy_ = energies().total();
  guard_wall_work_ = growth_work_ = 0;
}

Simulation::~Simulation() = default;

tool::FillResult Simulation::tool_fill(std::size_t k) const {
  if (k >= tools_.size()) throw Error("tool_fill: no tool " + std::to_string(k));
  if (!tool_cavities_[k]) return {};
  if (clumps_.size() == 0) return tool::fill_inside(*tool_cavities_[k], tools_[k].state().T_world_body, state_);
  std::vector<double>& volume = impl_->clump_volume;
  if (volume.size() != clumps_.size()) {  // bodies keep their mass: computed once
    volume.resize(clumps_.size());
    for (std::size_t b = 0; b < clumps_.size(); ++b)
      volume[b] = clumps_.mass[b] / scene_.materials[state_.material[clumps_.member[clumps_.member_start[b]]]].density;
  }
  return tool::fill_inside(*tool_cavities_[k], tools_[k].state().T_world_body, state_,
                           tool::ClumpGrains{&clumps_, &volume});
}

std::size_t Simulation::add_tool(ToolBody tool, ToolDriver driver, std::optional<tool::CavityTest> cavity) {
  if (tool.material() >= pairs_.materials())
    throw Error("tool '" + tool.name() + "': material id " + std::to_string(tool.material()) +
                " is not defined");
  tool.set_state(driver(time_));
  tools_.push_back(std::move(tool));
  tool_drivers_.push_back(std::move(driver));
  tool_cavities_.push_back(std::move(cavity));
  // Re-evaluate the forces of the current state with the tool in it (no time passes), so the
  // first step starts from consistent forces and the energy counters include the tool contacts.
  rebuild_neighbors();
  for (std::size_t i = 0; i < state_.size(); ++i) {
    state_.force[i].setZero();
    state_.torque[i].setZero();
  }
  compute_forces(0.0);
  if (steps_ == 0) {
    reset_energy_counters();
  } else {
    guard_energy_ = growth_energy_ = energies().total();
    guard_wall_work_ = growth_work_ = wall_work_;
  }
  return tools_.size() - 1;
}

void Simulation::rebuild_neighbors() {
  neighbors_.build(state_, walls_);
  if (clumps_.size() > 0) drop_intra_clump_pairs();
  if (neighbors_.range > 0) {
    // The most the listed capillary bridges can release before the next rebuild: f_c over the
    // rupture distance plus an overlap of the smaller radius (beyond that the run is lost anyway).
    double b = 0;
    for (std::size_t i = 0; i < state_.size(); ++i) {
      for (std::uint32_t k = neighbors_.start[i]; k < neighbors_.start[i + 1]; ++k) {
        const std::size_t j = neighbors_.j[k];
        const PairParams& p = pairs_(state_.material[i], state_.material[j]);
        b += p.capillary_force * (p.capillary_rupture + std::min(state_.radius[i], state_.radius[j]));
      }
    }
    cohesion_budget_ = b;
  }
  for (auto& wall : walls_) wall.displacement.setZero();
  for (auto& tool : tools_) {
    // Particles that can reach the dilated tool before the next rebuild.
    tool.candidates.clear();
    const Vec3 c = tool.state().T_world_body * Vec3(tool.bounding_centre());
    for (std::size_t i = 0; i < state_.size(); ++i) {
      if (!state_.moving(i)) continue;
      const double reach = tool.bounding_radius() + state_.radius[i] + neighbors_.skin;
      if ((state_.position[i] - c).squaredNorm() < reach * reach)
        tool.candidates.push_back(static_cast<ParticleIndex>(i));
    }
    tool.displacement_bound = 0;
  }
  force_rebuild_ = false;
}

// Members of one clump overlap by construction and are held by the body, not by contacts.
void Simulation::drop_intra_clump_pairs() {
  if (impl_->clump_of.size() != state_.size()) index_bodies(clumps_, state_.size(), impl_->clump_of);
  const auto& body = impl_->clump_of;
  NeighborList& nl = neighbors_;
  const std::size_t stride = static_cast<std::size_t>(nl.history_stride);
  std::uint32_t out = 0;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const std::uint32_t kb = nl.start[i], ke = nl.start[i + 1];
    nl.start[i] = out;
    for (std::uint32_t k = kb; k < ke; ++k) {
      const ParticleIndex j = nl.j[k];
      if (body[i] >= 0 && body[i] == body[j]) continue;
      nl.j[out] = j;
      for (std::size_t q = 0; q < stride; ++q) nl.history[out * stride + q] = nl.history[k * stride + q];
      ++out;
    }
  }
  nl.start[state_.size()] = out;
  nl.j.resize(out);
  nl.history.resize(out * stride);
}

void Simulation::set_wall_controller(std::size_t wall, WallController controller) {
  controllers_.at(wall) = std::move(controller);
}

void Simulation::compute_forces(double history_dt) {
  // An evaluation that advances no time (construction, edits, a new tool) must leave the springs
  // as they are: the laws still write their history (a dashpot term above the Coulomb cap resets
  // a sliding spring), so the stored one is put back afterwards.
  struct KeepHistory {
    NeighborList* nl;
    std::vector<double> pairs, walls;
    ~KeepHistory() {
      if (!nl) return;
      nl->history.swap(pairs);
      nl->wall_history.swap(walls);
    }
  } keep{history_dt == 0.0 ? &neighbors_ : nullptr, {}, {}};
  if (keep.nl) {
    keep.pairs = neighbors_.history;
    keep.walls = neighbors_.wall_history;
  }
  detail::StepContext c;
  c.state = &state_;
  c.neighbors = &neighbors_;
  c.walls = &walls_;
  c.pairs = &pairs_;
  c.force_buffers = &impl_->force_buffers;
  c.torque_buffers = &impl_->torque_buffers;
  c.accumulators = &impl_->accumulators;
  c.wall_forces = &impl_->wall_forces;
  c.wall_works = &impl_->wall_works;
  c.gravity = gravity_;
  c.global_damping = scene_.simulation.global_damping;
  c.dt = dt_;
  c.history_dt = history_dt;
  c.kick = history_dt > 0;
  c.threads = threads_;
  c.overlap_limit = scene_.simulation.overlap_limit;
  for (auto& a : impl_->accumulators) a = {};
  for (auto& wf : impl_->wall_forces) std::fill(wf.begin(), wf.end(), Vec3::Zero());
  for (auto& ww : impl_->wall_works) std::fill(ww.begin(), ww.end(), 0.0);
  const bool observe = options_.track_dissipation;
  const bool plane = scene_.simulation.plane_strain;
  const bool with_clumps = clumps_.size() > 0;
  if (with_clumps) {
    if (impl_->clump_of.size() != state_.size()) index_bodies(clumps_, state_.size(), impl_->clump_of);
    auto& inv_i = impl_->body_inv_inertia;
    inv_i.resize(clumps_.size());
    for (std::size_t b = 0; b < clumps_.size(); ++b) {
      if (plane) {  // the body turns about y alone (clump_kernels.h)
        inv_i[b].setZero();
        inv_i[b](1, 1) = 1.0 / clumps_.inertia[b].y();
      } else {
        const Eigen::Matrix3d r = clumps_.orientation[b].toRotationMatrix();
        inv_i[b] = r * clumps_.inertia[b].cwiseInverse().asDiagonal() * r.transpose();
      }
    }
    c.body_of = impl_->clump_of.data();
    c.body_com = clumps_.position.data();
    c.body_inv_inertia = inv_i.data();
  }
  double tool_work = 0;
  std::vector<BrokenBondLoad> broken_loads;
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if (observe) {
          if (with_clumps) detail::pair_pass<Law, true, true>(c);
          else detail::pair_pass<Law, true>(c);
          for (std::size_t k = 0; k < tools_.size(); ++k) {
            c.tool_index = static_cast<long>(k);
            detail::tool_pass<Law, true>(c, tools_[k], tool_work);
          }
          if (!bonds_.empty()) bond_pass(state_, bonds_, history_dt, &broken_loads);
          if (plane && with_clumps) detail::particle_pass<Law, true, true, true>(c);
          else if (plane) detail::particle_pass<Law, true, true>(c);
          else if (with_clumps) detail::particle_pass<Law, true, false, true>(c);
          else detail::particle_pass<Law, true>(c);
        } else {
          if (with_clumps) detail::pair_pass<Law, false, true>(c);
          else detail::pair_pass<Law, false>(c);
          for (std::size_t k = 0; k < tools_.size(); ++k) {
            c.tool_index = static_cast<long>(k);
            detail::tool_pass<Law, false>(c, tools_[k], tool_work);
          }
          if (!bonds_.empty()) bond_pass(state_, bonds_, history_dt, &broken_loads);
          if (plane && with_clumps) detail::particle_pass<Law, false, true, true>(c);
          else if (plane) detail::particle_pass<Law, false, true>(c);
          else if (with_clumps) detail::particle_pass<Law, false, false, true>(c);
          else detail::particle_pass<Law, false>(c);
        }
      },
      impl_->law);
  // A free sphere's broken-bond load comes off its stored force now, after its second half kick;
  // a clump member's only after its body's (below), or the body would never get that half kick.
  const auto member = [&](ParticleIndex i) { return with_clumps && impl_->clump_of[i] >= 0; };
  for (const BrokenBondLoad& b : broken_loads) {
    if (!member(b.i)) state_.force[b.i] -= b.force_i;
    if (!member(b.j)) state_.force[b.j] += b.force_i;
    if (!member(b.i)) state_.torque[b.i] -= b.torque_i;
    if (!member(b.j)) state_.torque[b.j] -= b.torque_j;
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Vec3 f = Vec3::Zero();
    double work = 0;
    for (int t = 0; t < threads_; ++t) {
      f += impl_->wall_forces[t][w];
      work += impl_->wall_works[t][w];
    }
    walls_[w].force = f;
    walls_[w].work += work;
    wall_work_ += work;
  }
  wall_work_ += tool_work;
  detail::ClumpStepSums clump_sums;
  if (with_clumps) {
    clump_sums = detail::clump_gather_kick(clumps_, state_, gravity_, dt_, history_dt > 0,
                                           scene_.simulation.global_damping, plane);
    const auto take_off = [&](ParticleIndex i, const Vec3& f, const Vec3& t) {
      if (!member(i)) return;
      const auto b = static_cast<std::size_t>(impl_->clump_of[i]);
      state_.force[i] -= f;
      state_.torque[i] -= t;
      Vec3 df = f, dm = (state_.position[i] - clumps_.position[b]).cross(f) + t;
      if (plane) {  // as the gather drops them
        df.y() = 0.0;
        dm.x() = 0.0;
        dm.z() = 0.0;
      }
      clumps_.force[b] -= df;
      clumps_.torque[b] -= dm;
    };
    for (const BrokenBondLoad& b : broken_loads) {
      take_off(b.i, b.force_i, b.torque_i);
      take_off(b.j, -b.force_i, b.torque_j);
    }
  }
  long bad = -1;
  last_kinetic_ = clump_sums.kinetic;
  if (observe) contact_work_ += clump_sums.contact_work;
  global_damping_ += clump_sums.global_damping;
  for (const auto& a : impl_->accumulators) {
    last_kinetic_ += a.kinetic;
    contact_damping_ += a.contact_damping;
    impl_->friction += a.friction;
    global_damping_ += a.global_damping;
    contact_work_ += a.contact_work;
    wall_work_ += a.prescribed_work;
    if (a.bad_particle >= 0 && (bad < 0 || a.bad_particle < bad)) bad = a.bad_particle;
  }
  std::string body;
  if (bad < 0 && clump_sums.bad_body >= 0) {
    const auto b = static_cast<std::size_t>(clump_sums.bad_body);
    bad = clumps_.member[clumps_.member_start[b]];
    body = " (a member of clump " + std::to_string(b) + ", whose force is " + fmt(clumps_.force[b]) +
           " N and torque " + fmt(clumps_.torque[b]) + " N m)";
  }
  if (bad >= 0) {
    std::ostringstream msg;
    // Called before the step counter advances: name the step being taken.
    const bool stepping = history_dt > 0;
    msg << "step " << steps_ + (stepping ? 1 : 0) << " (t = " << fmt(time_ + (stepping ? dt_ : 0.0))
        << " s): particle " << state_.id[bad]
        << " has a non-finite state: x = " << fmt(state_.position[bad])
        << " m, v = " << fmt(state_.velocity[bad]) << " m/s, F = " << fmt(state_.force[bad]) << " N" << body;
    // Name the contact that most likely produced it: the deepest (or non-finite) overlap.
    double worst = -1;
    std::string contact = "no contact";
    for (std::size_t i = 0; i < state_.size(); ++i) {
      for (std::uint32_t k = neighbors_.start[i]; k < neighbors_.start[i + 1]; ++k) {
        const std::size_t j = neighbors_.j[k];
        if (static_cast<long>(i) != bad && static_cast<long>(j) != bad) continue;
        const double dist = (state_.position[j] - state_.position[i]).norm();
        const double ratio = (state_.radius[i] + state_.radius[j] - dist) /
                             std::min(state_.radius[i], state_.radius[j]);
        if (!std::isfinite(ratio) || ratio > worst) {
          worst = std::isfinite(ratio) ? ratio : 1e300;
          contact = "contact " + std::to_string(state_.id[i]) + "-" + std::to_string(state_.id[j]) +
                    " with overlap/radius " + fmt(ratio);
        }
      }
    }
    msg << "; " << contact << ". Check the time step (dt = " << fmt(dt_) << " s, critical "
        << fmt(dt_report_.critical) << " s) and the stiffness.";
    throw SimulationError(msg.str());
  }
  // Only a step can drive bodies through each other; an evaluation that advances no time may see
  // a state being arranged from outside (a clump posed in several moves) and leaves it alone.
  const detail::ThreadAccumulator* deep = nullptr;
  if (history_dt > 0)
    for (const auto& a : impl_->accumulators)
      if (a.overlap_i >= 0 && (!deep || a.overlap_ratio > deep->overlap_ratio)) deep = &a;
  if (deep) {
    const std::size_t i = static_cast<std::size_t>(deep->overlap_i);
    const long o = deep->overlap_other;
    std::string who, speed;
    if (o >= 0) {
      const std::size_t j = static_cast<std::size_t>(o);
      const Vec3 n = (state_.position[j] - state_.position[i]).normalized();
      who = "particles " + std::to_string(state_.id[i]) + " and " + std::to_string(state_.id[j]) + " (radii " +
            fmt(state_.radius[i]) + " and " + fmt(state_.radius[j]) + " m) overlap by " +
            fmt(deep->overlap_ratio) + " of the smaller radius";
      speed = fmt(std::abs((state_.velocity[i] - state_.velocity[j]).dot(n)));
    } else if (o > detail::kToolOther) {
      const Wall& w = walls_[static_cast<std::size_t>(detail::kWallOther - o)];
      who = "particle " + std::to_string(state_.id[i]) + " (radius " + fmt(state_.radius[i]) +
            " m) overlaps wall '" + w.name + "' by " + fmt(deep->overlap_ratio) + " of its radius";
      speed = fmt((state_.velocity[i] - w.velocity).norm());
    } else {
      const ToolBody& t = tools_[static_cast<std::size_t>(detail::kToolOther - o)];
      who = "particle " + std::to_string(state_.id[i]) + " (radius " + fmt(state_.radius[i]) +
            " m) overlaps tool '" + t.name() + "' by " + fmt(deep->overlap_ratio) + " of its radius";
      speed = fmt((state_.velocity[i] - t.state().v_world).norm());
    }
    throw SimulationError(
        "step " + std::to_string(steps_ + 1) + " (t = " + fmt(time_ + dt_) + " s): " + who +
        " (runaway overlap; limit simulation.overlap_limit = " + fmt(scene_.simulation.overlap_limit) +
        "): no contact law describes bodies this deep in each other, they are passing through. " +
        (dt_report_.unstable ? std::string("The time step (") + fmt(dt_) + " s) is above the critical step (" +
                                   fmt(dt_report_.critical) + " s): the integration is unstable."
                             : "The contacts are too soft for the impact speed (" + speed +
                                   " m/s relative), or the time step (" + fmt(dt_) + " s, critical " +
                                   fmt(dt_report_.critical) + " s) too large: stiffen the contacts or lower the speeds."));
  }
}

void Simulation::step() {
  const long n = static_cast<long>(state_.size());
  const double half_dt = 0.5 * dt_;
  const Vec3 lo = impl_->domain_min, hi = impl_->domain_max;
  double max_disp2 = 0;
  long left = 0;
  long entered_bad = n;
  // First half kick and drift (velocity Verlet); a fixed particle keeps its prescribed velocity.
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(max : max_disp2) \
    reduction(+ : left) reduction(min : entered_bad)
  for (long i = 0; i < n; ++i) {
    if (!state_.active(i)) continue;
    if (!std::isfinite(state_.velocity[i].sum() + state_.angular_velocity[i].sum() +
                       state_.position[i].sum()))
      entered_bad = std::min(entered_bad, i);
    state_.velocity[i] += half_dt * state_.inv_mass[i] * state_.force[i];
    state_.angular_velocity[i] += half_dt * state_.inv_inertia[i] * state_.torque[i];
    state_.position[i] += dt_ * state_.velocity[i];
    state_.force[i].setZero();
    state_.torque[i].setZero();
    max_disp2 = std::max(max_disp2, (state_.position[i] - neighbors_.position_at_build[i]).squaredNorm());
    const Vec3& x = state_.position[i];
    // A clump member's position is its body's business: the body leaves whole (below).
    if (!(state_.flags[i] & kClumpMember) && ((x.array() < lo.array()).any() || (x.array() > hi.array()).any())) {
      state_.flags[i] |= kRemoved;
      state_.refresh_inverse(i);
      ++left;
    }
  }
  if (entered_bad < n)
    throw SimulationError("step " + std::to_string(steps_ + 1) + " (t = " + fmt(time_) +
                          " s): particle " + std::to_string(state_.id[entered_bad]) +
                          " entered the step with a non-finite position or velocity (set from "
                          "outside the engine); no contact is involved");
  if (clumps_.size() > 0) {
    max_disp2 = std::max(max_disp2, detail::clump_kick_drift(clumps_, state_, neighbors_.position_at_build, dt_,
                                                                 scene_.simulation.plane_strain));
    left += detail::remove_bodies_outside(clumps_, state_, lo, hi, removed_clumps_);
  }
  double max_wall_disp = 0;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.velocity = controllers_[w] ? controllers_[w](wall, time_) : motion_velocity(wall, time_);
    wall.point += dt_ * wall.velocity;
    wall.displacement += dt_ * wall.velocity;
    max_wall_disp = std::max(max_wall_disp, wall.displacement.norm());
  }
  for (std::size_t k = 0; k < tools_.size(); ++k) {
    ToolBody& tool = tools_[k];
    ToolState next = tool.state();
    if (hold_tools_) {
      next.v_world.setZero();
      next.w_world.setZero();
    } else {
      next = tool_drivers_[k](time_ + dt_);
    }
    const Eigen::Isometry3d& prev = tool.state().T_world_body;
    // A bound on how far any point of the tool moved: origin shift plus rotation angle times
    // the bounding radius about the origin.
    const Eigen::AngleAxisd rot(prev.linear().transpose() * next.T_world_body.linear());
    const double reach = tool.bounding_centre().norm() + tool.bounding_radius();
    tool.displacement_bound +=
        (next.T_world_body.translation() - prev.translation()).norm() + std::abs(rot.angle()) * reach;
    tool.set_state(next);
    max_wall_disp = std::max(max_wall_disp, tool.displacement_bound);
  }
  removed_ += left;
  if (left > 0 || force_rebuild_ || neighbors_.needs_rebuild(std::sqrt(max_disp2), max_wall_disp))
    rebuild_neighbors();
  compute_forces(dt_);
  time_ += dt_;
  ++steps_;
  // Per-step blow-up guard: kinetic energy cannot exceed the mechanical energy of the last check
  // plus the work the walls have put in since, unless the integration is unstable.
  const double budget =
      guard_energy_ + cohesion_budget_ + std::max(0.0, wall_work_ - guard_wall_work_);
  if (last_kinetic_ > scene_.simulation.blowup_factor * budget + 1e-300) {
    throw SimulationError(
        "step " + std::to_string(steps_) + " (t = " + fmt(time_) + " s): kinetic energy " +
        fmt(last_kinetic_) + " J exceeds " + fmt(scene_.simulation.blowup_factor) +
        " times the total energy " + fmt(budget) + " J available (energy blow-up). The time step (" +
        fmt(dt_) + " s, critical " + fmt(dt_report_.critical) +
        " s) is too large for this scene, or the contacts are too stiff.");
  }
  if (steps_ % 100 == 0) check_guards();
}

void Simulation::check_guards() {
  // Energy blow-up: the mechanical energy cannot grow, beyond the work the walls put in, unless
  // the integration is unstable.
  const EnergyReport e = energies();
  const double energy = e.total();
  {
    const double input = wall_work_ - guard_wall_work_;
    // Capillary bridges hold negative energy: both sides are lifted by what they can release.
    if (energy + cohesion_budget_ - input >
        scene_.simulation.blowup_factor * (guard_energy_ + cohesion_budget_) + 1e-300) {
      const ContactStats cs = contact_stats();
      throw SimulationError(
          "step " + std::to_string(steps_) + " (t = " + fmt(time_) + " s): total energy grew from " +
          fmt(guard_energy_) + " J to " + fmt(energy) + " J in 100 steps with " + fmt(input) +
          " J of wall work (limit: factor " + fmt(scene_.simulation.blowup_factor) +
          "); largest overlap/R* " + fmt(cs.max_overlap_ratio) + ". The time step (" + fmt(dt_) +
          " s, critical " + fmt(dt_report_.critical) + " s) is too large for this scene.");
    }
  }
  // Slow growth: a step below the one-contact estimate can still feed a loaded packing a few per
  // cent per hundred steps (docs/stability.md), which the factor above never sees. Since counting
  // began the energy cannot exceed what was there plus what walls, tools and capillary bridges
  // put in; a stable integration fluctuates around that by a few per cent.
  {
    const double input = std::max(0.0, wall_work_ - growth_work_);
    const double available = std::abs(growth_energy_) + input + cohesion_budget_;
    if (energy - growth_energy_ - input > (scene_.simulation.energy_growth_factor - 1.0) * available + 1e-300) {
      throw SimulationError(
          "step " + std::to_string(steps_) + " (t = " + fmt(time_) + " s): total energy " + fmt(energy) +
          " J exceeds " + fmt(scene_.simulation.energy_growth_factor) + " times the " + fmt(available) +
          " J the run held when counting began (" + fmt(growth_energy_) + " J) plus the work of walls and tools (" +
          fmt(input) + " J) (slow energy growth; limit simulation.energy_growth_factor). The time step (" +
          fmt(dt_) + " s, " + fmt(dt_ / dt_report_.critical) + " of the critical " + fmt(dt_report_.critical) +
          " s) is too large for this packing: the critical step is that of one contact, and a loaded packing's "
          "stiffest mode is faster; lower simulation.time_step.fraction_of_critical (default 0.2).");
    }
  }
  guard_energy_ = energy;
  guard_wall_work_ = wall_work_;
}

void Simulation::run_until(double t) {
  while (time_ < t - 0.5 * dt_) step();
}

double Simulation::deposit(const scene::DepositionConfig& cfg) {
  long moving = 0;
  for (std::size_t i = 0; i < state_.size(); ++i) moving += state_.moving(i) ? 1 : 0;
  const double t0 = time_;
  hold_tools_ = true;
  struct Release {
    bool& flag;
    ~Release() { flag = false; }
  } release{hold_tools_};
  // Temporary friction (deposition.friction): every pair, restored however deposition ends.
  struct RestoreFriction {
    PairTable& table;
    std::vector<double> saved;
    ~RestoreFriction() {
      for (MaterialId a = 0; a < table.materials(); ++a)
        for (MaterialId b = 0; b < table.materials(); ++b)
          if (!saved.empty()) table.at(a, b).friction = saved[a * table.materials() + b];
    }
  } restore_friction{pairs_, {}};
  if (cfg.friction) {
    for (MaterialId a = 0; a < pairs_.materials(); ++a)
      for (MaterialId b = 0; b < pairs_.materials(); ++b) {
        restore_friction.saved.push_back(pairs_(a, b).friction);
      }
    for (MaterialId a = 0; a < pairs_.materials(); ++a)
      for (MaterialId b = 0; b < pairs_.materials(); ++b) pairs_.at(a, b).friction = *cfg.friction;
  }
  while (time_ - t0 < cfg.max_time) {
    run_until(time_ + cfg.check_interval);
    long now_moving = 0;
    for (std::size_t i = 0; i < state_.size(); ++i) now_moving += state_.moving(i) ? 1 : 0;
    moving = std::max(now_moving, 1L);
    if (energies().kinetic() / moving < cfg.kinetic_energy_per_particle) break;
  }
  const double settled = time_ - t0;
  hold_tools_ = false;
  time_ = 0;
  steps_ = 0;
  // The tools waited in place; from now on they follow their drivers from time 0 again.
  for (std::size_t k = 0; k < tools_.size(); ++k) {
    const ToolState s0 = tool_drivers_[k](0.0);
    ToolBody& tool = tools_[k];
    const Eigen::AngleAxisd rot(tool.state().T_world_body.linear().transpose() * s0.T_world_body.linear());
    tool.displacement_bound += (s0.T_world_body.translation() - tool.state().T_world_body.translation()).norm() +
                               std::abs(rot.angle()) * (tool.bounding_centre().norm() + tool.bounding_radius());
    tool.set_state(s0);
    tool.work = 0;
  }
  force_rebuild_ = true;
  // Cemented samples are bonded where the deposition left them.
  if (scene_.deposition.enabled && bonds_.created == 0) {
    make_bonds();
    compute_forces(0.0);
  }
  reset_energy_counters();
  return settled;
}

EnergyReport Simulation::energies() const {
  EnergyReport e;
  const long n = static_cast<long>(state_.size());
  const auto sums = ordered_sum<3>(n, threads_, [&](long i, std::array<double, 3>& acc) {
    if (!state_.moving(i) || (state_.flags[i] & kClumpMember)) return;
    const double m = state_.mass[i];
    acc[0] += 0.5 * m * state_.velocity[i].squaredNorm();
    if (state_.inv_inertia[i] > 0)
      acc[1] += 0.5 * state_.angular_velocity[i].squaredNorm() / state_.inv_inertia[i];
    acc[2] -= m * gravity_.dot(state_.position[i] - energy_reference_);
  });
  double kt = sums[0], kr = sums[1], pg = sums[2];
  for (std::size_t b = 0; b < clumps_.size(); ++b) {  // the bodies carry their members' energy
    if (detail::body_removed(clumps_, state_, b)) continue;
    const Vec3 w = detail::body_angular_velocity(clumps_.orientation[b], clumps_.angular_momentum[b],
                                                 clumps_.inertia[b]);
    kt += 0.5 * clumps_.mass[b] * clumps_.velocity[b].squaredNorm();
    kr += 0.5 * clumps_.angular_momentum[b].dot(w);
    pg -= clumps_.mass[b] * gravity_.dot(clumps_.position[b] - energy_reference_);
  }
  e.kinetic_translational = kt;
  e.kinetic_rotational = kr;
  e.gravitational = pg;
  const auto stored = stored_energy();
  const double el = stored.normal + stored.tangential + stored.bond;
  e.elastic = el;
  e.fracture_energy = bonds_.released_energy - fracture_reference_;
  if (options_.track_dissipation) {
    e.damping_dissipation = contact_damping_ + global_damping_;
    // Booked per contact in the step (ContactOutput::friction_work): Coulomb sliding and rolling
    // slip as force times slip, what the rescale of Mindlin's springs takes when the overlap
    // changes, and Luding's plastic work. Nothing here is a residual, so the balance checks the
    // integration, the stored energy and every dissipation term against each other.
    e.friction_dissipation = impl_->friction;
  } else {
    e.damping_dissipation = global_damping_;
  }
  e.wall_work = wall_work_;
  return e;
}

namespace {

// A touching contact of particle i as the diagnostics see it: geometry filled in, velocities
// left to the caller. `other` is the partner particle, or -1 - wall index.
struct TouchingContact {
  long other;
  ContactInput in;      // n, overlap, r_eff, r_scale, m_eff
  double arm_i, arm_j;  // lever arms (arm_j = 0 for walls)
  const double* history;
};

// Calls fn(TouchingContact) for every pair contact owned by i and every wall contact of i.
template <class Fn>
void for_each_touching(const ParticleState& s, const NeighborList& nl, const std::vector<Wall>& walls,
                       int stride, std::size_t i, Fn&& fn) {
  for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
    const std::size_t j = nl.j[k];
    const Vec3 d = s.position[j] - s.position[i];
    const double rsum = s.radius[i] + s.radius[j];
    const double dist = d.norm();
    if (dist >= rsum) continue;
    TouchingContact c;
    c.other = static_cast<long>(j);
    c.in.n = dist > 0 ? Vec3(d / dist) : Vec3::UnitX();
    c.in.overlap = rsum - dist;
    c.in.r_eff = s.radius[i] * s.radius[j] / rsum;
    c.in.r_scale = 2 * c.in.r_eff;
    c.in.m_eff = 1.0 / (s.inv_mass[i] + s.inv_mass[j]);
    c.arm_i = s.radius[i] - 0.5 * c.in.overlap;
    c.arm_j = s.radius[j] - 0.5 * c.in.overlap;
    c.history = nl.history.data() + std::size_t(k) * stride;
    fn(c);
  }
  if (!s.moving(i)) return;
  for (std::uint32_t e = nl.wall_start[i]; e < nl.wall_start[i + 1]; ++e) {
    TouchingContact c;
    const double gap = walls[nl.wall[e]].gap(s.position[i], s.radius[i], c.in.n);
    if (gap >= 0) continue;
    c.other = -1 - static_cast<long>(nl.wall[e]);
    c.in.overlap = -gap;
    c.in.r_eff = c.in.r_scale = s.radius[i];
    c.in.m_eff = s.mass[i];
    c.arm_i = s.radius[i] - 0.5 * c.in.overlap;
    c.arm_j = 0;
    c.history = nl.wall_history.data() + std::size_t(e) * stride;
    fn(c);
  }
}

}  // namespace

Simulation::StoredEnergies Simulation::stored_energy() const {
  StoredEnergies total;
  const long n = static_cast<long>(state_.size());
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        const auto& s = state_;
        const auto sums = ordered_sum<2>(n, threads_, [&](long i, std::array<double, 2>& acc) {
          for_each_touching(s, neighbors_, walls_, Law::kHistory, i, [&](const TouchingContact& c) {
            const MaterialId other = c.other >= 0 ? s.material[c.other] : walls_[-1 - c.other].material;
            const auto e = Law::stored_energy(pairs_(s.material[i], other), c.in, c.history);
            acc[0] += e.normal;
            acc[1] += e.tangential;
          });
        });
        double en = sums[0], et = sums[1];
        for (const auto& tool : tools_) {
          for (std::size_t k = 0; k < tool.contacts.size(); ++k) {
            const ToolContact& tc = tool.contacts[k];
            ContactInput in{};
            in.overlap = tc.overlap;
            in.r_scale = s.radius[tc.particle];
            in.r_eff = tool.effective_radius(tc.feature, in.r_scale);
            const auto e = Law::stored_energy(pairs_(s.material[tc.particle], tool.material()), in,
                                              tool.contact_history.data() + k * Law::kHistory);
            en += e.normal;
            et += e.tangential;
          }
        }
        if constexpr (Law::kLongRange) {
          // Separated pairs inside the capillary reach hold (negative) bridge energy too.
          for (std::size_t i = 0; i < s.size(); ++i) {
            for (std::uint32_t k = neighbors_.start[i]; k < neighbors_.start[i + 1]; ++k) {
              const std::size_t j = neighbors_.j[k];
              const double gap = (s.position[j] - s.position[i]).norm() - s.radius[i] - s.radius[j];
              if (gap >= 0) en += Law::separated_energy(pairs_(s.material[i], s.material[j]), -gap);
            }
          }
        }
        total.normal = en;
        total.tangential = et;
      },
      impl_->law);
  total.bond = bonds_.energy();
  return total;
}

ContactStats Simulation::contact_stats() const {
  ContactStats cs;
  long moving = 0;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    moving += state_.moving(i) ? 1 : 0;
    for_each_touching(state_, neighbors_, walls_, 0, i, [&](const TouchingContact& c) {
      ++(c.other >= 0 ? cs.contacts : cs.wall_contacts);
      cs.max_overlap_ratio = std::max(cs.max_overlap_ratio, c.in.overlap / c.in.r_eff);
    });
  }
  cs.coordination = moving > 0 ? 2.0 * cs.contacts / moving : 0.0;
  return cs;
}

std::vector<ContactRecord> Simulation::contacts() const {
  std::vector<ContactRecord> out;
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        const int stride = Law::kHistory;
        const auto& s = state_;
        std::vector<double> h(std::max(stride, 1));
        for (std::size_t i = 0; i < s.size(); ++i) {
          for_each_touching(s, neighbors_, walls_, stride, i, [&](const TouchingContact& c) {
            ContactInput in = c.in;
            const bool wall = c.other < 0;
            const Vec3 v_other = wall ? walls_[-1 - c.other].velocity : s.velocity[c.other];
            const Vec3 w_other = wall ? Vec3::Zero() : s.angular_velocity[c.other];
            in.v_rel = s.velocity[i] - v_other +
                       (c.arm_i * s.angular_velocity[i] + c.arm_j * w_other).cross(in.n);
            in.w_rel = s.angular_velocity[i] - w_other;
            in.w_mean = 0.5 * (s.angular_velocity[i] + w_other);
            const double isum = s.inv_inertia[i] + (wall ? 0.0 : s.inv_inertia[c.other]);
            in.inertia_eff = isum > 0 ? 1.0 / isum : 0.0;
            in.dt = 0;  // evaluate with the stored history; nothing advances
            std::copy_n(c.history, stride, h.data());
            const MaterialId other = wall ? walls_[-1 - c.other].material : s.material[c.other];
            const auto res = Law::template evaluate<false>(pairs_(s.material[i], other), in, h.data());
            out.push_back({s.id[i], wall ? c.other : s.id[c.other], s.position[i] + c.arm_i * in.n,
                           res.force_i, in.overlap});
          });
        }
      },
      impl_->law);
  return out;
}

std::size_t Simulation::memory_bytes() const {
  const auto& s = state_;
  std::size_t b = s.size() * (5 * sizeof(Vec3) + 4 * sizeof(double) + sizeof(MaterialId) + 1 + 8);
  b += neighbors_.start.capacity() * 4 + neighbors_.j.capacity() * 4 +
       neighbors_.history.capacity() * 8 + neighbors_.wall_start.capacity() * 4 +
       neighbors_.wall.capacity() * 2 + neighbors_.wall_history.capacity() * 8 +
       neighbors_.position_at_build.capacity() * sizeof(Vec3);
  for (const auto& v : impl_->force_buffers) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : impl_->torque_buffers) b += v.capacity() * sizeof(Vec3);
  return b;
}

}  // namespace soil_dem
