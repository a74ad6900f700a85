// The step: velocity Verlet with the contact forces between the half kicks, the neighbour
// list rebuilt when the skin is used up, and the guards. A function of the model (through the
// phase) and the state; the workspace holds the per-thread scratch.
#include "soil_dem/sim/step.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <type_traits>
#include <variant>

#include "soil_dem/core/parallel.h"
#include "clump_kernels.h"
#include "compiled_law.h"
#include "step_kernels.h"
#include "step_workspace.h"

namespace soil_dem {

using namespace contact;

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string fmt(const Vec3& v) { return "(" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + ")"; }

// Members of one clump overlap by construction and are held by the body, not by contacts.
void drop_intra_clump_pairs(SimulationState& state, StepWorkspace& ws) {
  const ParticleState& ps = state.particles;
  const auto& body = detail::bodies_of(state, ws);
  NeighborList& nl = state.neighbors;
  const std::size_t stride = static_cast<std::size_t>(nl.history_stride);
  std::uint32_t out = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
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
  nl.start[ps.size()] = out;
  nl.j.resize(out);
  nl.history.resize(out * stride);
}


}  // namespace

namespace detail {

void index_bodies(const ClumpState& c, std::size_t particles, std::vector<std::int32_t>& body) {
  body.assign(particles, -1);
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
      body[c.member[k]] = static_cast<std::int32_t>(b);
}

const std::vector<std::int32_t>& bodies_of(const SimulationState& state, StepWorkspace& ws) {
  if (ws.clump_of.size() != state.particles.size())
    index_bodies(state.clumps, state.particles.size(), ws.clump_of);
  return ws.clump_of;
}

void rebuild_neighbors(const SceneModel& /*model*/, const Phase& phase, SimulationState& state, StepWorkspace& ws) {
  ParticleState& ps = state.particles;
  state.neighbors.build(ps, state.walls);
  if (state.clumps.size() > 0) drop_intra_clump_pairs(state, ws);
  if (state.neighbors.range > 0) {
    // The most the listed capillary bridges can release before the next rebuild: f_c over the
    // rupture distance plus an overlap of the smaller radius (beyond that the run is lost anyway).
    double b = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      for (std::uint32_t k = state.neighbors.start[i]; k < state.neighbors.start[i + 1]; ++k) {
        const std::size_t j = state.neighbors.j[k];
        const PairParams& pp = phase.pairs()(ps.material[i], ps.material[j]);
        const contact::LinearCapillary::Params& bridge = pp.get<contact::LinearCapillary>();
        b += bridge.max_force * (bridge.rupture + std::min(ps.radius[i], ps.radius[j]));
      }
    }
    state.ledger.cohesion_budget = b;
  }
  for (auto& wall : state.walls) {
    wall.displacement.setZero();
    wall.radial_displacement = 0;
  }
  for (auto& tool : state.tools) {
    // Particles that can reach the dilated tool before the next rebuild.
    tool.candidates.clear();
    const Vec3 c = tool.state().T_world_body * Vec3(tool.bounding_centre());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!ps.moving(i)) continue;
      const double reach = tool.bounding_radius() + ps.radius[i] + state.neighbors.skin;
      if ((ps.position[i] - c).squaredNorm() < reach * reach)
        tool.candidates.push_back(static_cast<ParticleIndex>(i));
    }
    // Their triangles, with the reach grown by twice the skin (ToolBody::candidate_triangles):
    // until the next build a particle moves by at most the skin less the tool's motion, bounded
    // at the tool's bounding reach; a particle near the surface can lie up to its radius, the
    // dilation and the skin beyond that reach, which a turning tool moves by at most one more skin.
    const Eigen::Isometry3d T_inv = tool.state().T_world_body.inverse();
    tool.candidate_triangle_start.assign(1, 0);
    tool.candidate_triangles.clear();
    std::vector<std::uint32_t> near;
    for (const ParticleIndex i : tool.candidates) {
      tool.triangles_near(T_inv * Vec3(ps.position[i]), ps.radius[i] + tool.sphero_radius() + 2.0 * state.neighbors.skin,
                          near);
      tool.candidate_triangles.insert(tool.candidate_triangles.end(), near.begin(), near.end());
      tool.candidate_triangle_start.push_back(static_cast<std::uint32_t>(tool.candidate_triangles.size()));
    }
    tool.displacement_bound = 0;
  }
  state.force_rebuild = false;
}


