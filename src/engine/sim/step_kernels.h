// The two force passes of a step, templated on the contact law and on whether energy terms are
// observed. Internal to the engine: included by simulation.cpp only.
//
// Parallel scheme: the half list is split over threads by a fixed static schedule; each thread
// adds pair forces into its own force/torque buffer (thread 0 into the state's arrays), and the
// particle pass sums the buffers in thread order. Results are therefore bit-identical for the same
// thread count; a different thread count changes the summation order (last-bit differences).
#pragma once

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/core/parallel.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem::detail {

struct alignas(64) ThreadAccumulator {
  double contact_damping = 0;  // J: contact dashpots (normal; tangential/rolling while sticking)
  double friction = 0;         // J: sliding and rolling slip, spring rescale, Luding plastic work
  double global_damping = 0;   // J: Cundall damping
  // J: work of all contact forces on the moving particles, booked with the end-of-step velocity:
  // a force of step n+1 acts through that step's second half kick and the next step's first, whose
  // mean velocity is exactly v(n+1), so this matches the integrator's kinetic energy change.
  double contact_work = 0;
  double prescribed_work = 0;  // J: work done on the particles by fixed spheres that move
  double kinetic = 0;          // J after the step (for the per-step blow-up guard)
  long bad_particle = -1;
  // The deepest contact beyond StepContext::overlap_limit (overlap over the smaller radius), for
  // the runaway-overlap guard: particle i and the other side (particle index, or kWallOther - w,
  // or kToolOther - tool).
  double overlap_ratio = 0;
  long overlap_i = -1;
  long overlap_other = 0;
  // Index range this thread's force buffer was written in during the pair pass; the particle
  // pass sums a buffer only there. With contiguous static blocks a thread writes almost only
  // inside its own block, so the reduction costs next to nothing.
  long touched_lo = std::numeric_limits<long>::max();
  long touched_hi = -1;
  // Sleeping grains (kSleep kernels): what this thread put to sleep and woke this step.
  double sleep_energy = 0;  // J, kinetic energy of the grains put to sleep
  long sleeps = 0, wakes = 0;
};

inline constexpr long kWallOther = -1;           // overlap_other = kWallOther - wall index
inline constexpr long kToolOther = -(1L << 40);  // overlap_other = kToolOther - tool index

// A contact deeper than the limit is outside every contact law's range (the bodies are passing
// through each other); its rebound would be a silent wrong answer, so the step stops instead.
// The comparison is false for NaN, which the non-finite guard reports.
inline void note_overlap(ThreadAccumulator& acc, double limit, double overlap, double r_min, long i, long other) {
  if (!(overlap > limit * r_min)) return;
  const double ratio = overlap / r_min;
  if (ratio > acc.overlap_ratio) {
    acc.overlap_ratio = ratio;
    acc.overlap_i = i;
    acc.overlap_other = other;
  }
}

// The observed energy terms of one contact evaluation, booked on the thread's accumulator.
inline void book_dissipation(ThreadAccumulator& acc, const contact::ContactOutput& out) {
  acc.contact_damping += out.normal_damping_work + out.tangential_damping_work;
  acc.friction += out.friction_work;
}

struct StepContext {
  ParticleState* state;
  NeighborList* neighbors;
  std::vector<Wall>* walls;
  const PairTable* pairs;
  std::vector<std::vector<Vec3>>* force_buffers;   // [thread][particle], thread >= 1
  std::vector<std::vector<Vec3>>* torque_buffers;
  std::vector<ThreadAccumulator>* accumulators;
  std::vector<std::vector<Vec3>>* wall_forces;     // [thread][wall]
  std::vector<std::vector<double>>* wall_works;    // [thread][wall], J this step
  std::vector<std::vector<Vec3>>* wall_torques;    // [thread][wall], N m about the wall's point
  std::vector<std::vector<double>>* wall_radial_loads;  // [thread][wall], N, cylinders' outward push
  bool walls_spin = false;  // some wall turns: only then the kernels add omega x r at wall contacts
  Vec3 gravity;
  double global_damping;
  double dt;          // s, integration step
  double history_dt;  // s, history advance (0 for a force evaluation without time passing)
  bool kick;          // apply the second half kick
  int threads;        // OpenMP threads of this simulation (not the process-wide default)
  double parallel_grain = 1.0;  // RunOptions::parallel_grain: how small a loop runs on fewer threads
  double overlap_limit = std::numeric_limits<double>::infinity();  // fraction of the smaller radius
  long tool_index = 0;  // the tool tool_pass is evaluating (for the overlap guard's message)
  // Clump scenes: the body of each particle (-1 for a free sphere), the bodies' centres of mass
  // and world inverse inertia tensors, for contact_inv_mass(). Null without clumps.
  const std::int32_t* body_of = nullptr;
  const Vec3* body_com = nullptr;
  const Eigen::Matrix3d* body_inv_inertia = nullptr;
  // Sleeping grains (kSleep kernels only; scene SleepConfig): the grains' rest timers and wake
  // marks, the thresholds squared, and each tool's bounding sphere grown by the clearance.
  float* sleep_rest = nullptr;
  std::uint8_t* sleep_wake = nullptr;
  double sleep_speed2 = 0;  // (m/s)^2
  double wake_speed2 = 0;   // (m/s)^2
  double rest_time = 0;     // s
  // A balance pass (every balance_interval steps): sleeper pairs are evaluated too (their springs
  // not moved), and a sleeper whose forces no longer balance its weight within `unbalance` (in
  // N per kg: the fraction of the weight times g) wakes.
  bool sleep_balance = false;
  double unbalance = 0;  // N/kg
  Vec3* sleep_balance_ref = nullptr;  // N, each sleeper's net force at its first balance (NaN: none yet)
  std::vector<std::pair<Vec3, double>> tool_reach;  // m: centre, bounding radius + clearance
  const std::uint8_t* wall_moving = nullptr;        // [wall]: the wall moves, turns or breathes
};

// A grain that a tool may reach soon, or that touches a moving wall, stays awake.
inline bool kept_awake(const StepContext& c, const NeighborList& nl, std::size_t i, const Vec3& x, double r) {
  for (const auto& [centre, reach] : c.tool_reach)
    if ((x - centre).squaredNorm() < (reach + r) * (reach + r)) return true;
  for (std::uint32_t e = nl.wall_start[i]; e < nl.wall_start[i + 1]; ++e)
    if (c.wall_moving[nl.wall[e]]) return true;
  return false;
}

// Inverse of the mass a contact on particle i sees along n. A clump member moves with its body,
// whose impulse response at the contact point along n is 1/m_b = 1/M + (d x n) . I^-1 (d x n)
// (rigid-body impact; Stronge, Impact Mechanics, 2000, ch. 5), d from the body's centre of mass;
// d x n is the same for every point on the line of n through the member centre, so d is the
// member centre. The member's inv_mass holds 1/M. A free sphere: its own inverse mass.
inline double contact_inv_mass(const StepContext& c, const ParticleState& s, std::size_t i, const Vec3& n) {
  if (!c.body_of || c.body_of[i] < 0) return s.inv_mass[i];
  const std::int32_t b = c.body_of[i];
  const Vec3 dn = (s.position[i] - c.body_com[b]).cross(n);
  return s.inv_mass[i] + dn.dot(c.body_inv_inertia[b] * dn);
}

// The same as a mass, for contacts with walls and tools (a free sphere's mass bit for bit).
inline double contact_mass(const StepContext& c, const ParticleState& s, std::size_t i, const Vec3& n) {
  if (!c.body_of || c.body_of[i] < 0) return s.mass[i];
  return 1.0 / contact_inv_mass(c, s, i, n);
}

// Loops over particles use contiguous static blocks (one per thread), so the pair pass and the
// particle pass give each thread the same particles and a thread's writes stay in its cache.

// kClumps: the effective mass of a pair touching a clump member is the body's at the contact.
// kSleep: pairs of sleepers are skipped (their springs keep their history); a fast awake grain
// touching a sleeper marks it to wake.
template <class Law, bool kObserve, bool kClumps = false, bool kSleep = false>
void pair_pass(StepContext& c) {
  ParticleState& s = *c.state;
  NeighborList& nl = *c.neighbors;
  const PairTable& table = *c.pairs;
  const long n = static_cast<long>(s.size());
  const int stride = Law::kHistory;
  const Vec3* __restrict x = s.position.data();
  const Vec3* __restrict v = s.velocity.data();
  const Vec3* __restrict w = s.angular_velocity.data();
  const double* __restrict r = s.radius.data();
  const double* __restrict inv_m = s.inv_mass.data();
  const double* __restrict inv_i = s.inv_inertia.data();
  const MaterialId* __restrict mat = s.material.data();
  const std::uint32_t* __restrict start = nl.start.data();
  const ParticleIndex* __restrict jl = nl.j.data();
  double* __restrict hist = nl.history.data();
  const std::uint8_t* __restrict flags = s.flags.data();
  const int team = team_for(static_cast<long>(nl.entries()), kTeamPairEntries * c.parallel_grain, c.threads);

#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    Vec3* __restrict f = t == 0 ? s.force.data() : (*c.force_buffers)[t].data();
    Vec3* __restrict tq = t == 0 ? s.torque.data() : (*c.torque_buffers)[t].data();
    ThreadAccumulator& acc = (*c.accumulators)[t];
    // Contiguous blocks balanced by list entries, not by particles: a bed's free surface has
    // fewer neighbours than its bottom. The split depends only on the list (deterministic).
    const int nt = omp_get_num_threads();
    const double total = static_cast<double>(start[n]);
    auto split = [&](int k) -> long {
      if (k >= nt) return n;
      const auto target = static_cast<std::uint32_t>(total * k / nt);
      return static_cast<long>(std::lower_bound(start, start + n, target) - start);
    };
    const long i_begin = split(t), i_end = split(t + 1);
    for (long i = i_begin; i < i_end; ++i) {
      const std::uint32_t kb = start[i], ke = start[i + 1];
      if (kb == ke) continue;
      acc.touched_lo = std::min(acc.touched_lo, i);
      acc.touched_hi = std::max(acc.touched_hi, static_cast<long>(jl[ke - 1]));  // sorted by j
      const Vec3 xi = x[i];
      const double ri = r[i];
      [[maybe_unused]] const bool asleep_i = kSleep && (flags[i] & kAsleep);
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::uint32_t k = kb; k < ke; ++k) {
        const ParticleIndex j = jl[k];
        [[maybe_unused]] bool asleep_j = false;
        if constexpr (kSleep) {
          asleep_j = flags[j] & kAsleep;
          if (asleep_i && asleep_j && !c.sleep_balance) continue;
        }
        const Vec3 d = x[j] - xi;
        const double rsum = ri + r[j];
        const double dist2 = d.squaredNorm();
        double* h = hist + static_cast<std::size_t>(k) * stride;
        if (dist2 >= rsum * rsum) {
          if constexpr (Law::kHistory > 0) {
            // Most listed pairs apart were apart last step too: reading the history first keeps
            // their cache lines clean instead of storing zeros over zeros every step.
            // (Bits, not values: a -0.0 is rewritten as +0.0, exactly as before.)
            std::uint64_t any = 0;
            for (int q = 0; q < stride; ++q) {
              std::uint64_t bits;
              std::memcpy(&bits, h + q, sizeof bits);
              any |= bits;
            }
            if (any)
              for (int q = 0; q < stride; ++q) h[q] = 0.0;
          }
          if constexpr (Law::kLongRange) {
            // Apart but maybe within the cohesion's reach (capillary bridge): attraction only.
            const PairParams& p = table(mat[i], mat[j]);
            const double reach = rsum + p.get<contact::LinearCapillary>().rupture;
            if (dist2 < reach * reach) {
              const double dist = std::sqrt(dist2);
              contact::ContactInput in;
              in.n = d * (1.0 / dist);
              in.overlap = rsum - dist;
              const contact::ContactOutput out = Law::evaluate_separated(p, in);
              fi += out.force_i;
              f[j] -= out.force_i;
            }
          }
          continue;
        }
        const double dist = std::sqrt(dist2);
        contact::ContactInput in;
        in.n = d * (1.0 / dist);
        in.overlap = rsum - dist;
        in.r_eff = ri * r[j] / rsum;
        in.r_scale = 2.0 * in.r_eff;
        note_overlap(acc, c.overlap_limit, in.overlap, std::min(ri, r[j]), i, static_cast<long>(j));
        if constexpr (kClumps) {
          in.m_eff = 1.0 / (contact_inv_mass(c, s, i, in.n) + contact_inv_mass(c, s, j, in.n));
        } else {
          in.m_eff = 1.0 / (inv_m[i] + inv_m[j]);
        }
        const double arm_i = ri - 0.5 * in.overlap, arm_j = r[j] - 0.5 * in.overlap;
        in.v_rel = v[i] - v[j];
        if constexpr (Law::kHasTangential) {
          in.v_rel += (arm_i * w[i] + arm_j * w[j]).cross(in.n);
          in.w_mean = 0.5 * (w[i] + w[j]);
        }
        if constexpr (Law::kHasRolling) {
          in.w_rel = w[i] - w[j];
          const double isum = inv_i[i] + inv_i[j];
          in.inertia_eff = isum > 0 ? 1.0 / isum : 0.0;
        }
        in.dt = c.history_dt;
        const PairParams& p = table(mat[i], mat[j]);
        double* spring = h;
        [[maybe_unused]] double frozen[Law::kHistory > 0 ? Law::kHistory : 1];
        if constexpr (kSleep && Law::kHistory > 0) {
          // Two sleepers, in a balance pass: their spring is read, not moved.
          if (asleep_i && asleep_j) {
            std::copy_n(h, stride, frozen);
            spring = frozen;
          }
        }
        const contact::ContactOutput out = Law::template evaluate<kObserve>(p, in, spring);
        if constexpr (kSleep) {
          if (asleep_i != asleep_j) {
            const std::size_t awake = asleep_i ? j : static_cast<std::size_t>(i);
            const std::size_t sleeper = asleep_i ? static_cast<std::size_t>(i) : j;
            // Every writer stores the same 1, so the result does not depend on the threads.
            if (v[awake].squaredNorm() > c.wake_speed2) __atomic_store_n(c.sleep_wake + sleeper, 1, __ATOMIC_RELAXED);
          }
        }
        fi += out.force_i;
        f[j] -= out.force_i;
        if constexpr (Law::kHasTangential) {
          const Vec3 m = in.n.cross(out.tangential);
          ti += arm_i * m;
          tq[j] += arm_j * m;
        }
        if constexpr (Law::kHasRolling) {
          ti += out.rolling_torque_i;
          tq[j] -= out.rolling_torque_i;
        }
        if constexpr (kObserve) {
          if (!(kSleep && asleep_i && asleep_j)) book_dissipation(acc, out);
        }
      }
      f[i] += fi;
      tq[i] += ti;
    }
  }
}

