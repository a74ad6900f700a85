// Critical time step: the Rayleigh time of the smallest sphere of each material (the convention
// of Hertz-based codes) and the stability limit 2/omega of the stiffest contact mode, with omega
// from the normal spring and from the tangential spring acting through rotation (3.5 k_t / m*).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "soil_dem/core/simulation.h"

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
};

}  // namespace

TimeStepReport compute_time_step(const scene::SceneConfig& scene, const ParticleState& state,
                                 const PairTable& pairs, const std::vector<Wall>& walls, double tool_speed) {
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
  double wall_speed = 0;
  for (const auto& w : walls) {
    if (const auto* v = std::get_if<scene::VelocityMotion>(&w.motion))
      wall_speed = std::max(wall_speed, std::sqrt(v->velocity.x * v->velocity.x +
                                                  v->velocity.y * v->velocity.y +
                                                  v->velocity.z * v->velocity.z));
    if (const auto* s = std::get_if<scene::ServoMotion>(&w.motion))
      wall_speed = std::max(wall_speed, s->max_speed);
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

  auto consider_pair = [&](MaterialId a, MaterialId b, bool wall) {
    const PairParams& p = pairs(a, b);
    const Smallest& sa = smallest[a];
    const double m_eff = wall ? sa.mass : 0.5 * sa.mass;  // two smallest spheres meet
    const Smallest& sb = smallest[b];
    const double mb = wall ? 0.0 : sb.mass;
    const double me = wall ? m_eff : sa.mass * mb / (sa.mass + mb);
    const double ra = sa.radius, rb = wall ? 0.0 : sb.radius;
    const double r_eff = wall ? ra : ra * rb / (ra + rb);
    double kn, kt, contact_time;
    if (p.law == scene::NormalLaw::hertz) {
      const double v = rep.velocity_scale;
      const double delta =
          std::pow(15.0 * me * v * v / (16.0 * p.e_star * std::sqrt(r_eff)), 0.4);
      kn = 2.0 * p.e_star * std::sqrt(r_eff * delta);
      kt = 8.0 * p.g_star * std::sqrt(r_eff * delta);
      contact_time = 2.94 * delta / v;
    } else {
      const double r_scale = wall ? ra : 2.0 * r_eff;
      kn = p.kn_const + p.kn_per_radius * r_scale;
      kt = p.kt_const + p.kt_per_radius * r_scale;
      const double z = p.damping_ratio;
      contact_time = M_PI / (std::sqrt(kn / me) * std::sqrt(std::max(1e-12, 1.0 - z * z)));
    }
    // Luding's unloading branch is the stiffest mode of a cohesive contact.
    if (p.cohesion == scene::CohesionModel::luding) kn = std::max(kn, p.luding_k2_max);
    double omega = std::sqrt(kn / me);
    if (p.friction > 0) omega = std::max(omega, std::sqrt(3.5 * kt / me));
    const double z = p.damping_ratio;
    const double limit = 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
    const std::string who = std::string(wall ? "wall contact of material '" : "contact of materials '") +
                            scene.materials[a].name + (wall ? "" : "'-'" + scene.materials[b].name) +
                            "' (smallest radius " + fmt(ra) + " m" +
                            (p.law == scene::NormalLaw::hertz ? ", impact speed " + fmt(rep.velocity_scale) + " m/s" : "") + ")";
    if (limit < rep.stability) {
      rep.stability = limit;
      rep.stability_source = "stability limit 2/omega of the " + who;
    }
    rep.contact_time = std::min(rep.contact_time, contact_time);
  };

  std::vector<bool> e_based(nm, false);
  for (MaterialId a = 0; a < nm; ++a) {
    if (!smallest[a].present) continue;
    for (MaterialId b = a; b < nm; ++b) {
      if (!smallest[b].present) continue;
      consider_pair(a, b, false);
      if (pairs(a, b).law != scene::NormalLaw::linear) e_based[a] = e_based[b] = true;
    }
    std::vector<bool> seen(nm, false);
    for (const auto& w : walls) {
      if (seen[w.material]) continue;
      seen[w.material] = true;
      consider_pair(a, w.material, true);
      if (pairs(a, w.material).law != scene::NormalLaw::linear) e_based[a] = true;
    }
    // Tools touch particles like walls do (a rigid body of infinite mass).
    for (const auto& t : scene.tools) {
      MaterialId m = 0;
      while (m < nm && scene.materials[m].name != t.material) ++m;
      if (m == nm || seen[m]) continue;
      seen[m] = true;
      consider_pair(a, m, true);
      if (pairs(a, m).law != scene::NormalLaw::linear) e_based[a] = true;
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