// Whether this evaluation runs the sleeping kernels, with their context filled in. Sleeping
// acts while the tools are driven (not in the deposition, which holds them); when it does not,
// every sleeper is woken.
bool prepare_sleep(const SceneModel& model, const Phase& phase, SimulationState& state, detail::StepContext& c,
                   bool unsupported) {
  const scene::SleepConfig& cfg = model.scene.simulation.sleep;
  ParticleState& ps = state.particles;
  SleepState& sl = state.sleep;
  const bool on = cfg.enabled && !phase.hold_tools() && !unsupported;
  if (!on) {
    if (sl.asleep > 0) {
      for (auto& fl : ps.flags) fl = static_cast<std::uint8_t>(fl & ~kAsleep);
      sl.wakes += sl.asleep;
      sl.asleep = 0;
      std::fill(sl.rest.begin(), sl.rest.end(), 0.0f);
    }
    return false;
  }
  if (sl.rest.size() != ps.size()) {
    sl.rest.resize(ps.size(), 0.0f);
    sl.wake.resize(ps.size(), 0);
    sl.balance_ref.resize(ps.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  c.sleep_balance_ref = sl.balance_ref.data();
  c.sleep_rest = sl.rest.data();
  c.sleep_wake = sl.wake.data();
  c.sleep_speed2 = cfg.speed * cfg.speed;
  c.wake_speed2 = cfg.wake_speed * cfg.wake_speed;
  c.rest_time = cfg.rest_time;
  // Stepping only: an evaluation that advances no time leaves the sleepers as they are.
  c.sleep_balance = c.history_dt > 0 && cfg.balance_interval > 0 && (state.steps + 1) % cfg.balance_interval == 0;
  c.unbalance = cfg.unbalance * phase.gravity().norm();
  c.tool_reach.clear();
  for (const ToolBody& tool : state.tools)
    c.tool_reach.emplace_back(tool.state().T_world_body * Vec3(tool.bounding_centre()),
                              tool.bounding_radius() + tool.sphero_radius() + cfg.tool_clearance);
  sl.wall_moving.resize(state.walls.size());
  for (std::size_t w = 0; w < state.walls.size(); ++w) {
    const Wall& wall = state.walls[w];
    sl.wall_moving[w] = wall.velocity.squaredNorm() > 0 || wall.spinning() || wall.breathing() ||
                        static_cast<bool>(state.wall_controllers[w]) || static_cast<bool>(state.radius_controllers[w]);
  }
  c.wall_moving = sl.wall_moving.data();
  return true;
}

void compute_forces(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws,
                    double history_dt) {
  ParticleState& ps = state.particles;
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
  } keep{history_dt == 0.0 ? &state.neighbors : nullptr, {}, {}};
  if (keep.nl) {
    keep.pairs = state.neighbors.history;
    keep.walls = state.neighbors.wall_history;
  }
  detail::StepContext c;
  c.state = &ps;
  c.neighbors = &state.neighbors;
  c.walls = &state.walls;
  c.pairs = &phase.pairs();
  c.force_buffers = &ws.force_buffers;
  c.torque_buffers = &ws.torque_buffers;
  c.accumulators = &ws.accumulators;
  c.wall_forces = &ws.wall_forces;
  c.wall_works = &ws.wall_works;
  c.wall_torques = &ws.wall_torques;
  c.wall_radial_loads = &ws.wall_radial_loads;
  for (const Wall& w : state.walls) c.walls_spin = c.walls_spin || w.spinning();
  c.gravity = phase.gravity();
  c.global_damping = phase.global_damping();
  c.dt = model.dt();
  c.history_dt = history_dt;
  c.kick = history_dt > 0;
  c.threads = model.threads;
  c.parallel_grain = model.options.parallel_grain;
  c.overlap_limit = model.scene.simulation.overlap_limit;
  for (auto& a : ws.accumulators) a = {};
  for (auto& wf : ws.wall_forces) std::fill(wf.begin(), wf.end(), Vec3::Zero());
  for (auto& ww : ws.wall_works) std::fill(ww.begin(), ww.end(), 0.0);
  for (auto& wt : ws.wall_torques) std::fill(wt.begin(), wt.end(), Vec3::Zero());
  for (auto& wr : ws.wall_radial_loads) std::fill(wr.begin(), wr.end(), 0.0);
  const bool observe = model.options.track_dissipation;
  const bool plane = model.scene.simulation.plane_strain;
  const bool with_clumps = state.clumps.size() > 0;
  if (with_clumps) {
    if (ws.clump_of.size() != ps.size()) index_bodies(state.clumps, ps.size(), ws.clump_of);
    auto& inv_i = ws.body_inv_inertia;
    inv_i.resize(state.clumps.size());
    for (std::size_t b = 0; b < state.clumps.size(); ++b) {
      if (plane) {  // the body turns about y alone (clump_kernels.h)
        inv_i[b].setZero();
        inv_i[b](1, 1) = 1.0 / state.clumps.inertia[b].y();
      } else {
        const Eigen::Matrix3d r = state.clumps.orientation[b].toRotationMatrix();
        inv_i[b] = r * state.clumps.inertia[b].cwiseInverse().asDiagonal() * r.transpose();
      }
    }
    c.body_of = ws.clump_of.data();
    c.body_com = state.clumps.position.data();
    c.body_inv_inertia = inv_i.data();
  }
  double tool_work = 0;
  std::vector<BrokenBondLoad> broken_loads;
  const bool sleeping = prepare_sleep(model, phase, state, c, with_clumps || plane || !state.bonds.empty());
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (!Law::kLongRange) {
          if (sleeping) {
            const auto run = [&](auto observe_tag) {
              constexpr bool kObs = decltype(observe_tag)::value;
              detail::pair_pass<Law, kObs, false, true>(c);
              for (std::size_t k = 0; k < state.tools.size(); ++k) {
                c.tool_index = static_cast<long>(k);
                detail::tool_pass<Law, kObs>(c, state.tools[k], ws.tool_shares, tool_work);
              }
              detail::particle_pass<Law, kObs, false, false, true>(c);
            };
            if (observe) run(std::true_type{});
            else run(std::false_type{});
            return;
          }
        }
        if (observe) {
          if (with_clumps) detail::pair_pass<Law, true, true>(c);
          else detail::pair_pass<Law, true>(c);
          for (std::size_t k = 0; k < state.tools.size(); ++k) {
            c.tool_index = static_cast<long>(k);
            detail::tool_pass<Law, true>(c, state.tools[k], ws.tool_shares, tool_work);
          }
          if (!state.bonds.empty()) bond_pass(ps, state.bonds, history_dt, &broken_loads);
          if (plane && with_clumps) detail::particle_pass<Law, true, true, true>(c);
          else if (plane) detail::particle_pass<Law, true, true>(c);
          else if (with_clumps) detail::particle_pass<Law, true, false, true>(c);
          else detail::particle_pass<Law, true>(c);
        } else {
          if (with_clumps) detail::pair_pass<Law, false, true>(c);
          else detail::pair_pass<Law, false>(c);
          for (std::size_t k = 0; k < state.tools.size(); ++k) {
            c.tool_index = static_cast<long>(k);
            detail::tool_pass<Law, false>(c, state.tools[k], ws.tool_shares, tool_work);
          }
          if (!state.bonds.empty()) bond_pass(ps, state.bonds, history_dt, &broken_loads);
          if (plane && with_clumps) detail::particle_pass<Law, false, true, true>(c);
          else if (plane) detail::particle_pass<Law, false, true>(c);
          else if (with_clumps) detail::particle_pass<Law, false, false, true>(c);
          else detail::particle_pass<Law, false>(c);
        }
      },
      model.law->law);
  // A free sphere's broken-bond load comes off its stored force now, after its second half kick;
  // a clump member's only after its body's (below), or the body would never get that half kick.
  const auto member = [&](ParticleIndex i) { return with_clumps && ws.clump_of[i] >= 0; };
  for (const BrokenBondLoad& b : broken_loads) {
    if (!member(b.i)) ps.force[b.i] -= b.force_i;
    if (!member(b.j)) ps.force[b.j] += b.force_i;
    if (!member(b.i)) ps.torque[b.i] -= b.torque_i;
    if (!member(b.j)) ps.torque[b.j] -= b.torque_j;
  }
  for (std::size_t w = 0; w < state.walls.size(); ++w) {
    Vec3 f = Vec3::Zero(), torque = Vec3::Zero();
    double work = 0, radial = 0;
    for (int t = 0; t < model.threads; ++t) {
      f += ws.wall_forces[t][w];
      torque += ws.wall_torques[t][w];
      work += ws.wall_works[t][w];
      radial += ws.wall_radial_loads[t][w];
    }
    state.walls[w].force = f;
    state.walls[w].radial_load = radial;
    state.walls[w].torque = torque;
    state.walls[w].work += work;
    state.ledger.wall_work += work;
  }
  state.ledger.wall_work += tool_work;
  detail::ClumpStepSums clump_sums;
  if (with_clumps) {
    clump_sums = detail::clump_gather_kick(state.clumps, ps, phase.gravity(), model.dt(), history_dt > 0,
                                           phase.global_damping(), plane);
    const auto take_off = [&](ParticleIndex i, const Vec3& f, const Vec3& t) {
      if (!member(i)) return;
      const auto b = static_cast<std::size_t>(ws.clump_of[i]);
      ps.force[i] -= f;
      ps.torque[i] -= t;
      Vec3 df = f, dm = (ps.position[i] - state.clumps.position[b]).cross(f) + t;
      if (plane) {  // as the gather drops them
        df.y() = 0.0;
        dm.x() = 0.0;
        dm.z() = 0.0;
      }
      state.clumps.force[b] -= df;
      state.clumps.torque[b] -= dm;
    };
    for (const BrokenBondLoad& b : broken_loads) {
      take_off(b.i, b.force_i, b.torque_i);
      take_off(b.j, -b.force_i, b.torque_j);
    }
  }
  if (sleeping) {
    SleepState& sl = state.sleep;
    for (const auto& a : ws.accumulators) {
      state.ledger.sleep += a.sleep_energy;
      sl.sleeps += a.sleeps;
      sl.wakes += a.wakes;
      sl.asleep += a.sleeps - a.wakes;
    }
    if (history_dt > 0) {
      sl.asleep_steps += static_cast<double>(sl.asleep);
      ++sl.steps;
    }
  }
  long bad = -1;
  state.ledger.last_kinetic = clump_sums.kinetic;
  if (observe) state.ledger.contact_work += clump_sums.contact_work;
  state.ledger.global_damping += clump_sums.global_damping;
  for (const auto& a : ws.accumulators) {
    state.ledger.last_kinetic += a.kinetic;
    state.ledger.contact_damping += a.contact_damping;
    state.ledger.friction += a.friction;
    state.ledger.global_damping += a.global_damping;
    state.ledger.contact_work += a.contact_work;
    state.ledger.wall_work += a.prescribed_work;
    if (a.bad_particle >= 0 && (bad < 0 || a.bad_particle < bad)) bad = a.bad_particle;
  }
  std::string body;
  if (bad < 0 && clump_sums.bad_body >= 0) {
    const auto b = static_cast<std::size_t>(clump_sums.bad_body);
    bad = state.clumps.member[state.clumps.member_start[b]];
    body = " (a member of clump " + std::to_string(b) + ", whose force is " + fmt(state.clumps.force[b]) +
           " N and torque " + fmt(state.clumps.torque[b]) + " N m)";
  }
  if (bad >= 0) {
    std::ostringstream msg;
    // Called before the step counter advances: name the step being taken.
    const bool stepping = history_dt > 0;
    msg << "step " << state.steps + (stepping ? 1 : 0) << " (t = " << fmt(state.time + (stepping ? model.dt() : 0.0))
        << " s): particle " << ps.id[bad]
        << " has a non-finite state: x = " << fmt(ps.position[bad])
        << " m, v = " << fmt(ps.velocity[bad]) << " m/s, F = " << fmt(ps.force[bad]) << " N" << body;
    // Name the contact that most likely produced it: the deepest (or non-finite) overlap.
    double worst = -1;
    std::string contact = "no contact";
    for (std::size_t i = 0; i < ps.size(); ++i) {
      for (std::uint32_t k = state.neighbors.start[i]; k < state.neighbors.start[i + 1]; ++k) {
        const std::size_t j = state.neighbors.j[k];
        if (static_cast<long>(i) != bad && static_cast<long>(j) != bad) continue;
        const double dist = (ps.position[j] - ps.position[i]).norm();
        const double ratio = (ps.radius[i] + ps.radius[j] - dist) /
                             std::min(ps.radius[i], ps.radius[j]);
        if (!std::isfinite(ratio) || ratio > worst) {
          worst = std::isfinite(ratio) ? ratio : 1e300;
          contact = "contact " + std::to_string(ps.id[i]) + "-" + std::to_string(ps.id[j]) +
                    " with overlap/radius " + fmt(ratio);
        }
      }
    }
    msg << "; " << contact << ". Check the time step (dt = " << fmt(model.dt()) << " s, critical "
        << fmt(model.time_step.critical) << " s) and the stiffness.";
    throw SimulationError(msg.str());
  }
  // Only a step can drive bodies through each other; an evaluation that advances no time may see
  // a state being arranged from outside (a clump posed in several moves) and leaves it alone.
  const detail::ThreadAccumulator* deep = nullptr;
  if (history_dt > 0)
    for (const auto& a : ws.accumulators)
      if (a.overlap_i >= 0 && (!deep || a.overlap_ratio > deep->overlap_ratio)) deep = &a;
  if (deep) {
    const std::size_t i = static_cast<std::size_t>(deep->overlap_i);
    const long o = deep->overlap_other;
    const double dt = model.dt();
    const TimeStepReport& ts = model.time_step;
    std::string who, speed;
    if (o >= 0) {
      const std::size_t j = static_cast<std::size_t>(o);
      const Vec3 n = (ps.position[j] - ps.position[i]).normalized();
      who = "particles " + std::to_string(ps.id[i]) + " and " + std::to_string(ps.id[j]) + " (radii " +
            fmt(ps.radius[i]) + " and " + fmt(ps.radius[j]) + " m) overlap by " + fmt(deep->overlap_ratio) +
            " of the smaller radius";
      speed = fmt(std::abs((ps.velocity[i] - ps.velocity[j]).dot(n)));
    } else if (o > detail::kToolOther) {
      const Wall& w = state.walls[static_cast<std::size_t>(detail::kWallOther - o)];
      who = "particle " + std::to_string(ps.id[i]) + " (radius " + fmt(ps.radius[i]) + " m) overlaps wall '" +
            w.name + "' by " + fmt(deep->overlap_ratio) + " of its radius";
      speed = fmt((ps.velocity[i] - w.velocity).norm());
    } else {
      const ToolBody& tb = state.tools[static_cast<std::size_t>(detail::kToolOther - o)];
      who = "particle " + std::to_string(ps.id[i]) + " (radius " + fmt(ps.radius[i]) + " m) overlaps tool '" +
            tb.name() + "' by " + fmt(deep->overlap_ratio) + " of its radius";
      speed = fmt((ps.velocity[i] - tb.state().v_world).norm());
    }
    throw SimulationError(
        "step " + std::to_string(state.steps + 1) + " (t = " + fmt(state.time + dt) + " s): " + who +
        " (runaway overlap; limit simulation.overlap_limit = " + fmt(model.scene.simulation.overlap_limit) +
        "): no contact law describes bodies this deep in each other, they are passing through. " +
        (ts.unstable ? std::string("The time step (") + fmt(dt) + " s) is above the critical step (" +
                           fmt(ts.critical) + " s): the integration is unstable."
                     : "The contacts are too soft for the impact speed (" + speed +
                           " m/s relative), or the time step (" + fmt(dt) + " s, critical " + fmt(ts.critical) +
                           " s) too large: stiffen the contacts or lower the speeds."));
  }
}


}  // namespace detail