// Sums the thread buffers, adds wall contacts, gravity and global damping, and applies the
// second half kick. One pass over the particles.
// kPlane (plane strain): the force's y component and the torque's x and z components are dropped
// before anything uses them, so a state that starts in the y = 0 plane with no out-of-plane
// velocity keeps y, v_y, w_x and w_z exactly zero (the kicks add exact zeros).
// kClumps: a clump member keeps its contact force and torque for its body (clump_kernels.h) and
// gets no gravity, damping or kick of its own.
// kSleep: a sleeper is not moved; it wakes when marked by the pair pass or kept_awake(); an awake
// grain slow for rest_time outside kept_awake() is put to sleep, its kinetic energy booked.
template <class Law, bool kObserve, bool kPlane = false, bool kClumps = false, bool kSleep = false>
void particle_pass(StepContext& c) {
  ParticleState& s = *c.state;
  NeighborList& nl = *c.neighbors;
  const std::vector<Wall>& walls = *c.walls;
  const PairTable& table = *c.pairs;
  const long n = static_cast<long>(s.size());
  const int stride = Law::kHistory;
  const int threads = static_cast<int>(c.force_buffers->size());
  const double half_dt = 0.5 * c.dt;
  const int team = team_for(n, kTeamParticleLoop * c.parallel_grain, c.threads);

#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    ThreadAccumulator& acc = (*c.accumulators)[t];
    std::vector<Vec3>& wall_force = (*c.wall_forces)[t];
    std::vector<double>& wall_work = (*c.wall_works)[t];
    std::vector<Vec3>& wall_torque = (*c.wall_torques)[t];
    std::vector<double>& wall_radial = (*c.wall_radial_loads)[t];
    // nowait: the region's end is the only barrier the pass needs.
#pragma omp for schedule(static) nowait
    for (long i = 0; i < n; ++i) {
      if (!s.active(i)) continue;
      Vec3 f = s.force[i], tq = s.torque[i];
      for (int b = 1; b < threads; ++b) {
        const ThreadAccumulator& other = (*c.accumulators)[b];
        if (i < other.touched_lo || i > other.touched_hi) continue;
        f += (*c.force_buffers)[b][i];
        tq += (*c.torque_buffers)[b][i];
        (*c.force_buffers)[b][i].setZero();
        (*c.torque_buffers)[b][i].setZero();
      }
      if (s.inv_mass[i] == 0.0) {  // fixed: record the reaction, do not move
        s.force[i] = f;
        s.torque[i] = tq;
        if constexpr (kObserve) {
          acc.prescribed_work -= (f.dot(s.velocity[i]) + tq.dot(s.angular_velocity[i])) * c.history_dt;
        }
        continue;
      }
      const Vec3 xi = s.position[i];
      const double ri = s.radius[i];
      if constexpr (kSleep) {
        if (s.flags[i] & kAsleep) {
          // Its force is not evaluated (pairs with other sleepers are skipped): stored as zero,
          // so that a woken grain's first half kick adds nothing it does not have.
          bool wake = c.sleep_wake[i] || kept_awake(c, nl, static_cast<std::size_t>(i), xi, ri);
          if (!wake && c.sleep_balance) {
            // This pass evaluated every pair of the sleeper; with its (still) walls' contacts and
            // its weight, the force must balance: a load that reached it without moving its
            // neighbours fast (a force chain from the tool) shows here, and wakes it.
            for (std::uint32_t e = nl.wall_start[i]; e < nl.wall_start[i + 1]; ++e) {
              const Wall& wall = walls[nl.wall[e]];
              contact::ContactInput in;
              const double gap = wall.gap(xi, ri, in.n);
              if (gap >= 0) continue;
              in.overlap = -gap;
              in.r_eff = ri;
              in.r_scale = ri;
              in.m_eff = s.mass[i];
              in.v_rel = Vec3::Zero();
              in.w_rel = Vec3::Zero();
              in.w_mean = Vec3::Zero();
              in.inertia_eff = s.inv_inertia[i] > 0 ? 1.0 / s.inv_inertia[i] : 0.0;
              in.dt = c.history_dt;
              double spring[Law::kHistory > 0 ? Law::kHistory : 1];
              std::copy_n(nl.wall_history.data() + static_cast<std::size_t>(e) * stride, stride, spring);
              f += Law::template evaluate<false>(table(s.material[i], wall.material), in, spring).force_i;
            }
            // Against its first balance asleep: the frozen contacts hold the grain's last
            // vibration, so the change of the net force, not the net force, tells a new load.
            const Vec3 net = f + s.mass[i] * c.gravity;
            Vec3& ref = c.sleep_balance_ref[i];
            if (!std::isfinite(ref.x())) {
              ref = net;
            } else {
              const double limit = c.unbalance * s.mass[i];
              wake = (net - ref).squaredNorm() > limit * limit;
            }
          }
          s.force[i].setZero();
          s.torque[i].setZero();
          if (wake) {
            s.flags[i] = static_cast<std::uint8_t>(s.flags[i] & ~kAsleep);
            c.sleep_rest[i] = 0;
            ++acc.wakes;
          }
          c.sleep_wake[i] = 0;
          continue;
        }
      }
      for (std::uint32_t e = nl.wall_start[i]; e < nl.wall_start[i + 1]; ++e) {
        const Wall& wall = walls[nl.wall[e]];
        double* h = nl.wall_history.data() + static_cast<std::size_t>(e) * stride;
        contact::ContactInput in;
        const double gap = wall.gap(xi, ri, in.n);
        if (gap >= 0) {
          if constexpr (Law::kHistory > 0) {
            for (int q = 0; q < stride; ++q) h[q] = 0.0;
          }
          continue;
        }
        in.overlap = -gap;
        in.r_eff = ri;
        in.r_scale = ri;
        note_overlap(acc, c.overlap_limit, in.overlap, ri, i, kWallOther - static_cast<long>(nl.wall[e]));
        if constexpr (kClumps) {
          in.m_eff = contact_mass(c, s, i, in.n);
        } else {
          in.m_eff = s.mass[i];
        }
        const double arm = ri - 0.5 * in.overlap;
        // The contact point's lever about the wall's point, for its torque and its turning.
        const Vec3 lever = xi + arm * in.n - wall.point;
        // A turning wall's surface moves at omega x lever under the sphere; the branch keeps the
        // arithmetic of scenes without one exactly what it was.
        const bool spin = c.walls_spin && wall.spinning();
        in.v_rel = s.velocity[i] - wall.velocity;
        if (spin) in.v_rel -= wall.angular_velocity.cross(lever);
        // A cylinder whose radius changes moves its surface along the contact normal (radial).
        const bool breathe = wall.breathing();
        if (breathe) in.v_rel -= wall.radial_velocity * in.n;
        if constexpr (Law::kHasTangential) {
          in.v_rel += arm * s.angular_velocity[i].cross(in.n);
          in.w_mean = 0.5 * s.angular_velocity[i];
          if (spin) in.w_mean += 0.5 * wall.angular_velocity;
        }
        if constexpr (Law::kHasRolling) {
          in.w_rel = s.angular_velocity[i];
          if (spin) in.w_rel -= wall.angular_velocity;
          in.inertia_eff = s.inv_inertia[i] > 0 ? 1.0 / s.inv_inertia[i] : 0.0;
        }
        in.dt = c.history_dt;
        const contact::ContactOutput out =
            Law::template evaluate<kObserve>(table(s.material[i], wall.material), in, h);
        f += out.force_i;
        if constexpr (Law::kHasTangential) tq += arm * in.n.cross(out.tangential);
        if constexpr (Law::kHasRolling) tq += out.rolling_torque_i;
        wall_force[nl.wall[e]] -= out.force_i;
        // The particle's reaction on the wall: -force_i at the contact point, and the rolling
        // resistance torque's opposite.
        Vec3 on_wall = out.force_i.cross(lever);
        if constexpr (Law::kHasRolling) on_wall -= out.rolling_torque_i;
        wall_torque[nl.wall[e]] += on_wall;
        wall_work[nl.wall[e]] += out.force_i.dot(wall.velocity) * c.history_dt;
        if (wall.kind == WallKind::cylinder) {
          const double push = -out.force_i.dot(in.n);
          wall_radial[nl.wall[e]] += push;
          if (breathe) wall_work[nl.wall[e]] -= push * wall.radial_velocity * c.history_dt;
        }
        // Power of the wall's turning on the particle: omega . (lever x F) plus the rolling
        // torque's omega . M (its reaction on the wall is -M).
        if (spin) wall_work[nl.wall[e]] -= wall.angular_velocity.dot(on_wall) * c.history_dt;
        if constexpr (kObserve) book_dissipation(acc, out);
      }
      if constexpr (kClumps) {
        if (s.flags[i] & kClumpMember) {
          s.force[i] = f;
          s.torque[i] = tq;
          continue;
        }
      }
      if constexpr (kPlane) {
        f.y() = 0.0;
        tq.x() = 0.0;
        tq.z() = 0.0;
      }
      const Vec3 f_contact = f;
      f += s.mass[i] * c.gravity;
      if constexpr (kPlane) f.y() = 0.0;
      Vec3 fd = Vec3::Zero(), td = Vec3::Zero();
      if (c.global_damping > 0) {
        // Cundall's non-viscous damping (Orosz et al. n.d., eq. 5; docs/references.md): each
        // component of the force is reduced by lambda |F| against the sign of the velocity
        // estimated at the end of the step.
        const Vec3 v_est = s.velocity[i] + half_dt * s.inv_mass[i] * f;
        const Vec3 w_est = s.angular_velocity[i] + half_dt * s.inv_inertia[i] * tq;
        for (int a = 0; a < 3; ++a) {
          fd[a] = -c.global_damping * std::abs(f[a]) * (v_est[a] > 0 ? 1.0 : (v_est[a] < 0 ? -1.0 : 0.0));
          td[a] = -c.global_damping * std::abs(tq[a]) * (w_est[a] > 0 ? 1.0 : (w_est[a] < 0 ? -1.0 : 0.0));
        }
        f += fd;
        tq += td;
      }
      s.force[i] = f;
      s.torque[i] = tq;
      if (c.kick) {
        s.velocity[i] += half_dt * s.inv_mass[i] * f;
        s.angular_velocity[i] += half_dt * s.inv_inertia[i] * tq;
        const Vec3& v_new = s.velocity[i];
        const Vec3& w_new = s.angular_velocity[i];
        if constexpr (kObserve) {
          acc.contact_work += (f_contact.dot(v_new) + tq.dot(w_new) - td.dot(w_new)) * c.dt;
        }
        // Same argument as contact_work: the damping force's work is F_d . v(n+1) dt.
        acc.global_damping -= (fd.dot(v_new) + td.dot(w_new)) * c.dt;
        acc.kinetic += 0.5 * s.mass[i] * v_new.squaredNorm();
        if (s.inv_inertia[i] > 0) acc.kinetic += 0.5 * w_new.squaredNorm() / s.inv_inertia[i];
        if constexpr (kSleep) {
          const double v2 = v_new.squaredNorm(), w2 = w_new.squaredNorm() * ri * ri;
          if (!(v2 < c.sleep_speed2 && w2 < c.sleep_speed2) || kept_awake(c, nl, static_cast<std::size_t>(i), xi, ri)) {
            c.sleep_rest[i] = 0;
          } else if ((c.sleep_rest[i] = static_cast<float>(c.sleep_rest[i] + c.dt)) >= c.rest_time) {
            double ke = 0.5 * s.mass[i] * v2;
            if (s.inv_inertia[i] > 0) ke += 0.5 * w_new.squaredNorm() / s.inv_inertia[i];
            acc.kinetic -= ke;
            acc.sleep_energy += ke;
            s.velocity[i].setZero();
            s.angular_velocity[i].setZero();
            s.flags[i] = static_cast<std::uint8_t>(s.flags[i] | kAsleep);
            c.sleep_balance_ref[i] = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
            ++acc.sleeps;
          }
        }
      }
      const double check = s.velocity[i].sum() + s.angular_velocity[i].sum() + f.sum() + tq.sum();
      if (!std::isfinite(check) && acc.bad_particle < 0) acc.bad_particle = i;
    }
  }
}

}  // namespace soil_dem::detail

