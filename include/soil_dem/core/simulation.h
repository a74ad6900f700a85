// The engine's entry point: a scene built once into an immutable model (materials, pair table,
// time step) and a mutable, preallocated state (particles, walls, neighbour list with history).
// One step is, in this order and only here:
//   first half kick + drift -> wall motion -> neighbour list (only when the skin is used up)
//   -> contact forces (particle-particle, particle-wall) -> second half kick -> checks.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/types.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {

// A run stopped by a guard (NaN, energy blow-up, runaway overlap). The message names the step,
// the particle and the contact; the state is left as it was when the guard fired.
class SimulationError : public Error {
 public:
  using Error::Error;
};

struct TimeStepReport {
  double rayleigh = std::numeric_limits<double>::infinity();   // s, pi R sqrt(rho/G)/(0.1631 nu + 0.8766)
  std::string rayleigh_source;                                  // "material 'x', radius r"
  double stability = std::numeric_limits<double>::infinity();  // s, 2/omega_max of the stiffest contact
  std::string stability_source;
  double contact_time = std::numeric_limits<double>::infinity();  // s, shortest contact duration
  double velocity_scale = 0;  // m/s, used for the Hertz estimates
  double critical = 0;        // s, min(rayleigh, stability)
  std::string critical_source;
  double dt = 0;              // s, chosen
  bool unstable = false;      // dt > critical (only with allow_unstable)
};

struct EnergyReport {
  double kinetic_translational = 0;  // J
  double kinetic_rotational = 0;     // J
  double gravitational = 0;          // J, above the domain's lowest corner along gravity
  double elastic = 0;                // J stored in contact springs
  // Dissipation terms are counted only with RunOptions::track_dissipation (else 0).
  double damping_dissipation = 0;    // J, cumulative (dashpots and global damping)
  double friction_dissipation = 0;   // J, cumulative (Coulomb and rolling slip; see energies())
  double wall_work = 0;              // J, cumulative work of moving walls (and of moving fixed
                                     // spheres) on the particles
  double fracture_energy = 0;        // J, cumulative: elastic energy held by bonds when they broke
  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double total() const { return kinetic() + gravitational + elastic; }
  // Constant in time when the bookkeeping closes.
  double balance() const {
    return total() + damping_dissipation + friction_dissipation + fracture_energy - wall_work;
  }
};

struct ContactStats {
  long contacts = 0;        // particle-particle pairs in contact
  long wall_contacts = 0;
  double coordination = 0;  // 2 contacts / moving particles
  double max_overlap_ratio = 0;  // max delta / R*
};

struct ContactRecord {
  std::int64_t id_i = 0;
  std::int64_t id_j = 0;   // particle id, or -1 - wall index for a wall contact
  Vec3 point = Vec3::Zero();  // m
  Vec3 force_i = Vec3::Zero();  // N on i
  double overlap = 0;      // m
};

struct RunOptions {
  bool track_dissipation = true;  // per-contact energy terms each step (small cost)
  int threads = 0;                // 0 = scene value, then OpenMP default
  // m/s, a bound on the speed of any point of the tools that add_tool() will add with live
  // drivers (the node's bucket follows commands not known at construction): it enters the
  // critical step as a moving wall's speed does. 0: none known.
  double tool_speed_bound = 0;
};

