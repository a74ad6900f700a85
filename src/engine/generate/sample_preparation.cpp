#include "soil_dem/generate/sample_preparation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/generate/particle_generation.h"

namespace soil_dem {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

GradingStats grading_stats(const std::vector<std::pair<double, double>>& dw) {
  GradingStats g;
  double w = 0, m1 = 0;
  for (const auto& [d, k] : dw) {
    w += k;
    m1 += k * d;
  }
  if (w <= 0) return g;
  m1 /= w;
  double m2 = 0, m3 = 0;
  for (const auto& [d, k] : dw) {
    const double x = d - m1;
    m2 += k * x * x;
    m3 += k * x * x * x;
  }
  m2 /= w;
  m3 /= w;
  g.count = w;
  g.mean_diameter = m1;
  g.delta = m1 > 0 ? std::sqrt(m2) / m1 : 0.0;
  g.skewness = m2 > 0 ? m3 / std::pow(m2, 1.5) : 0.0;
  return g;
}

std::vector<std::pair<double, double>> scene_diameters(const scene::SceneConfig& scene) {
  std::vector<std::pair<double, double>> out;
  Rng rng(scene.simulation.seed);
  for (const auto& source : scene.particles) {
    if (const auto* ex = std::get_if<scene::ExplicitParticles>(&source)) {
      for (const auto& s : ex->spheres) out.emplace_back(2 * s.radius, 1.0);
    } else if (const auto* lat = std::get_if<scene::LatticeParticles>(&source)) {
      double n = 1;
      for (int a = 0; a < 3; ++a) {
        const double ext = a == 0 ? lat->region.max.x - lat->region.min.x
                           : a == 1 ? lat->region.max.y - lat->region.min.y
                                    : lat->region.max.z - lat->region.min.z;
        n *= lat->counts ? (*lat->counts)[a] : std::max(0.0, std::floor(ext / lat->spacing));
      }
      out.emplace_back(2 * lat->radius, n);
    } else if (const auto* rnd = std::get_if<scene::RandomParticles>(&source)) {
      // The shape of the distribution is what matters: a fixed sample stands for the source.
      const int samples = 20000;
      for (int k = 0; k < samples; ++k) out.emplace_back(sample_diameter(rnd->grading, rng), 1.0);
    }
  }
  return out;
}

PorosityBounds reachable_porosity(const GradingStats& g, bool plane) {
  PorosityBounds b;
  if (plane) {
    b.min = 0.14;
    b.max = 0.25;
    b.reason_min = "below the random close packing porosity of polydisperse disks (about 0.14-0.16)";
    b.reason_max = "above the loosest stable random packing of frictional disks (about 0.25)";
    return b;
  }
  const double phi_rcp = 0.634 + 0.0658 * g.delta + 0.0857 * g.skewness * g.delta * g.delta;
  b.min = 1.0 - phi_rcp;
  b.max = 1.0 - 0.555;
  b.reason_min = "below the random close packing porosity " + fmt(b.min) +
                 " of this grading (Desmond & Weeks 2014: phi_rcp = 0.634 + 0.0658 delta + 0.0857 S delta^2"
                 " with polydispersity delta = " + fmt(g.delta) + ", skewness S = " + fmt(g.skewness) + ")";
  b.reason_max = "above the random loose packing porosity 0.445 (phi_rlp = 0.555, Onoda & Liniger 1990), the "
                 "loosest random packing that holds under gravity";
  return b;
}

std::vector<double> clump_solid_shares(const Simulation& sim) {
  const ParticleState& p = sim.particles();
  const ClumpState& c = sim.clumps();
  const bool plane = sim.scene().simulation.plane_strain;
  std::vector<double> share(p.size(), 1.0);
  std::vector<ClumpSphere> disks;
  for (std::size_t b = 0; b < c.size(); ++b) {
    double members = 0, solid = 0;
    if (plane) {  // areas in the plane: the union of the member disks, by quadtree
      disks.clear();
      for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
        const double r = p.radius[c.member[k]];
        members += M_PI * r * r;
        disks.push_back({c.member_offset[k], r});  // body frame: x-z is the plane
      }
      solid = union_area_xz(disks);
    } else {
      for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
        members += 4.0 / 3.0 * M_PI * std::pow(p.radius[c.member[k]], 3);
      solid = c.mass[b] / sim.scene().materials[p.material[c.member[c.member_start[b]]]].density;
    }
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
      share[c.member[k]] = members > 0 ? solid / members : 1.0;
  }
  return share;
}