namespace soil_dem::detail {

// What one particle-tool contact books on the tool, the surface loads and the accumulators: kept
// per contact by the thread that evaluated it and added up afterwards in contact order, so the
// sums do not depend on the thread count.
struct ToolBooking {
  contact::ContactOutput out;
  double work = 0;                // J, the tool's work on the particle this step
  double normal_impulse = 0;      // N s, onto the triangle's surface load
  double tangential_impulse = 0;  // N s
  double friction_work = 0;       // J, while sliding
  bool loaded = false;            // the contact adds to the surface load
};

// One thread's share of the tool pass: a contiguous range of candidates.
struct ToolShare {
  std::vector<ToolContact> contacts;
  std::vector<double> history;
  std::vector<ToolBooking> bookings;
  ThreadAccumulator overlap;  // the deepest contact of the range (the runaway-overlap guard)
  std::vector<ToolBody::Candidate> found;
  std::vector<bool> taken;
};

// Candidates [begin, end) of the tool pass. Contact history follows a particle across triangles:
// each new contact takes the history of the same particle's previous contact whose closest point
// (body frame) was nearest, within one particle radius. Writes only the candidates' own forces.
template <class Law, bool kObserve>
void tool_range(StepContext& c, const ToolBody& tool, const std::vector<ToolContact>& old_contacts,
                const std::vector<double>& old_history, std::size_t begin, std::size_t end, ToolShare& share) {
  ParticleState& s = *c.state;
  const PairTable& table = *c.pairs;
  const int stride = Law::kHistory;
  const Eigen::Isometry3d& T = tool.state().T_world_body;
  const Eigen::Isometry3d T_inv = T.inverse();
  const SurfaceLoad& load = tool.surface_load;
  const double load_dt = c.history_dt;
  const bool cached = tool.candidate_triangle_start.size() == tool.candidates.size() + 1;
  share.contacts.clear();
  share.history.clear();
  share.bookings.clear();
  share.overlap = {};
  auto& found = share.found;
  auto& taken = share.taken;
  std::size_t old_pos = 0;
  if (begin < end) {
    const ParticleIndex first = tool.candidates[begin];
    old_pos = static_cast<std::size_t>(
        std::lower_bound(old_contacts.begin(), old_contacts.end(), first,
                         [](const ToolContact& a, ParticleIndex i) { return a.particle < i; }) -
        old_contacts.begin());
  }
  for (std::size_t q = begin; q < end; ++q) {
    const ParticleIndex i = tool.candidates[q];
    if (!s.moving(i)) continue;
    const Vec3 xb = T_inv * Vec3(s.position[i]);
    if (cached) {
      const std::uint32_t* near = tool.candidate_triangles.data();
      tool.sphere_contacts(xb, s.radius[i], near + tool.candidate_triangle_start[q],
                           near + tool.candidate_triangle_start[q + 1], found);
    } else {
      tool.sphere_contacts(xb, s.radius[i], found);
    }
    while (old_pos < old_contacts.size() && old_contacts[old_pos].particle < i) ++old_pos;
    std::size_t old_end = old_pos;
    while (old_end < old_contacts.size() && old_contacts[old_end].particle == i) ++old_end;
    taken.assign(old_end - old_pos, false);
    const double ri = s.radius[i];
    for (const auto& k : found) {
      ToolContact tc;
      tc.particle = i;
      tc.triangle = k.triangle;
      tc.feature = k.feature;
      tc.point_body = k.point_body;
      const Vec3 q = T * Vec3(k.point_body);
      contact::ContactInput in;
      if (k.distance > 1e-12 * ri) {
        in.n = (q - s.position[i]) / k.distance;
      } else {  // centre on the core surface: fall back to the face normal
        in.n = -(T.linear() * tool.mesh().area_normal(k.triangle)).normalized();
      }
      in.overlap = ri + tool.sphero_radius() - k.distance;
      note_overlap(share.overlap, c.overlap_limit, in.overlap, ri, i, kToolOther - c.tool_index);
      in.r_eff = tool.effective_radius(k.feature, ri);
      in.r_scale = ri;
      in.m_eff = contact_mass(c, s, i, in.n);
      const double arm = ri - 0.5 * in.overlap;
      const Vec3 p = s.position[i] + arm * in.n;
      const Vec3 v_tool = tool.velocity_at(p);
      in.v_rel = s.velocity[i] - v_tool;
      if constexpr (Law::kHasTangential) in.v_rel += arm * s.angular_velocity[i].cross(in.n);
      if constexpr (Law::kHasTangential) in.w_mean = 0.5 * (s.angular_velocity[i] + tool.state().w_world);
      if constexpr (Law::kHasRolling) {
        in.w_rel = s.angular_velocity[i] - tool.state().w_world;
        in.inertia_eff = s.inv_inertia[i] > 0 ? 1.0 / s.inv_inertia[i] : 0.0;
      }
      in.dt = c.history_dt;
      const std::size_t slot = share.contacts.size();
      share.history.resize((slot + 1) * stride, 0.0);
      double* h = share.history.data() + slot * stride;
      if constexpr (Law::kHistory > 0) {
        double best = ri;
        std::size_t best_k = old_end;
        for (std::size_t o = old_pos; o < old_end; ++o) {
          const double dist = (old_contacts[o].point_body - k.point_body).norm();
          if (!taken[o - old_pos] && dist < best) {
            best = dist;
            best_k = o;
          }
        }
        if (best_k < old_end) {
          taken[best_k - old_pos] = true;
          std::copy_n(old_history.data() + best_k * stride, stride, h);
        }
      }
      // An evaluation that advances no time must leave the spring as found: the law still
      // writes it (the cap resets a spring whose dashpot term exceeds it).
      double scratch[Law::kHistory > 0 ? Law::kHistory : 1];
      double* law_history = h;
      if (Law::kHistory > 0 && !(c.history_dt > 0)) {
        std::copy_n(h, stride, scratch);
        law_history = scratch;
      }
      ToolBooking b;
      b.out = Law::template evaluate<kObserve>(table(s.material[i], tool.material()), in, law_history);
      const contact::ContactOutput& out = b.out;
      s.force[i] += out.force_i;
      Vec3 tq = Vec3::Zero();
      if constexpr (Law::kHasTangential) tq += arm * in.n.cross(out.tangential);
      if constexpr (Law::kHasRolling) tq += out.rolling_torque_i;
      s.torque[i] += tq;
      // Power of the tool on the particle: its force at the moving contact point and, with
      // rolling resistance, its couple against the tool's spin.
      double power = out.force_i.dot(v_tool);
      if constexpr (Law::kHasRolling) power += out.rolling_torque_i.dot(tool.state().w_world);
      b.work = power * c.history_dt;
      tc.point_world = p;
      tc.force_world = out.force_i;
      tc.overlap = in.overlap;
      // The cap the law used (with cohesion mu (f_n + adhesion)), not mu f_n.
      tc.sliding = Law::kHasTangential && out.sliding && out.tangential.squaredNorm() > 0;
      if (load_dt > 0 && k.triangle < load.normal_impulse.size()) {
        const double ft = out.tangential.norm();
        b.loaded = true;
        b.normal_impulse = -out.force_i.dot(in.n) * load_dt;
        b.tangential_impulse = ft * load_dt;
        if (tc.sliding) {
          const Vec3 vt = in.v_rel - in.v_rel.dot(in.n) * in.n;
          b.friction_work = ft * vt.norm() * load_dt;
        }
      }
      share.contacts.push_back(tc);
      share.bookings.push_back(b);
    }
  }
}

// Particle-tool contacts, after the pair pass and before the particle pass. The candidates are
// split into contiguous ranges, one per thread, when there are enough of them; each particle is
// a candidate once, so the ranges write disjoint forces. The tool's force, torque and work, the
// surface loads and the dissipation are then booked contact by contact in candidate order.
template <class Law, bool kObserve>
void tool_pass(StepContext& c, ToolBody& tool, std::vector<ToolShare>& shares, double& external_work) {
  const Vec3 origin = tool.state().T_world_body.translation();
  std::vector<ToolContact> old_contacts;
  std::vector<double> old_history;
  old_contacts.swap(tool.contacts);
  old_history.swap(tool.contact_history);
  tool.force_world.setZero();
  tool.torque_world.setZero();
  ThreadAccumulator& acc = (*c.accumulators)[0];
  SurfaceLoad& load = tool.surface_load;
  const double load_dt = c.history_dt;
  load.elapsed += load_dt;
  const std::size_t n = tool.candidates.size();
  // The uncached query shares the tool's stamp array, and a region costs a wake-up of the other
  // threads (core/parallel.h): below a few hundred candidates per thread fewer threads are faster.
  const bool cached = tool.candidate_triangle_start.size() == n + 1;
  const int parts = cached ? team_for(static_cast<long>(n), kTeamToolCandidates * c.parallel_grain, c.threads) : 1;
  if (shares.size() < static_cast<std::size_t>(parts)) shares.resize(parts);
  if (parts == 1) {
    tool_range<Law, kObserve>(c, tool, old_contacts, old_history, 0, n, shares[0]);
  } else {
#pragma omp parallel num_threads(parts)
    {
      const int t = omp_get_thread_num();
      const std::size_t begin = n * t / parts, end = n * (t + 1) / parts;
      tool_range<Law, kObserve>(c, tool, old_contacts, old_history, begin, end, shares[t]);
    }
  }
  for (int t = 0; t < parts; ++t) {
    ToolShare& share = shares[t];
    const ThreadAccumulator& o = share.overlap;
    if (o.overlap_ratio > acc.overlap_ratio) {
      acc.overlap_ratio = o.overlap_ratio;
      acc.overlap_i = o.overlap_i;
      acc.overlap_other = o.overlap_other;
    }
    for (std::size_t k = 0; k < share.contacts.size(); ++k) {
      const ToolContact& tc = share.contacts[k];
      const ToolBooking& b = share.bookings[k];
      tool.force_world -= b.out.force_i;
      tool.torque_world -= (tc.point_world - origin).cross(b.out.force_i);
      if constexpr (Law::kHasRolling) tool.torque_world -= b.out.rolling_torque_i;
      tool.work += b.work;
      external_work += b.work;
      if constexpr (kObserve) book_dissipation(acc, b.out);
      if (b.loaded) {
        load.normal_impulse[tc.triangle] += b.normal_impulse;
        load.tangential_impulse[tc.triangle] += b.tangential_impulse;
        if (tc.sliding) {
          load.friction_work[tc.triangle] += b.friction_work;
          load.time_at_limit[tc.triangle] += load_dt;
        }
      }
    }
    tool.contacts.insert(tool.contacts.end(), share.contacts.begin(), share.contacts.end());
    tool.contact_history.insert(tool.contact_history.end(), share.history.begin(), share.history.end());
  }
}

}  // namespace soil_dem::detail