namespace {

void check_guards(const SceneModel& model, const Phase& phase, SimulationState& state);

void step_once(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws) {
  ParticleState& ps = state.particles;
  const double dt = model.dt();
  const long n = static_cast<long>(ps.size());
  const double half_dt = 0.5 * dt;
  const Vec3 lo = model.domain_min, hi = model.domain_max;
  double max_disp2 = 0;
  long left = 0;
  long entered_bad = n;
  // First half kick and drift (velocity Verlet); a fixed particle keeps its prescribed velocity.
#pragma omp parallel for schedule(static) num_threads(team_for(n, kTeamLightLoop * model.options.parallel_grain, model.threads)) reduction(max : max_disp2) \
    reduction(+ : left) reduction(min : entered_bad)
  for (long i = 0; i < n; ++i) {
    if (ps.flags[i] & (kRemoved | kAsleep)) {
      // A sleeper stays where it fell asleep, which may be away from where the list was built.
      if (ps.active(i))
        max_disp2 = std::max(max_disp2, (ps.position[i] - state.neighbors.position_at_build[i]).squaredNorm());
      continue;
    }
    if (!std::isfinite(ps.velocity[i].sum() + ps.angular_velocity[i].sum() +
                       ps.position[i].sum()))
      entered_bad = std::min(entered_bad, i);
    ps.velocity[i] += half_dt * ps.inv_mass[i] * ps.force[i];
    ps.angular_velocity[i] += half_dt * ps.inv_inertia[i] * ps.torque[i];
    ps.position[i] += dt * ps.velocity[i];
    ps.force[i].setZero();
    ps.torque[i].setZero();
    max_disp2 = std::max(max_disp2, (ps.position[i] - state.neighbors.position_at_build[i]).squaredNorm());
    const Vec3& x = ps.position[i];
    // A clump member's position is its body's business: the body leaves whole (below).
    if (!(ps.flags[i] & kClumpMember) && ((x.array() < lo.array()).any() || (x.array() > hi.array()).any())) {
      ps.flags[i] |= kRemoved;
      ps.refresh_inverse(i);
      ++left;
    }
  }
  if (entered_bad < n)
    throw SimulationError("step " + std::to_string(state.steps + 1) + " (t = " + fmt(state.time) +
                          " s): particle " + std::to_string(ps.id[entered_bad]) +
                          " entered the step with a non-finite position or velocity (set from "
                          "outside the engine); no contact is involved");
  if (state.clumps.size() > 0) {
    max_disp2 = std::max(max_disp2, detail::clump_kick_drift(state.clumps, ps, state.neighbors.position_at_build, dt,
                                                                 model.scene.simulation.plane_strain));
    left += detail::remove_bodies_outside(state.clumps, ps, lo, hi, state.removed_clumps);
  }
  double max_wall_disp = 0;
  for (std::size_t w = 0; w < state.walls.size(); ++w) {
    Wall& wall = state.walls[w];
    wall.velocity = state.wall_controllers[w] ? state.wall_controllers[w](wall, state.time) : motion_velocity(wall, state.time);
    wall.point += dt * wall.velocity;
    wall.displacement += dt * wall.velocity;
    // The turn does not move the surface (about its own normal or axis): no rebuild for it.
    if (wall.spinning()) wall.rotation += dt * wall.angular_velocity.dot(wall.normal);
    if (state.radius_controllers[w]) {
      wall.radial_velocity = state.radius_controllers[w](wall, state.time);
      wall.radius += dt * wall.radial_velocity;
      wall.radial_displacement += dt * wall.radial_velocity;
      if (!(wall.radius > 0))
        throw SimulationError("step " + std::to_string(state.steps + 1) + ": cylinder '" + wall.name +
                              "' shrank to radius " + fmt(wall.radius) + " m (its radius controller drove it)");
    } else {
      // Without a controller the radius stays (a resumed record may carry the last rate).
      wall.radial_velocity = 0;
    }
    // A surface point moves by at most the translation plus the radius change.
    max_wall_disp = std::max(max_wall_disp, wall.displacement.norm() + std::abs(wall.radial_displacement));
  }
  for (std::size_t k = 0; k < state.tools.size(); ++k) {
    ToolBody& tool = state.tools[k];
    ToolState next = tool.state();
    if (phase.hold_tools()) {
      next.v_world.setZero();
      next.w_world.setZero();
    } else {
      next = state.tool_drivers[k](state.time + dt);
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
  state.removed += left;
  if (left > 0 || state.force_rebuild || state.neighbors.needs_rebuild(std::sqrt(max_disp2), max_wall_disp))
    detail::rebuild_neighbors(model, phase, state, ws);
  detail::compute_forces(model, phase, state, ws, dt);
  state.time += dt;
  ++state.steps;
  // Per-step blow-up guard: kinetic energy cannot exceed the mechanical energy of the last check
  // plus the work the walls have put in since, unless the integration is unstable.
  const double budget =
      state.ledger.guard_energy + state.ledger.cohesion_budget + std::max(0.0, state.ledger.wall_work - state.ledger.guard_wall_work);
  if (state.ledger.last_kinetic > model.scene.simulation.blowup_factor * budget + 1e-300) {
    throw SimulationError(
        "step " + std::to_string(state.steps) + " (t = " + fmt(state.time) + " s): kinetic energy " +
        fmt(state.ledger.last_kinetic) + " J exceeds " + fmt(model.scene.simulation.blowup_factor) +
        " times the total energy " + fmt(budget) + " J available (energy blow-up). The time step (" +
        fmt(dt) + " s, critical " + fmt(model.time_step.critical) +
        " s) is too large for this scene, or the contacts are too stiff.");
  }
  if (state.steps % 100 == 0) check_guards(model, phase, state);
}


void check_guards(const SceneModel& model, const Phase& phase, SimulationState& state) {
  // Energy blow-up: the mechanical energy cannot grow, beyond the work the walls put in, unless
  // the integration is unstable.
  const EnergyReport e = energies(model, phase, state);
  const double energy = e.total();
  {
    const double input = state.ledger.wall_work - state.ledger.guard_wall_work;
    // Capillary bridges hold negative energy: both sides are lifted by what they can release.
    if (energy + state.ledger.cohesion_budget - input >
        model.scene.simulation.blowup_factor * (state.ledger.guard_energy + state.ledger.cohesion_budget) + 1e-300) {
      const ContactStats cs = contact_stats(state);
      throw SimulationError(
          "step " + std::to_string(state.steps) + " (t = " + fmt(state.time) + " s): total energy grew from " +
          fmt(state.ledger.guard_energy) + " J to " + fmt(energy) + " J in 100 steps with " + fmt(input) +
          " J of wall work (limit: factor " + fmt(model.scene.simulation.blowup_factor) +
          "); largest overlap/R* " + fmt(cs.max_overlap_ratio) + ". The time step (" + fmt(model.dt()) +
          " s, critical " + fmt(model.time_step.critical) + " s) is too large for this scene.");
    }
  }
  // Slow growth: a step below the one-contact estimate can still feed a loaded packing a few per
  // cent per hundred steps (docs/stability.md), which the factor above never sees. Since counting
  // began the energy cannot exceed what was there plus what walls, tools and capillary bridges
  // put in; a stable integration fluctuates around that by a few per cent.
  {
    const EnergyLedger& l = state.ledger;
    const double dt = model.dt();
    const double input = std::max(0.0, l.wall_work - l.growth_work);
    const double available = std::abs(l.growth_energy) + input + l.cohesion_budget;
    const double factor = model.scene.simulation.energy_growth_factor;
    if (energy - l.growth_energy - input > (factor - 1.0) * available + 1e-300) {
      throw SimulationError(
          "step " + std::to_string(state.steps) + " (t = " + fmt(state.time) + " s): total energy " + fmt(energy) +
          " J exceeds " + fmt(factor) + " times the " + fmt(available) + " J the run held when counting began (" +
          fmt(l.growth_energy) + " J) plus the work of walls and tools (" + fmt(input) +
          " J) (slow energy growth; limit simulation.energy_growth_factor). The time step (" + fmt(dt) + " s, " +
          fmt(dt / model.time_step.critical) + " of the critical " + fmt(model.time_step.critical) +
          " s) is too large for this packing: the critical step is that of one contact, and a loaded packing's "
          "stiffest mode is faster; lower simulation.time_step.fraction_of_critical (default 0.2).");
    }
  }
  state.ledger.guard_energy = energy;
  state.ledger.guard_wall_work = state.ledger.wall_work;
}


}  // namespace

void StepWorkspaceDeleter::operator()(StepWorkspace* w) const { delete w; }

StepWorkspacePtr make_step_workspace(const SceneModel& model, const SimulationState& state) {
  StepWorkspacePtr ws(new StepWorkspace);
  const int threads = model.threads;
  const std::size_t n = state.particles.size();
  ws->force_buffers.assign(threads, {});
  ws->torque_buffers.assign(threads, {});
  for (int t = 1; t < threads; ++t) {
    ws->force_buffers[t].assign(n, Vec3::Zero());
    ws->torque_buffers[t].assign(n, Vec3::Zero());
  }
  ws->accumulators.assign(threads, {});
  ws->wall_forces.assign(threads, std::vector<Vec3>(state.walls.size(), Vec3::Zero()));
  ws->wall_works.assign(threads, std::vector<double>(state.walls.size(), 0.0));
  ws->wall_torques.assign(threads, std::vector<Vec3>(state.walls.size(), Vec3::Zero()));
  ws->wall_radial_loads.assign(threads, std::vector<double>(state.walls.size(), 0.0));
  return ws;
}

void advance(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws) {
  step_once(model, phase, state, ws);
}

void evaluate_forces(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws) {
  detail::rebuild_neighbors(model, phase, state, ws);
  ParticleState& ps = state.particles;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.force[i].setZero();
    ps.torque[i].setZero();
  }
  detail::compute_forces(model, phase, state, ws, 0.0);
}

void reset_ledger(const SceneModel& model, const Phase& phase, SimulationState& state) {
  EnergyLedger& l = state.ledger;
  l.contact_damping = l.global_damping = l.contact_work = l.wall_work = 0;
  l.friction = 0;
  for (auto& w : state.walls) w.work = 0;
  l.fracture_reference = state.bonds.released_energy;
  l.guard_energy = l.growth_energy = energies(model, phase, state).total();
  l.guard_wall_work = l.growth_work = 0;
}

void restart_guard(const SceneModel& model, const Phase& phase, SimulationState& state) {
  EnergyLedger& l = state.ledger;
  l.guard_energy = l.growth_energy = energies(model, phase, state).total();
  l.guard_wall_work = l.growth_work = l.wall_work;
}

}  // namespace soil_dem
