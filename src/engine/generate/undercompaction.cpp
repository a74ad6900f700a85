// Undercompaction in layers (Jiang et al. 2003 with one void ratio and a slow decompression, as
// "Shallow foundation" n.d. (docs/references.md) prepares its samples). The piston is one of the
// scene's plane walls, driven through a wall controller; the layers not yet placed are parked as
// removed particles, so no other part of the engine sees them until they are dropped in.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <memory>
#include <numeric>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/sample_preparation.h"
#include "soil_dem/geometry/wall.h"

namespace soil_dem {

namespace {

// What the piston controller does in the coming step.
struct PistonDrive {
  enum class Mode { hold, jump, compress, rise };
  Mode mode = Mode::hold;
  double target = 0;  // m, height to jump or compress to
  double speed = 0;   // m/s
  double dt = 0;      // s
};

// Clears the piston's controller however the preparation ends, so that the run proper sees the
// wall's own motion law.
struct ControllerGuard {
  Simulation& sim;
  std::size_t wall;
  ~ControllerGuard() { sim.set_wall_controller(wall, nullptr); }
};

bool along(const Vec3& n, int axis, double sign) { return n[axis] * sign > 1.0 - 1e-9; }

std::string fmt4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

UndercompactionReport prepare_undercompaction(Simulation& sim, const scene::UndercompactionConfig& cfg,
                                              const scene::DepositionConfig& settle) {
  const std::string where = sim.scene().source + ": preparation.undercompaction";
  if (sim.clumps().size() > 0) throw Error(where + ": undercompaction of clumps is not supported");
  const bool plane = sim.scene().simulation.plane_strain;
  const Vec3 g = sim.gravity();
  if (!(g.z() < 0) || g.x() != 0 || g.y() != 0)
    throw Error(where + ": the layers are stacked along z: gravity must point along -z");

  // The box: floor, side walls and piston from the scene's plane walls.
  const std::vector<Wall>& walls = sim.walls();
  double floor = -1e300, lo[2] = {-1e300, -1e300}, hi[2] = {1e300, 1e300};
  std::size_t piston = walls.size();
  std::size_t facing_down = 0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (wall.kind != WallKind::plane) continue;
    if (along(wall.normal, 2, 1)) floor = std::max(floor, wall.point.z());
    for (int a = 0; a < 2; ++a) {
      if (along(wall.normal, a, 1)) lo[a] = std::max(lo[a], wall.point[a]);
      if (along(wall.normal, a, -1)) hi[a] = std::min(hi[a], wall.point[a]);
    }
    if (along(wall.normal, 2, -1)) {
      ++facing_down;
      if (cfg.piston.empty() || wall.name == cfg.piston) piston = w;
    }
  }
  std::string names;
  for (const Wall& wall : walls) names += (names.empty() ? "" : ", ") + wall.name;
  if (!cfg.piston.empty() && piston == walls.size())
    throw Error(where + ".piston: no plane wall named '" + cfg.piston + "' with its normal along -z (walls: " +
                names + ")");
  if (cfg.piston.empty() && facing_down != 1)
    throw Error(where + ".piston: " + std::to_string(facing_down) +
                " plane walls face down (normal -z); the piston must be exactly one of them (name it; walls: " +
                names + ")");
  if (floor < -1e299 || lo[0] < -1e299 || hi[0] > 1e299 || (!plane && (lo[1] < -1e299 || hi[1] > 1e299)))
    throw Error(where + ": needs a box of plane walls: a floor (normal +z) and side walls (normals +-x" +
                std::string(plane ? "" : ", +-y") + ")");
  const double area = plane ? hi[0] - lo[0] : (hi[0] - lo[0]) * (hi[1] - lo[1]);
  const double park = walls[piston].point.z();