double porosity_in_box(const ParticleState& p, const Vec3& lo, const Vec3& hi, bool plane,
                       const std::vector<double>* solid_share) {
  // Spheres wholly inside count fully; spheres cut by the box count the fraction of a 24^3
  // (disks: 48^2) midpoint grid over their bounding cube that is inside both (error ~1e-3 of a
  // grain's volume, far below a grain per box).
  const int g = plane ? 48 : 24;
  double solid = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    const Vec3& x = p.position[i];
    const double r = p.radius[i];
    const double full = (plane ? M_PI * r * r : 4.0 / 3.0 * M_PI * r * r * r) * (solid_share ? (*solid_share)[i] : 1.0);
    bool inside = true, outside = false;
    for (int a = 0; a < 3; ++a) {
      if (plane && a == 1) continue;
      inside = inside && x[a] - r >= lo[a] && x[a] + r <= hi[a];
      outside = outside || x[a] + r <= lo[a] || x[a] - r >= hi[a];
    }
    if (outside) continue;
    if (inside) {
      solid += full;
      continue;
    }
    long in = 0, total = 0;
    const double h = 2 * r / g;
    for (int a = 0; a < g; ++a) {
      const double px = x.x() - r + (a + 0.5) * h;
      for (int c = 0; c < g; ++c) {
        const double pz = x.z() - r + (c + 0.5) * h;
        for (int b = 0; b < (plane ? 1 : g); ++b) {
          const double py = plane ? x.y() : x.y() - r + (b + 0.5) * h;
          const Vec3 q(px, py, pz);
          if ((q - x).squaredNorm() >= r * r) continue;
          ++total;
          if (q.x() >= lo.x() && q.x() <= hi.x() && q.z() >= lo.z() && q.z() <= hi.z() &&
              (plane || (q.y() >= lo.y() && q.y() <= hi.y())))
            ++in;
        }
      }
    }
    solid += total > 0 ? full * static_cast<double>(in) / total : 0.0;
  }
  const double size = plane ? (hi.x() - lo.x()) * (hi.z() - lo.z())
                            : (hi.x() - lo.x()) * (hi.y() - lo.y()) * (hi.z() - lo.z());
  return 1.0 - solid / size;
}

std::pair<Vec3, Vec3> default_measurement_box(const ParticleState& p, bool plane) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double d_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    lo = lo.cwiseMin(p.position[i]);
    hi = hi.cwiseMax(p.position[i]);
    d_max = std::max(d_max, 2 * p.radius[i]);
  }
  Vec3 margin = Vec3::Constant(2 * d_max);
  if (plane) margin.y() = 0;
  lo += margin;
  hi -= margin;
  if (plane) {
    lo.y() = -1;
    hi.y() = 1;
  }
  return {lo, hi};
}

namespace {

// Scales every moving sphere's radius by s, with its mass and inertia (same density); clumps as
// bodies (their members carry the body's mass and largest moment for the contacts).
void scale_radii(ParticleState& p, ClumpState& c, double s) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.moving(i)) continue;
    p.radius[i] *= s;
    p.mass[i] *= s * s * s;
    p.refresh_inverse(i);
  }
  const double s5 = s * s * s * s * s;
  for (std::size_t b = 0; b < c.size(); ++b) {
    c.mass[b] *= s * s * s;
    c.inertia[b] *= s5;
    c.angular_momentum[b] *= s5;  // same spin
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      c.member_offset[k] *= s;
      const ParticleIndex i = c.member[k];
      p.mass[i] = c.mass[b];
      p.inv_mass[i] = 1.0 / c.mass[b];
      p.inv_inertia[i] = 1.0 / c.inertia[b].maxCoeff();
    }
  }
}

