// Diagnostics of a state on its model: the energy books, the stored elastic energy, contact
// statistics and records, memory. Nothing here changes the state.
#include <algorithm>
#include <array>
#include <cmath>
#include <variant>

#include "soil_dem/core/parallel.h"
#include "soil_dem/sim/step.h"
#include "clump_kernels.h"
#include "compiled_law.h"
#include "step_workspace.h"

namespace soil_dem {

using namespace contact;

EnergyReport energies(const SceneModel& model, const Phase& phase, const SimulationState& state) {
  const ParticleState& ps = state.particles;
  EnergyReport e;
  const long n = static_cast<long>(ps.size());
  const auto sums = ordered_sum<3>(n, model.threads, [&](long i, std::array<double, 3>& acc) {
    if (!ps.moving(i) || (ps.flags[i] & kClumpMember)) return;
    const double m = ps.mass[i];
    acc[0] += 0.5 * m * ps.velocity[i].squaredNorm();
    if (ps.inv_inertia[i] > 0)
      acc[1] += 0.5 * ps.angular_velocity[i].squaredNorm() / ps.inv_inertia[i];
    acc[2] -= m * phase.gravity().dot(ps.position[i] - model.energy_reference);
  });
  double kt = sums[0], kr = sums[1], pg = sums[2];
  for (std::size_t b = 0; b < state.clumps.size(); ++b) {  // the bodies carry their members' energy
    if (detail::body_removed(state.clumps, ps, b)) continue;
    const Vec3 w = detail::body_angular_velocity(state.clumps.orientation[b], state.clumps.angular_momentum[b],
                                                 state.clumps.inertia[b]);
    kt += 0.5 * state.clumps.mass[b] * state.clumps.velocity[b].squaredNorm();
    kr += 0.5 * state.clumps.angular_momentum[b].dot(w);
    pg -= state.clumps.mass[b] * phase.gravity().dot(state.clumps.position[b] - model.energy_reference);
  }
  e.kinetic_translational = kt;
  e.kinetic_rotational = kr;
  e.gravitational = pg;
  const auto stored = detail::stored_energy(model, phase, state);
  const double el = stored.normal + stored.tangential + stored.bond;
  e.elastic = el;
  e.fracture_energy = state.bonds.released_energy - state.ledger.fracture_reference;
  if (model.options.track_dissipation) {
    e.damping_dissipation = state.ledger.contact_damping + state.ledger.global_damping + state.ledger.sleep;
    // Booked per contact in the step (ContactOutput::friction_work): Coulomb sliding and rolling
    // slip as force times slip, what the rescale of Mindlin's springs takes when the overlap
    // changes, and Luding's plastic work. Nothing here is a residual, so the balance checks the
    // integration, the stored energy and every dissipation term against each other.
    e.friction_dissipation = state.ledger.friction;
  } else {
    e.damping_dissipation = state.ledger.global_damping + state.ledger.sleep;
  }
  e.wall_work = state.ledger.wall_work;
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

namespace detail {

StoredEnergies stored_energy(const SceneModel& model, const Phase& phase, const SimulationState& state) {
  const ParticleState& ps = state.particles;
  StoredEnergies total;
  const long n = static_cast<long>(ps.size());
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        const auto& s = ps;
        const auto sums = ordered_sum<2>(n, model.threads, [&](long i, std::array<double, 2>& acc) {
          for_each_touching(s, state.neighbors, state.walls, Law::kHistory, i, [&](const TouchingContact& c) {
            const MaterialId other = c.other >= 0 ? s.material[c.other] : state.walls[-1 - c.other].material;
            const auto e = Law::stored_energy(phase.pairs()(s.material[i], other), c.in, c.history);
            acc[0] += e.normal;
            acc[1] += e.tangential;
          });
        });
        double en = sums[0], et = sums[1];
        for (const auto& tool : state.tools) {
          for (std::size_t k = 0; k < tool.contacts.size(); ++k) {
            const ToolContact& tc = tool.contacts[k];
            ContactInput in{};
            in.overlap = tc.overlap;
            in.r_scale = s.radius[tc.particle];
            in.r_eff = tool.effective_radius(tc.feature, in.r_scale);
            const auto e = Law::stored_energy(phase.pairs()(s.material[tc.particle], tool.material()), in,
                                              tool.contact_history.data() + k * Law::kHistory);
            en += e.normal;
            et += e.tangential;
          }
        }
        if constexpr (Law::kLongRange) {
          // Separated pairs inside the capillary reach hold (negative) bridge energy too.
          for (std::size_t i = 0; i < s.size(); ++i) {
            for (std::uint32_t k = state.neighbors.start[i]; k < state.neighbors.start[i + 1]; ++k) {
              const std::size_t j = state.neighbors.j[k];
              const double gap = (s.position[j] - s.position[i]).norm() - s.radius[i] - s.radius[j];
              if (gap >= 0) en += Law::separated_energy(phase.pairs()(s.material[i], s.material[j]), -gap);
            }
          }
        }
        total.normal = en;
        total.tangential = et;
      },
      model.law->law);
  total.bond = state.bonds.energy();
  return total;
}

}  // namespace detail

