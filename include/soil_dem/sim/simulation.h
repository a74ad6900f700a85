// The engine's entry point: a thin facade over a scene model (sim/scene_model.h, immutable while
// it runs), a state (sim/simulation_state.h) and the step function of both (sim/step.h). It
// builds the scene, keeps the current phase (sim/phase.h: the overrides preparation stages ask
// for) and reads naturally for drivers and tests.
#pragma once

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
#include "soil_dem/sim/phase.h"
#include "soil_dem/sim/reports.h"
#include "soil_dem/sim/run_record.h"
#include "soil_dem/sim/scene_model.h"
#include "soil_dem/sim/simulation_state.h"
#include "soil_dem/sim/step.h"
#include "soil_dem/sim/time_step.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {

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
  // Returns the settling time, s. `phase` names it in progress reports (RunOptions::progress).
  double deposit(const scene::DepositionConfig& cfg, const std::string& phase = "deposition");
  // Hands `p` to RunOptions::progress; throws Cancelled when the hook asks to stop.
  void report_progress(const PhaseProgress& p) const;

  const SceneModel& model() const { return *model_; }
  const SimulationState& state() const { return state_; }
  double time() const { return state_.time; }
  long step_count() const { return state_.steps; }
  double dt() const { return model_->dt(); }
  const TimeStepReport& time_step() const { return model_->time_step; }
  const scene::SceneConfig& scene() const { return model_->scene; }
  // The pair table the steps use now: the model's, through the current phase's overrides.
  const PairTable& pairs() const { return phase_.pairs(); }
  int threads() const { return model_->threads; }

  const ParticleState& particles() const { return state_.particles; }
  // Rigid clumps (empty for scenes without clumps); their members are particles above.
  const ClumpState& clumps() const { return state_.clumps; }
  // Edits from drivers and tests: call particles_edited() after changing radii, masses,
  // positions or clump states.
  ParticleState& mutable_particles() { return state_.particles; }
  ClumpState& mutable_clumps() { return state_.clumps; }
  // Writes the current state with its contact history to an HDF5 bed (io/bed_file.h).
  void save_bed(const std::string& path) const;
  // The run's clock, ledger, walls and tools (sim/run_record.h), for a checkpoint; resume() puts
  // them back into a simulation made from the checkpoint's bed and the same scene, which then
  // continues bit for bit. resume() throws Error when the record does not fit this scene (other
  // walls or tools, contacts with particles it does not have).
  RunRecord run_record() const;
  void resume(const RunRecord& record);
  const std::vector<Wall>& walls() const { return state_.walls; }
  void set_wall_controller(std::size_t wall, WallController controller);
  // Drives a cylinder's radius (its radial velocity each step); an empty function stops it.
  // Throws Error for a plane.
  void set_wall_radius_controller(std::size_t wall, RadiusController controller);
  // rad/s from the next step on, about the wall's normal (plane) or axis (cylinder) through its
  // point; throws Error for any other direction, which would move the surface.
  void set_wall_angular_velocity(std::size_t wall, const Vec3& omega);
  const NeighborList& neighbors() const { return state_.neighbors; }
  // Parallel bonds (intact ones, plus the count and energy of the broken ones). They are made
  // at preparation time: by the constructor, or at the end of deposit() when the scene deposits;
  // a bed with bonds brings its own (io/bed_file.h), counters included.
  const BondSet& bonds() const { return state_.bonds; }
  // The composition of contact roles the kernels of this scene were compiled with.
  std::string contact_law_name() const { return model_->law_name(); }

  // Adds a kinematically driven tool; its driver is asked for the tool state at each step's end
  // time (and now, for its initial pose). Add tools before the first step: the energy counters
  // restart then. Returns the tool's index. `cavity` (body frame) serves tool_fill(); without it
  // the fill is 0. The scene's `tools:` are added by the constructor (tool/tool_setup.h).
  // During deposit() the tools hold their pose (zero twist) and their drivers are not asked.
  std::size_t add_tool(ToolBody tool, ToolDriver driver,
                       std::optional<tool::CavityTest> cavity = std::nullopt);
  const std::vector<ToolBody>& tools() const { return state_.tools; }
  // Particles inside tool k's cavity now (count, mass, solid volume).
  tool::FillResult tool_fill(std::size_t k) const;
  // Tool k's cavity test (capacities); nullptr when it has none.
  const tool::CavityTest* tool_cavity(std::size_t k) const {
    return k < state_.tool_cavities.size() && state_.tool_cavities[k] ? &*state_.tool_cavities[k] : nullptr;
  }
  long removed_particles() const { return state_.removed; }
  // Clumps that left the domain; each went whole (its members are in removed_particles()).
  long removed_clumps() const { return state_.removed_clumps; }

  EnergyReport energies() const;
  ContactStats contact_stats() const;
  std::vector<ContactRecord> contacts() const;
  std::size_t memory_bytes() const;

  // Forces the next step to rebuild the neighbour list (after external edits of the state).
  void invalidate_neighbors() { state_.force_rebuild = true; }

  // The phase the steps run in: the model through these overrides (preparation stages; see
  // ScopedPhase). Setting one restarts nothing: call particles_edited() where forces must follow.
  void set_phase(PhaseOverrides overrides);
  const Phase& phase() const { return phase_; }
  // The scene's gravity as the current phase sees it.
  const Vec3& gravity() const { return phase_.gravity(); }
  // After editing radii, masses, positions or clump states from outside (members are placed on
  // their bodies again): rebuilds the neighbour list and
  // re-evaluates the forces without advancing time, and restarts the blow-up guard from there.
  void particles_edited();

 private:
  // Bonds from the gaps (or a bed's); they can lower the critical step, which makes a new model.
  void make_bonds(const BondSet* adopted = nullptr);

  std::shared_ptr<const SceneModel> model_;
  SimulationState state_;
  Phase phase_;
  StepWorkspacePtr workspace_;
  mutable std::vector<double> clump_volume_;  // m^3 per body (mass over the members' density), for fills
};

// Runs a simulation in a phase for a scope, and returns it to the one before however the scope
// ends.
class ScopedPhase {
 public:
  ScopedPhase(Simulation& sim, PhaseOverrides overrides) : sim_(sim), saved_(sim.phase().overrides()) {
    sim_.set_phase(std::move(overrides));
  }
  ~ScopedPhase() { sim_.set_phase(saved_); }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  Simulation& sim_;
  PhaseOverrides saved_;
};

}  // namespace soil_dem
