// The scene model: what a built scene is, immutable while it runs. The scene as loaded, the pair
// table, the chosen contact law (one composition of contact roles, compiled), the time step and
// the fixed frame of the run (gravity, domain, energy reference). Many states can run on one
// model (calibration, studies); preparation that changes the model (bonding a deposited bed
// can lower the critical step) makes a new one.
#pragma once

#include <memory>
#include <string>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/sim/reports.h"

namespace soil_dem {

namespace detail {
struct CompiledLaw;  // the kernels' law variant (src/engine/sim/compiled_law.h)
}

struct SceneModel {
  scene::SceneConfig scene;
  RunOptions options;
  PairTable pairs;
  TimeStepReport time_step;  // time_step.dt is the step the run takes
  Vec3 gravity = Vec3::Zero();           // m/s^2, the scene's (a phase may override it)
  Vec3 domain_min = Vec3::Zero();        // m; particles outside leave the run
  Vec3 domain_max = Vec3::Zero();
  Vec3 energy_reference = Vec3::Zero();  // m, the domain corner lowest along gravity
  int threads = 1;                       // OpenMP threads of this run
  std::shared_ptr<const detail::CompiledLaw> law;

  double dt() const { return time_step.dt; }
  bool plane_strain() const { return scene.simulation.plane_strain; }
  // The composition of contact roles, e.g. "linear+coulomb+rolling".
  std::string law_name() const;
  // Doubles of contact history per contact the law keeps.
  int history_stride() const;
};

}  // namespace soil_dem
