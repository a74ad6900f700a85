// Critical time step: the Rayleigh time of the smallest sphere of each material (the convention
// of Hertz-based codes) and the stability limit 2/omega of the stiffest contact mode, with omega
// from the normal spring and from the tangential spring acting through rotation (3.5 k_t / m*).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <Eigen/Eigenvalues>

#include "soil_dem/sim/time_step.h"

namespace soil_dem {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

struct Smallest {
  double radius = std::numeric_limits<double>::infinity();
  double mass = 0;
  bool present = false;
  bool clump = false;  // a clump member's candidate (see below)
};

// The lightest mass a contact on clump member i can see. Its body (mass M, world inverse inertia
// A, member centre at d from the centre of mass) moves at a contact point along n as a mass
// 1/m = 1/M + (d x n) . A (d x n) (the contact point is on the line of n through the member
// centre, so d is the member centre); the largest over n is 1/M + lambda_max(B), B = [d]^T A [d].
// Along a tangent t the contact point adds its lever arm r: 1/m_t <= 1/M + 3.5 lambda_max(B) +
// 1.4 r^2 lambda_max(A) (Young's inequality, weighted as a sphere's 3.5 = 1 + r^2 / (0.4 r^2)).
// The estimate's tangential mode is 3.5 k_t / m, so the mass returned covers both modes.
// Plane strain: the body turns about y only, A = e_y e_y^T / I_y.
double lightest_member_mass(const ClumpState& c, std::size_t b, const Vec3& d, double r, bool plane) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  if (plane) {
    a(1, 1) = 1.0 / c.inertia[b].y();
  } else {
    const Eigen::Matrix3d rot = c.orientation[b].toRotationMatrix();
    a = rot * c.inertia[b].cwiseInverse().asDiagonal() * rot.transpose();
  }
  Eigen::Matrix3d dx;
  dx << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
  const double lb = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(dx.transpose() * a * dx).eigenvalues().maxCoeff();
  const double la = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(a).eigenvalues().maxCoeff();
  const double inv_m = 1.0 / c.mass[b];
  const double inv_n = inv_m + std::max(lb, 0.0);
  const double inv_t = inv_m + 3.5 * std::max(lb, 0.0) + 1.4 * r * r * std::max(la, 0.0);
  return 1.0 / std::max(inv_n, inv_t / 3.5);
}

}  // namespace