  ParticleState& p = sim.mutable_particles();
  auto volume = [&](std::size_t i) {
    const double r = p.radius[i];
    return plane ? M_PI * r * r : 4.0 / 3.0 * M_PI * r * r * r;
  };
  std::vector<std::size_t> order;
  double solid = 0, d_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.moving(i)) continue;
    order.push_back(i);
    solid += volume(i);
    d_max = std::max(d_max, 2 * p.radius[i]);
    if (p.position[i].z() + p.radius[i] > park)
      throw Error(where + ".piston: particle " + std::to_string(p.id[i]) + " lies above the piston '" +
                  walls[piston].name + "' (z = " + std::to_string(park) + " m)");
  }
  if (order.empty()) throw Error(where + ": the scene has no moving particles");
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p.position[a].z() != p.position[b].z() ? p.position[a].z() < p.position[b].z() : p.id[a] < p.id[b];
  });

  // Layers of equal solid volume, by height: each grain goes to the layer holding its volume's
  // midpoint.
  const long n_layers = cfg.layers;
  std::vector<std::vector<std::size_t>> layer(n_layers);
  {
    double before = 0;
    const double share = solid / static_cast<double>(n_layers);
    for (std::size_t i : order) {
      const double v = volume(i);
      const long k = std::min(n_layers - 1, static_cast<long>((before + 0.5 * v) / share));
      layer[k].push_back(i);
      before += v;
    }
  }
  for (long k = 0; k < n_layers; ++k)
    if (layer[k].empty())
      throw Error(where + ".layers: " + std::to_string(n_layers) + " layers for " + std::to_string(order.size()) +
                  " particles leave layer " + std::to_string(k + 1) + " empty");

  for (long k = 1; k < n_layers; ++k)
    for (std::size_t i : layer[k]) {
      p.flags[i] |= kRemoved;
      p.refresh_inverse(i);
    }
  sim.particles_edited();

  auto drive = std::make_shared<PistonDrive>();
  drive->dt = sim.dt();
  sim.set_wall_controller(piston, [drive](const Wall& wall, double) -> Vec3 {
    const double z = wall.point.z();
    switch (drive->mode) {
      case PistonDrive::Mode::jump:
        // One step to an empty place: nothing touches the piston before or after.
        drive->mode = PistonDrive::Mode::hold;
        return Vec3(0, 0, (drive->target - z) / drive->dt);
      case PistonDrive::Mode::compress:
        return Vec3(0, 0, -std::min(drive->speed, std::max(0.0, z - drive->target) / drive->dt));
      case PistonDrive::Mode::rise: return Vec3(0, 0, drive->speed);
      case PistonDrive::Mode::hold: break;
    }
    return Vec3::Zero();
  });
  ControllerGuard guard{sim, piston};
  auto piston_z = [&] { return sim.walls()[piston].point.z(); };
  auto jump_to = [&](double z) {
    if (z == piston_z()) return;
    drive->mode = PistonDrive::Mode::jump;
    drive->target = z;
    sim.step();
  };

  // Porosity of a horizontal band, away from the side walls by two largest diameters.
  const double margin = 2 * d_max;
  auto band_porosity = [&](double z0, double z1) {
    Vec3 a(lo[0] + margin, plane ? -1.0 : lo[1] + margin, z0);
    Vec3 b(hi[0] - margin, plane ? 1.0 : hi[1] - margin, z1);
    return porosity_in_box(p, a, b, plane);
  };

  UndercompactionReport rep;
  const double t0 = sim.time();
  const double gap = 0.1 * d_max;
  const double eps = 1e-9 * d_max;
  double solid_so_far = 0, previous_target = floor;
  for (long k = 0; k < n_layers; ++k) {
    UndercompactionLayer L;
    L.particles = static_cast<long>(layer[k].size());
    jump_to(park);
    // The first layer is active from the start: only the layers below count.
    std::vector<char> in_layer(p.size(), 0);
    for (std::size_t i : layer[k]) in_layer[i] = 1;
    double top_below = floor;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.moving(i) && !in_layer[i]) top_below = std::max(top_below, p.position[i].z() + p.radius[i]);
    double bottom = 1e300;
    for (std::size_t i : layer[k]) bottom = std::min(bottom, p.position[i].z() - p.radius[i]);
    const double shift = bottom - (top_below + gap);
    double top = -1e300;
    for (std::size_t i : layer[k]) {
      p.flags[i] &= static_cast<std::uint8_t>(~kRemoved);
      p.refresh_inverse(i);
      p.position[i].z() -= shift;
      p.velocity[i].setZero();
      p.angular_velocity[i].setZero();
      top = std::max(top, p.position[i].z() + p.radius[i]);
      solid_so_far += volume(i);
    }
    if (top + gap > park)
      throw Error(where + ": layer " + std::to_string(k + 1) + " does not fit below the piston '" +
                  walls[piston].name + "' (its loose top would be at z = " + std::to_string(top + gap) +
                  " m, the piston is at " + std::to_string(park) +
                  " m): generate the particles denser, or use more layers or a higher piston");
    sim.particles_edited();
    L.loose_top = top;
    L.target_top = floor + solid_so_far / ((1.0 - cfg.target_porosity) * area);

    // Compress from just above the loose layer down to the target height.
    jump_to(std::max(top + gap, L.target_top));
    drive->mode = PistonDrive::Mode::compress;
    drive->target = L.target_top;
    drive->speed = cfg.piston_speed;
    const double tc = sim.time();
    const long max_steps = static_cast<long>(2 * (piston_z() - L.target_top) / cfg.piston_speed / sim.dt()) + 100;
    const std::string phase = "undercompaction layer " + std::to_string(k + 1) + "/" + std::to_string(n_layers);
    auto report = [&](double ke) {
      PhaseProgress pr;
      pr.phase = phase;
      pr.simulated = sim.time() - t0;
      pr.kinetic_energy = ke;
      pr.kinetic_threshold = std::isnan(ke) ? NAN : settle.kinetic_energy_per_particle;
      sim.report_progress(pr);
    };
    report(NAN);
    for (long s = 0; piston_z() > L.target_top + eps; ++s) {
      if (s > max_steps) throw Error(where + ": the piston did not reach its stroke (internal error)");
      sim.step();
      if (s % 1000 == 999) report(NAN);
    }
    L.compression_time = sim.time() - tc;

    // Hold the stroke until the layer is at rest (the deposition criterion): grains that ran
    // ahead of the piston come back against it instead of leaving it and the layer below loaded.
    drive->mode = PistonDrive::Mode::hold;
    const double th = sim.time();
    while (sim.time() - th < settle.max_time) {
      sim.run_until(sim.time() + settle.check_interval);
      long moving = 0;
      for (std::size_t i = 0; i < p.size(); ++i) moving += p.moving(i) ? 1 : 0;
      const double ke = sim.energies().kinetic() / static_cast<double>(moving);
      if (ke < settle.kinetic_energy_per_particle) break;
      report(ke);
    }
    L.hold_time = sim.time() - th;

    // Slow withdrawal until the layer no longer pushes on the piston; one largest diameter of
    // travel is far more than the elastic rebound of a layer.
    drive->mode = PistonDrive::Mode::rise;
    drive->speed = cfg.decompression_speed;
    const double td = sim.time();
    do {
      sim.step();
    } while (sim.walls()[piston].normal_load() > 0 && piston_z() < L.target_top + d_max);
    drive->mode = PistonDrive::Mode::hold;
    L.decompression_time = sim.time() - td;
    L.band_min = std::max(previous_target, floor + margin);
    L.band_max = L.target_top;
    L.placed_porosity = L.band_max > L.band_min ? band_porosity(L.band_min, L.band_max) : NAN;
    previous_target = L.target_top;
    rep.layers.push_back(L);
  }
  jump_to(park);
  rep.preparation_time = sim.time() - t0;
  sim.set_wall_controller(piston, nullptr);
  rep.settle_time = sim.deposit(settle, "settle");

  const auto [box_lo, box_hi] = default_measurement_box(p, plane);
  rep.region_min = box_lo;
  rep.region_max = box_hi;
  rep.final_porosity = porosity_in_box(p, box_lo, box_hi, plane);
  rep.bulk_porosity = porosity_in_box(p, Vec3(lo[0], plane ? -1.0 : lo[1], floor),
                                      Vec3(hi[0], plane ? 1.0 : hi[1], box_hi.z()), plane);
  double n_min = 1e300, n_max = -1e300;
  for (auto& L : rep.layers) {
    L.band_min = std::max(L.band_min, box_lo.z());
    L.band_max = std::min(L.band_max, box_hi.z());
    L.final_porosity = L.band_max > L.band_min ? band_porosity(L.band_min, L.band_max) : NAN;
    if (std::isnan(L.final_porosity)) continue;
    n_min = std::min(n_min, L.final_porosity);
    n_max = std::max(n_max, L.final_porosity);
  }
  rep.layer_spread = n_max >= n_min ? n_max - n_min : 0.0;
  if (std::abs(rep.final_porosity - cfg.target_porosity) > cfg.tolerance)
    throw Error(where + ".target_porosity: the prepared sample holds porosity " + fmt4(rep.final_porosity) +
                " in the measurement box, " + fmt4(std::abs(rep.final_porosity - cfg.target_porosity)) +
                " from the target " + fmt4(cfg.target_porosity) + " (tolerance " + fmt4(cfg.tolerance) +
                "). " +
                (rep.final_porosity < cfg.target_porosity
                     ? "The layers packed denser than their strokes under gravity: a target looser than the "
                       "grading deposits with this friction is not held (docs/particle-models.md)."
                     : "The strokes did not compact the layers enough: raise piston_speed or the number of "
                       "layers."));
  return rep;
}

}  // namespace soil_dem