ContactStats contact_stats(const SimulationState& state) {
  const ParticleState& ps = state.particles;
  ContactStats cs;
  long moving = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    moving += ps.moving(i) ? 1 : 0;
    for_each_touching(ps, state.neighbors, state.walls, 0, i, [&](const TouchingContact& c) {
      ++(c.other >= 0 ? cs.contacts : cs.wall_contacts);
      cs.max_overlap_ratio = std::max(cs.max_overlap_ratio, c.in.overlap / c.in.r_eff);
    });
  }
  cs.coordination = moving > 0 ? 2.0 * cs.contacts / moving : 0.0;
  return cs;
}

std::vector<ContactRecord> contact_records(const SceneModel& model, const Phase& phase,
                                           const SimulationState& state) {
  const ParticleState& ps = state.particles;
  std::vector<ContactRecord> out;
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        const int stride = Law::kHistory;
        const auto& s = ps;
        std::vector<double> h(std::max(stride, 1));
        for (std::size_t i = 0; i < s.size(); ++i) {
          for_each_touching(s, state.neighbors, state.walls, stride, i, [&](const TouchingContact& c) {
            ContactInput in = c.in;
            const bool wall = c.other < 0;
            Vec3 v_other = wall ? state.walls[-1 - c.other].velocity : s.velocity[c.other];
            Vec3 w_other = wall ? Vec3::Zero() : s.angular_velocity[c.other];
            if (wall && state.walls[-1 - c.other].spinning()) {
              const Wall& w = state.walls[-1 - c.other];
              v_other += w.angular_velocity.cross(s.position[i] + c.arm_i * in.n - w.point);
              w_other = w.angular_velocity;
            }
            in.v_rel = s.velocity[i] - v_other +
                       (c.arm_i * s.angular_velocity[i] + c.arm_j * w_other).cross(in.n);
            in.w_rel = s.angular_velocity[i] - w_other;
            in.w_mean = 0.5 * (s.angular_velocity[i] + w_other);
            const double isum = s.inv_inertia[i] + (wall ? 0.0 : s.inv_inertia[c.other]);
            in.inertia_eff = isum > 0 ? 1.0 / isum : 0.0;
            in.dt = 0;  // evaluate with the stored history; nothing advances
            std::copy_n(c.history, stride, h.data());
            const MaterialId other = wall ? state.walls[-1 - c.other].material : s.material[c.other];
            const auto res = Law::template evaluate<false>(phase.pairs()(s.material[i], other), in, h.data());
            out.push_back({s.id[i], wall ? c.other : s.id[c.other], s.position[i] + c.arm_i * in.n,
                           res.force_i, in.overlap});
          });
        }
      },
      model.law->law);
  return out;
}


std::size_t memory_bytes(const SimulationState& state, const StepWorkspace& ws) {
  const auto& s = state.particles;
  std::size_t b = s.size() * (5 * sizeof(Vec3) + 4 * sizeof(double) + sizeof(MaterialId) + 1 + 8);
  b += state.neighbors.start.capacity() * 4 + state.neighbors.j.capacity() * 4 +
       state.neighbors.history.capacity() * 8 + state.neighbors.wall_start.capacity() * 4 +
       state.neighbors.wall.capacity() * 2 + state.neighbors.wall_history.capacity() * 8 +
       state.neighbors.position_at_build.capacity() * sizeof(Vec3);
  for (const auto& v : ws.force_buffers) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : ws.torque_buffers) b += v.capacity() * sizeof(Vec3);
  // 29 B per grain, sleeping only.
  b += state.sleep.rest.capacity() * sizeof(float) + state.sleep.wake.capacity() +
       state.sleep.balance_ref.capacity() * sizeof(Vec3);
  return b;
}

}  // namespace soil_dem