TimeStepReport compute_time_step(const scene::SceneConfig& scene, const ParticleState& state,
                                 const PairTable& pairs, const std::vector<Wall>& walls,
                                 const ClumpState* clumps, double tool_speed) {
  TimeStepReport rep;
  const std::size_t nm = scene.materials.size();
  std::vector<Smallest> smallest(nm);
  double v_max = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.active(i)) continue;
    auto& s = smallest[state.material[i]];
    s.present = true;
    if (state.radius[i] < s.radius) {
      s.radius = state.radius[i];
      s.mass = state.mass[i];
    }
    v_max = std::max(v_max, state.velocity[i].norm() + state.angular_velocity[i].norm() * state.radius[i]);
  }
  // Clump members: a member's mass is not its own sphere's, so the smallest sphere need not be
  // the stiffest mode. Every estimate grows with the radius (or does not depend on it) and falls
  // with the mass, so the candidates are the members (radius, lightest mass) that no other member
  // has both a larger radius and a smaller mass than: a handful per template (bodies of one
  // template give the same pairs, kept once within 1e-9).
  std::vector<std::vector<Smallest>> lightest(nm);
  if (clumps) {
    std::vector<std::vector<std::pair<double, double>>> members(nm);  // (radius, mass)
    for (std::size_t b = 0; b < clumps->size(); ++b) {
      for (std::uint32_t k = clumps->member_start[b]; k < clumps->member_start[b + 1]; ++k) {
        const ParticleIndex i = clumps->member[k];
        if (!state.active(i)) continue;
        members[state.material[i]].emplace_back(
            state.radius[i], lightest_member_mass(*clumps, b, state.position[i] - clumps->position[b],
                                                  state.radius[i], scene.simulation.plane_strain));
      }
    }
    for (std::size_t a = 0; a < nm; ++a) {
      auto& m = members[a];
      std::sort(m.begin(), m.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
      });
      double lightest_so_far = std::numeric_limits<double>::infinity();
      for (const auto& [r, mass] : m) {
        if (mass >= lightest_so_far * (1 - 1e-9)) continue;
        lightest_so_far = mass;
        Smallest c;
        c.radius = r;
        c.mass = mass;
        c.present = c.clump = true;
        lightest[a].push_back(c);
      }
    }
  }
  double wall_speed = 0;
  for (const auto& w : walls) {
    if (const auto* v = std::get_if<scene::VelocityMotion>(&w.motion))
      wall_speed = std::max(wall_speed, std::sqrt(v->velocity.x * v->velocity.x +
                                                  v->velocity.y * v->velocity.y +
                                                  v->velocity.z * v->velocity.z));
    if (const auto* s = std::get_if<scene::ServoMotion>(&w.motion))
      wall_speed = std::max(wall_speed, s->max_speed);
  }
  // A turning wall's surface moves at |omega| times the distance from its axis, at most the
  // domain's diagonal.
  {
    const auto& d = scene.domain;
    const double diagonal = Vec3(d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z).norm();
    for (const auto& w : walls)
      if (w.spinning()) wall_speed = std::max(wall_speed, w.angular_velocity.norm() * diagonal);
  }
  // A tool surface moving into the particles is a rigid body of infinite mass like a wall: its
  // fastest point (Simulation samples the drivers over the run) sets the impact speed as a wall
  // of that speed does.
  wall_speed = std::max(wall_speed, tool_speed);
  const auto& d = scene.domain;
  const Vec3 g(scene.simulation.gravity.x, scene.simulation.gravity.y, scene.simulation.gravity.z);
  const Vec3 extent(d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z);
  const double fall = g.norm() > 0 ? std::sqrt(2.0 * g.norm() * extent.cwiseAbs().dot(g.cwiseAbs()) / g.norm()) : 0.0;
  // Two bodies can meet head-on, each at the largest speed seen.
  rep.velocity_scale = std::max(2.0 * v_max + fall + wall_speed, 1e-3);

  // The deepest overlap an impact at the velocity scale would reach, over the smaller radius
  // (elastic: Hertz's closed form, or v sqrt(m*/k_n) for the linear spring).
  double impact_overlap = 0;
  std::string impact_source;
  // Materials in a contact whose stiffness comes from Young's modulus: the Rayleigh time applies.
  std::vector<bool> e_based(nm, false);
  auto consider_candidates = [&](MaterialId a, MaterialId b, bool wall, const Smallest& sa, const Smallest& sb) {
    const PairParams& p = pairs(a, b);
    const double m_eff = wall ? sa.mass : 0.5 * sa.mass;  // two smallest spheres meet
    const double mb = wall ? 0.0 : sb.mass;
    const double me = wall ? m_eff : sa.mass * mb / (sa.mass + mb);
    const double ra = sa.radius, rb = wall ? 0.0 : sb.radius;
    const double r_eff = wall ? ra : ra * rb / (ra + rb);
    const double r_scale = wall ? ra : 2.0 * r_eff;
    const ContactSprings springs = contact_springs(p, me, r_eff, r_scale, rep.velocity_scale);
    const double contact_time = springs.contact_time;
    if (springs.from_modulus) e_based[a] = e_based[wall ? a : b] = true;
    double omega = std::sqrt(springs.kn / me);
    if (springs.tangential) omega = std::max(omega, springs.omega_tangential);
    const double z = p.get<contact::ViscousDamping>().damping_ratio;
    const double limit = 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
    const std::string who = std::string(wall ? "wall contact of material '" : "contact of materials '") +
                            scene.materials[a].name + (wall ? "" : "'-'" + scene.materials[b].name) +
                            (sa.clump || (!wall && sb.clump) ? "' (clump members, radius " : "' (smallest radius ") +
                            fmt(ra) + " m" +
                            (springs.speed_dependent ? ", impact speed " + fmt(rep.velocity_scale) + " m/s" : "") + ")";
    if (limit < rep.stability) {
      rep.stability = limit;
      rep.stability_source = "stability limit 2/omega of the " + who;
    }
    const double ratio = springs.impact_overlap / (wall ? ra : std::min(ra, rb));
    if (std::isfinite(ratio) && ratio > impact_overlap) {
      impact_overlap = ratio;
      impact_source = who;
    }
    rep.contact_time = std::min(rep.contact_time, contact_time);
  };
  auto consider_pair = [&](MaterialId a, MaterialId b, bool wall) {
    consider_candidates(a, b, wall, smallest[a], smallest[b]);
    for (const Smallest& ca : lightest[a]) consider_candidates(a, b, wall, ca, smallest[b]);
    if (wall) return;
    for (const Smallest& cb : lightest[b]) {
      consider_candidates(a, b, wall, smallest[a], cb);
      for (const Smallest& ca : lightest[a]) consider_candidates(a, b, wall, ca, cb);
    }
  };

  for (MaterialId a = 0; a < nm; ++a) {
    if (!smallest[a].present) continue;
    for (MaterialId b = a; b < nm; ++b) {
      if (!smallest[b].present) continue;
      consider_pair(a, b, false);
    }
    std::vector<bool> seen(nm, false);
    for (const auto& w : walls) {
      if (seen[w.material]) continue;
      seen[w.material] = true;
      consider_pair(a, w.material, true);
    }
    // Tools touch particles like walls do (a rigid body of infinite mass).
    for (const auto& t : scene.tools) {
      MaterialId m = 0;
      while (m < nm && scene.materials[m].name != t.material) ++m;
      if (m == nm || seen[m]) continue;
      seen[m] = true;
      consider_pair(a, m, true);
    }
  }
  for (MaterialId a = 0; a < nm; ++a) {
    if (!smallest[a].present || !e_based[a]) continue;
    const auto& m = scene.materials[a];
    const double G = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    const double tr = M_PI * smallest[a].radius * std::sqrt(m.density / G) /
                      (0.1631 * m.poisson_ratio + 0.8766);
    if (tr < rep.rayleigh) {
      rep.rayleigh = tr;
      rep.rayleigh_source = "Rayleigh time of material '" + m.name + "' at its smallest radius " +
                            fmt(smallest[a].radius) + " m";
    }
  }
  if (rep.rayleigh <= rep.stability) {
    rep.critical = rep.rayleigh;
    rep.critical_source = rep.rayleigh_source;
  } else {
    rep.critical = rep.stability;
    rep.critical_source = rep.stability_source;
  }
  if (!std::isfinite(rep.critical)) {
    rep.critical = 1.0;
    rep.critical_source = "no contacts possible";
  }

  const auto& ts = scene.simulation.time_step;
  rep.dt = ts.dt ? *ts.dt : ts.fraction_of_critical.value_or(0.2) * rep.critical;
  // Two ways a run can be stable and still wrong, said before it starts (docs/stability.md): a
  // contact resolved by fewer than 3 steps (at 0.9 and 1.0 of the critical step an elastic linear
  // impact rebounds with e = 0.45 and 2.6), and contacts so soft for the speeds that an impact
  // would go deeper than a quarter of the radius (a 10 m/s tool into 1e7 Pa grains: 0.55 R).
  if (std::isfinite(rep.contact_time) && rep.dt * 3.0 > rep.contact_time)
    std::fprintf(stderr,
                 "warning: %s: simulation.time_step: dt %s s resolves the shortest contact (%s s) in %.2g steps; "
                 "below 3 the restitution and the peak forces are wrong (docs/stability.md)\n",
                 scene.source.c_str(), fmt(rep.dt).c_str(), fmt(rep.contact_time).c_str(),
                 rep.contact_time / rep.dt);
  if (impact_overlap > 0.25)
    std::fprintf(stderr,
                 "warning: %s: an impact at the velocity scale %s m/s would overlap %s of the radius in the %s: "
                 "the contacts are too soft for these speeds (the run stops if an overlap exceeds "
                 "simulation.overlap_limit of the radius; docs/stability.md)\n",
                 scene.source.c_str(), fmt(rep.velocity_scale).c_str(), fmt(impact_overlap).c_str(),
                 impact_source.c_str());
  if (rep.dt > rep.critical) {
    const std::string msg = scene.source + ": simulation.time_step: dt " + fmt(rep.dt) +
                            " s is above the critical step " + fmt(rep.critical) + " s (" +
                            rep.critical_source + ")";
    if (!ts.allow_unstable)
      throw Error(msg + "; lower dt or use fraction_of_critical, or set "
                        "simulation.time_step.allow_unstable: true for a study");
    rep.unstable = true;
    std::fprintf(stderr, "warning: %s; running anyway (allow_unstable)\n", msg.c_str());
  }
  return rep;
}

}  // namespace soil_dem