class Simulation {
 public:
  explicit Simulation(const scene::SceneConfig& scene, RunOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void step();
  // Steps until time() reaches t (within half a step).
  void run_until(double t);
  // Gravity deposition: runs until the mean kinetic energy per moving particle falls below the
  // threshold or max_time passes; then resets time, step count and dissipation counters.
  // Returns the settling time, s.
  double deposit(const scene::DepositionConfig& cfg);

  double time() const { return time_; }
  long step_count() const { return steps_; }
  double dt() const { return dt_; }
  const TimeStepReport& time_step() const { return dt_report_; }
  const scene::SceneConfig& scene() const { return scene_; }
  const PairTable& pairs() const { return pairs_; }
  int threads() const { return threads_; }

  const ParticleState& particles() const { return state_; }
  // Rigid clumps (empty for scenes without clumps); their members are particles above.
  const ClumpState& clumps() const { return clumps_; }
  ClumpState& mutable_clumps() { return clumps_; }  // tests and drivers; call particles_edited() after
  // Writes the current state with its contact history to an HDF5 bed (io/bed_file.h).
  void save_bed(const std::string& path) const;
  ParticleState& mutable_particles() { return state_; }  // tests and lab-test drivers
  const std::vector<Wall>& walls() const { return walls_; }
  void set_wall_controller(std::size_t wall, WallController controller);
  const NeighborList& neighbors() const { return neighbors_; }
  // Parallel bonds (intact ones, plus the count and energy of the broken ones). They are made
  // at preparation time: by the constructor, or at the end of deposit() when the scene deposits;
  // a bed with bonds brings its own (io/bed_file.h), counters included.
  const BondSet& bonds() const { return bonds_; }
  // The composition of contact roles the kernels of this scene were compiled with.
  std::string contact_law_name() const;

  // Adds a kinematically driven tool; its driver is asked for the tool state at each step's end
  // time (and now, for its initial pose). Add tools before the first step: the energy counters
  // restart then. Returns the tool's index. `cavity` (body frame) serves tool_fill(); without it
  // the fill is 0. The scene's `tools:` are added by the constructor (tool/tool_setup.h).
  // During deposit() the tools hold their pose (zero twist) and their drivers are not asked.
  std::size_t add_tool(ToolBody tool, ToolDriver driver,
                       std::optional<tool::CavityTest> cavity = std::nullopt);
  const std::vector<ToolBody>& tools() const { return tools_; }
  // Particles inside tool k's cavity now (count, mass, solid volume).
  tool::FillResult tool_fill(std::size_t k) const;
  // Tool k's cavity test (capacities); nullptr when it has none.
  const tool::CavityTest* tool_cavity(std::size_t k) const {
    return k < tool_cavities_.size() && tool_cavities_[k] ? &*tool_cavities_[k] : nullptr;
  }
  long removed_particles() const { return removed_; }
  // Clumps that left the domain; each went whole (its members are in removed_particles()).
  long removed_clumps() const { return removed_clumps_; }

  EnergyReport energies() const;
  ContactStats contact_stats() const;
  std::vector<ContactRecord> contacts() const;
  std::size_t memory_bytes() const;

  // Forces the next step to rebuild the neighbour list (after external edits of the state).
  void invalidate_neighbors() { force_rebuild_ = true; }

  // Preparation controls (generate/sample_preparation.h), used between steps.
  const Vec3& gravity() const { return gravity_; }
  void set_gravity(const Vec3& g) { gravity_ = g; }
  PairTable& mutable_pairs() { return pairs_; }
  void set_global_damping(double lambda) { scene_.simulation.global_damping = lambda; }
  // After editing radii, masses, positions or clump states from outside (members are placed on
  // their bodies again): rebuilds the neighbour list and
  // re-evaluates the forces without advancing time, and restarts the blow-up guard from there.
  void particles_edited();

  struct Impl;

 private:
  struct StoredEnergies {
    double normal = 0, tangential = 0;  // J
    double bond = 0;                    // J
  };
  void compute_forces(double history_dt);
  void check_guards();
  void reset_energy_counters();
  void rebuild_neighbors();
  void drop_intra_clump_pairs();
  void make_bonds(const BondSet* adopted = nullptr);  // from the gaps, or a bed's
  StoredEnergies stored_energy() const;

  scene::SceneConfig scene_;
  RunOptions options_;
  PairTable pairs_;
  ParticleState state_;
  ClumpState clumps_;
  std::vector<Wall> walls_;
  std::vector<WallController> controllers_;
  std::vector<ToolBody> tools_;
  std::vector<ToolDriver> tool_drivers_;
  std::vector<std::optional<tool::CavityTest>> tool_cavities_;
  bool hold_tools_ = false;  // deposition: tools keep their pose
  NeighborList neighbors_;
  BondSet bonds_;
  double fracture_reference_ = 0;  // J, bonds_.released_energy when counting began
  double cohesion_budget_ = 0;     // J, energy the capillary bridges can release (blow-up guard)
  TimeStepReport dt_report_;
  Vec3 gravity_ = Vec3::Zero();
  Vec3 energy_reference_ = Vec3::Zero();
  double dt_ = 0;
  double time_ = 0;
  long steps_ = 0;
  long removed_ = 0;
  long removed_clumps_ = 0;
  int threads_ = 1;
  bool force_rebuild_ = true;
  double contact_damping_ = 0;    // J, contact dashpots
  double global_damping_ = 0;     // J, Cundall damping
  double contact_work_ = 0;       // J, work of contact forces on the moving particles
  double stored_reference_ = 0;   // J, energy stored in contacts when counting began
  double wall_work_ = 0;          // J, work of walls and moving fixed spheres on the particles
  double guard_energy_ = 0;      // J, total energy at the last guard check
  double last_kinetic_ = 0;      // J, after the last step
  double guard_wall_work_ = 0;
  double growth_energy_ = 0;     // J, total energy when counting began (slow-growth guard)
  double growth_work_ = 0;       // J, wall_work_ then
  std::unique_ptr<Impl> impl_;
};

// Critical time step of a built scene (used by the constructor and by `soil_dem check`). With
// clumps, a member's contacts see its body's effective mass at the contact point, lower than the
// body's mass (docs/particle-models.md): the estimate takes the lightest.
// tool_speed: m/s, the largest speed of a tool surface point over the run (it counts as a wall's).
TimeStepReport compute_time_step(const scene::SceneConfig& scene, const ParticleState& state,
                                 const PairTable& pairs, const std::vector<Wall>& walls,
                                 const ClumpState* clumps = nullptr, double tool_speed = 0.0);

}  // namespace soil_dem