std::pair<Vec3, Vec3> region_of(const scene::RadiusExpansionConfig& cfg, const ParticleState& p, bool plane) {
  if (cfg.region) {
    Vec3 lo(cfg.region->min.x, cfg.region->min.y, cfg.region->min.z);
    Vec3 hi(cfg.region->max.x, cfg.region->max.y, cfg.region->max.z);
    return {lo, hi};
  }
  return default_measurement_box(p, plane);
}

}  // namespace

PreparationReport prepare_sample(Simulation& sim, const scene::RadiusExpansionConfig& cfg,
                                 const scene::DepositionConfig& settle) {
  const std::string where = sim.scene().source + ": preparation.radius_expansion";
  const bool plane = sim.scene().simulation.plane_strain;
  const std::vector<double> shares = clump_solid_shares(sim);
  const std::vector<double>* share = sim.clumps().size() > 0 ? &shares : nullptr;
  ParticleState& p = sim.mutable_particles();
  PreparationReport rep;
  const auto [lo, hi] = region_of(cfg, p, plane);
  if ((hi - lo).x() <= 0 || (hi - lo).z() <= 0 || (!plane && (hi - lo).y() <= 0))
    throw Error(where + ": the measurement region is empty (the sample is too small for a margin of two "
                        "diameters from its edges; give region: {min, max})");
  rep.region_min = lo;
  rep.region_max = hi;
  rep.initial_porosity = porosity_in_box(p, lo, hi, plane, share);

  // The expansion runs without gravity and with the friction capped; Cundall damping takes the
  // kinetic energy the growth injects out quickly. The scene's values return for the settle.
  PhaseOverrides expansion = sim.phase().overrides();
  expansion.friction_cap = cfg.friction;
  expansion.gravity = Vec3::Zero();
  expansion.global_damping = std::max(sim.phase().global_damping(), 0.3);
  std::optional<ScopedPhase> phase(std::in_place, sim, expansion);

  // Expansion: a radius change towards the target, capped per stage, then a relaxation. The
  // change follows from the solid fraction: (1 - n) scales as s^3 (s^2 for disks).
  const double t0 = sim.time();
  const double power = plane ? 0.5 : 1.0 / 3.0;
  double n = rep.initial_porosity;
  PhaseProgress start;
  start.phase = "radius expansion";
  start.max_time = cfg.max_time;
  sim.report_progress(start);
  while (sim.time() - t0 < cfg.max_time) {
    if (std::abs(n - cfg.target_porosity) <= 0.25 * cfg.tolerance) break;
    double s = std::pow((1.0 - cfg.target_porosity) / (1.0 - n), power);
    s = std::clamp(s, 1.0 - cfg.growth_per_stage, 1.0 + cfg.growth_per_stage);
    scale_radii(p, sim.mutable_clumps(), s);
    rep.radius_scale *= s;
    sim.particles_edited();
    for (long k = 0; k < cfg.stage_steps; ++k) sim.step();
    n = porosity_in_box(p, lo, hi, plane, share);
    ++rep.stages;
    PhaseProgress pr;
    pr.phase = "radius expansion";
    pr.simulated = sim.time() - t0;
    pr.max_time = cfg.max_time;
    pr.stage = rep.stages;
    sim.report_progress(pr);
  }
  rep.expansion_time = sim.time() - t0;
  rep.expanded_porosity = n;

  phase.reset();
  sim.particles_edited();
  rep.settle_time = sim.deposit(settle, "settle");
  rep.final_porosity = porosity_in_box(p, lo, hi, plane, share);
  if (std::abs(rep.final_porosity - cfg.target_porosity) > cfg.tolerance)
    throw Error(where + ".target_porosity: the prepared sample holds porosity " + fmt(rep.final_porosity) +
                " after the settle (" + fmt(rep.expanded_porosity) + " at the end of the expansion: " +
                std::to_string(rep.stages) + " stages in " + fmt(rep.expansion_time) + " s of max_time " +
                fmt(cfg.max_time) + " s), more than the tolerance " + fmt(cfg.tolerance) + " from the target " +
                fmt(cfg.target_porosity) + ": raise max_time or growth_per_stage, or the tolerance");
  return rep;
}

}  // namespace soil_dem
