// Gravity deposition: the scene runs in a phase with its tools held (and the deposition's own
// friction, when it sets one) until the grains come to rest; the clock then starts again at 0.
#include <algorithm>

#include "soil_dem/sim/simulation.h"
#include "step_workspace.h"

namespace soil_dem {

void Simulation::report_progress(const PhaseProgress& p) const {
  if (model_->options.progress && !model_->options.progress(p)) throw Cancelled(p.phase + ": cancelled");
}

double Simulation::deposit(const scene::DepositionConfig& cfg, const std::string& phase) {
  const auto count_moving = [&] {
    long moving = 0;
    for (std::size_t i = 0; i < state_.particles.size(); ++i) moving += state_.particles.moving(i) ? 1 : 0;
    return moving;
  };
  const double t0 = time();
  double settled = 0;
  {
    PhaseOverrides overrides = phase_.overrides();
    overrides.hold_tools = true;
    if (cfg.friction) overrides.friction = *cfg.friction;
    ScopedPhase deposition(*this, overrides);
    PhaseProgress start;  // at once, so that a front end times the phase from its beginning
    start.phase = phase;
    start.max_time = cfg.max_time;
    start.kinetic_threshold = cfg.kinetic_energy_per_particle;
    report_progress(start);
    while (time() - t0 < cfg.max_time) {
      run_until(time() + cfg.check_interval);
      const long moving = std::max(count_moving(), 1L);
      const double per_particle = energies().kinetic() / moving;
      if (per_particle < cfg.kinetic_energy_per_particle) break;
      PhaseProgress p;
      p.phase = phase;
      p.simulated = time() - t0;
      p.max_time = cfg.max_time;
      p.kinetic_energy = per_particle;
      p.kinetic_threshold = cfg.kinetic_energy_per_particle;
      report_progress(p);
    }
    settled = time() - t0;
    state_.time = 0;
    state_.steps = 0;
    // The tools waited in place; from now on they follow their drivers from time 0 again.
    for (std::size_t k = 0; k < state_.tools.size(); ++k) {
      const ToolState s0 = state_.tool_drivers[k](0.0);
      ToolBody& tool = state_.tools[k];
      const Eigen::AngleAxisd rot(tool.state().T_world_body.linear().transpose() * s0.T_world_body.linear());
      tool.displacement_bound += (s0.T_world_body.translation() - tool.state().T_world_body.translation()).norm() +
                                 std::abs(rot.angle()) * (tool.bounding_centre().norm() + tool.bounding_radius());
      tool.set_state(s0);
      tool.work = 0;
    }
    state_.force_rebuild = true;
  }
  // Cemented samples are bonded where the deposition left them, in the scene's own phase: the
  // forces the next step starts from are the bonded bed's with the scene's friction, evaluated
  // afresh (not added onto the last deposition step's).
  if (model_->scene.deposition.enabled && state_.bonds.created == 0) {
    make_bonds();
    evaluate_forces(*model_, phase_, state_, *workspace_);
  }
  reset_ledger(*model_, phase_, state_);
  return settled;
}

}  // namespace soil_dem
