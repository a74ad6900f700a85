#include "soil_dem/labtest/footing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "soil_dem/labtest/element_test.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem::labtest {

namespace {

// Loosest random packings under gravity: no prepared bed is lighter, so the rate check made
// before preparation bounds the real one from above.
constexpr double kLoosePorosity3d = 0.45, kLoosePorosity2d = 0.25;
// The footing's sphero-radius, in mean grain diameters: small, so its corners are sharp on the
// scale of the grains, as Terzaghi's footing's are.
constexpr double kSpheroFraction = 0.1;
// Height of the footing's box over B: enough that no grain climbs onto it.
constexpr double kHeightFraction = 0.5;
// The measuring window for gamma keeps this many mean diameters off the walls, the floor and the
// mean surface (the packing is looser against them).
constexpr double kWindowMargin = 2.0;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

const Wall* find_face(const std::vector<Wall>& walls, const std::string& name) {
  for (const Wall& w : walls)
    if (w.name == name) return &w;
  return nullptr;
}

const Wall& face(const std::vector<Wall>& walls, const std::string& bin, const char* side) {
  const Wall* w = find_face(walls, bin + "." + side);
  if (!w) throw Error(std::string("labtest.bin: box wall '") + bin + "' has no face " + side);
  return *w;
}

// Closed box of the dilated width B and height h around the body origin at the middle of its
// base: the core is shrunk by the sphero-radius rs on every side. Outward normals.
tool::TriangleMesh footing_box(double b, double length, double h, double rs) {
  tool::TriangleMesh m;
  const double x[2] = {-0.5 * b + rs, 0.5 * b - rs};
  const double y[2] = {-0.5 * length, 0.5 * length};
  const double z[2] = {rs, h - rs};
  for (int iz = 0; iz < 2; ++iz)
    for (int iy = 0; iy < 2; ++iy)
      for (int ix = 0; ix < 2; ++ix) m.vertices.emplace_back(x[ix], y[iy], z[iz]);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 4, 2}, {2, 4, 6},
                 {1, 3, 5}, {3, 7, 5}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}};
  return m;
}

const scene::BoxWall& bin_box(const Simulation& sim, const std::string& bin) {
  for (const scene::WallConfig& w : sim.scene().walls)
    if (w.name == bin)
      if (const auto* b = std::get_if<scene::BoxWall>(&w.geometry)) return *b;
  throw Error("labtest.bin: no box wall '" + bin + "'");
}

MaterialId material_id(const Simulation& sim, const std::string& name) {
  const auto& mats = sim.scene().materials;
  for (std::size_t k = 0; k < mats.size(); ++k)
    if (mats[k].name == name) return static_cast<MaterialId>(k);
  throw Error("labtest.material: no material '" + name + "'");
}

// The mean surface: the top of the highest grain in each column two diameters wide.
double mean_surface(const ParticleState& ps, double x_min, double x_max, double d, const std::string& bin) {
  const int columns = std::max(1, static_cast<int>((x_max - x_min) / (2 * d)));
  std::vector<double> top(columns, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const int c = static_cast<int>((ps.position[i].x() - x_min) / (x_max - x_min) * columns);
    if (c >= 0 && c < columns) top[c] = std::max(top[c], ps.position[i].z() + ps.radius[i]);
  }
  double sum = 0;
  int filled = 0;
  for (double t : top)
    if (std::isfinite(t)) sum += t, ++filled;
  if (filled == 0) throw Error("labtest.bin: no grain lies in bin '" + bin + "'");
  return sum / filled;
}

// labtest.strike_off: a deposited bed's top is as rough as its grains, so a flat footing first
// rests on the one to five highest (measured: B = 6 d touched 1-5 grains up to s / B = 0.15) and
// its curve is a series of single-grain slips. Scraped level, it meets a row of grains at once.
// The grains whose centres lie above the level are removed; those left settle under gravity
// until their mean kinetic energy is a millionth of a grain's weight times its diameter (they
// were at rest: only the unloading's rebound is left), or for at most 50 sqrt(d / g).
void strike_off(Simulation& sim, const FootingConfig& f, FootingBed& bed) {
  ParticleState& ps = sim.mutable_particles();
  const double d = grain_stats(ps, false, 0).mean_diameter;
  const double x_min = face(sim.walls(), f.bin, "xmin").point.x();
  const double x_max = face(sim.walls(), f.bin, "xmax").point.x();
  const double level = mean_surface(ps, x_min, x_max, d, f.bin) - *f.strike_off * d;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i) || ps.position[i].z() <= level) continue;
    ps.flags[i] |= kRemoved;
    ps.refresh_inverse(i);
    ++bed.struck_off;
  }
  sim.particles_edited();
  bed.strike_level = level;
  const double g = sim.gravity().norm();
  const double t0 = sim.time(), t_max = 50 * std::sqrt(d / g);
  const long check = std::max(1L, std::lround(0.02 * std::sqrt(d / g) / sim.dt()));
  for (;;) {
    for (long k = 0; k < check; ++k) sim.step();
    double kinetic = 0, weight_d = 0;
    long moving = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!ps.moving(i)) continue;
      kinetic += 0.5 * ps.mass[i] * ps.velocity[i].squaredNorm();
      weight_d += ps.mass[i] * g * 2 * ps.radius[i];
      ++moving;
    }
    if (moving == 0 || kinetic < 1e-6 * weight_d || sim.time() - t0 >= t_max) break;
  }
  bed.strike_settle_time = sim.time() - t0;
}

FootingBed measure_bed(const Simulation& sim, const FootingConfig& f, double centre) {
  const auto& walls = sim.walls();
  const bool plane = sim.scene().simulation.plane_strain;
  FootingBed bed;
  bed.x_min = face(walls, f.bin, "xmin").point.x();
  bed.x_max = face(walls, f.bin, "xmax").point.x();
  bed.floor = face(walls, f.bin, "zmin").point.z();
  bed.grains = grain_stats(sim.particles(), false, 0);
  const double d = bed.grains.mean_diameter;
  // 3-D: the box's y extent, whichever walls hold the grains there (smooth sides may be another
  // wall's faces).
  const scene::BoxWall& box = bin_box(sim, f.bin);
  bed.thickness = plane ? d : box.max.y - box.min.y;
  bed.y_mid = plane ? 0.0 : 0.5 * (box.min.y + box.max.y);
  const ParticleState& ps = sim.particles();
  bed.surface = mean_surface(ps, bed.x_min, bed.x_max, d, f.bin);
  // The height at which the descending base, or one of its corners, first touches each grain:
  // the grain's top when its centre is under the base, lower beside it (the corner meets the
  // grain's flank; the sphero-radius rounds the corner inward, so no grain overlaps at the start).
  bed.contact_level = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const double r = ps.radius[i];
    const double beyond = std::abs(ps.position[i].x() - centre) - 0.5 * f.width;
    if (beyond >= r) continue;
    const double reach = beyond <= 0 ? r : std::sqrt(r * r - beyond * beyond);
    bed.contact_level = std::max(bed.contact_level, ps.position[i].z() + reach);
  }
  if (!std::isfinite(bed.contact_level)) throw Error("labtest.width: no grain lies under the footing");
  const double depth = bed.surface - bed.floor;
  if (depth < f.width)
    throw Error("labtest.width: the bed is " + fmt(depth) + " m deep (mean surface " + fmt(bed.surface) +
                " m over the floor of bin '" + f.bin + "' at " + fmt(bed.floor) +
                " m), less than the footing width B = " + fmt(f.width) +
                " m: the failure mechanism would reach the floor (give at least 1.5 B)");
  const double margin = kWindowMargin * d;
  const double wx0 = bed.x_min + margin, wx1 = bed.x_max - margin;
  const double wz0 = bed.floor + margin, wz1 = bed.surface - margin;
  double mass = 0, solid = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const Vec3& p = ps.position[i];
    if (p.x() < wx0 || p.x() > wx1 || p.z() < wz0 || p.z() > wz1) continue;
    const double r = ps.radius[i];
    mass += ps.mass[i];
    solid += plane ? M_PI * r * r * bed.thickness : 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double window = (wx1 - wx0) * (wz1 - wz0) * bed.thickness;
  bed.unit_weight = sim.gravity().norm() * mass / window;
  bed.porosity = 1 - solid / window;
  if (!(bed.unit_weight > 0)) throw Error("labtest.bin: the bed's unit weight is not positive (no grains in the window)");
  return bed;
}

struct RowSums {
  FootingRow sum;
  long n = 0;
  void add(const FootingRow& r) {
    sum.settlement += r.settlement;
    sum.force += r.force;
    sum.horizontal_force += r.horizontal_force;
    sum.time += r.time;
    ++n;
  }
};

}  // namespace

FootingRate footing_rate(const Simulation& sim, const LabtestConfig& cfg) {
  const FootingConfig& f = cfg.footing;
  const GrainStats g = grain_stats(sim.particles(), false, 0);
  const bool plane = sim.scene().simulation.plane_strain;
  const double n = plane ? kLoosePorosity2d : kLoosePorosity3d;
  // Plane strain: spheres of mass 4/3 pi rho r^3 in a layer one mean diameter thick weigh at
  // least 2/3 of discs of density rho (sum d^3 / sum d^2 >= the mean diameter).
  const double layer = plane ? 2.0 / 3.0 : 1.0;
  const double gravity = sim.gravity().norm();
  FootingRate r;
  r.inertial_number = inertial_number(f.speed / f.width, g.mean_diameter, g.density,
                                      layer * g.density * (1 - n) * gravity * f.width);
  r.froude = f.speed / std::sqrt(gravity * f.width);
  return r;
}

FootingRun run_footing(Simulation& sim, const LabtestConfig& cfg,
                       const std::function<void(const FootingRow&)>& on_row) {
  const FootingConfig& f = cfg.footing;
  FootingRun run;
  run.width = f.width;
  run.speed = f.speed;
  {
    const auto& walls = sim.walls();
    run.centre = 0.5 * (face(walls, f.bin, "xmin").point.x() + face(walls, f.bin, "xmax").point.x());
  }
  FootingBed struck;
  if (f.strike_off) strike_off(sim, f, struck);
  run.bed = measure_bed(sim, f, run.centre);
  run.bed.strike_level = struck.strike_level;
  run.bed.struck_off = struck.struck_off;
  run.bed.strike_settle_time = struck.strike_settle_time;
  const FootingBed& bed = run.bed;
  const double d = bed.grains.mean_diameter;
  const double gravity = sim.gravity().norm();
  run.inertial_number = inertial_number(f.speed / f.width, d, bed.grains.density, bed.unit_weight * f.width);
  run.froude = f.speed / std::sqrt(gravity * f.width);

  // A strip across the bed: in 3-D the footing spans the bin's y extent (the y faces hold the
  // ends, plane strain by walls); in plane strain any length covers the discs on y = 0.
  const double length = sim.scene().simulation.plane_strain ? 4 * d : bed.thickness;
  const double rs = kSpheroFraction * d;
  ToolBody body("footing", footing_box(f.width, length, kHeightFraction * f.width, rs), rs,
                material_id(sim, f.material));
  const double t0 = sim.time();
  const double z_start = bed.contact_level;
  const double yc = bed.y_mid, xc = run.centre, v = f.speed;
  const std::size_t tool = sim.add_tool(std::move(body), [=](double t) {
    ToolState s;
    s.T_world_body = Eigen::Isometry3d::Identity();
    s.T_world_body.translation() = Vec3(xc, yc, z_start - v * std::max(0.0, t - t0));
    s.v_world = Vec3(0, 0, -v);
    return s;
  });
  // The neighbour list's tool candidates are gathered at a rebuild: one now, with the footing in.
  sim.particles_edited();
  // The approach: the highest grain may be a rattler that rolls aside, or one still hopping
  // after the deposition, so the settlement counts from the first contact, not from the level
  // measured. The state of the step before it is s = 0, with no load.
  const double dt = sim.dt();
  bool stepped = false;
  for (;;) {
    // The grain that sets the level may already touch, at zero overlap and without load.
    if (!sim.tools()[tool].contacts.empty()) break;
    if (z_start - sim.tools()[tool].state().T_world_body.translation().z() > f.max_settlement * f.width)
      throw Error("labtest.width: the footing touched no grain within " + fmt(f.max_settlement * f.width) +
                  " m (max_settlement) below the top of the highest grain under it");
    sim.step();
    ++run.steps;
    stepped = true;
  }
  const double z_first = sim.tools()[tool].state().T_world_body.translation().z() + (stepped ? v * dt : 0.0);
  const double t_first = sim.time() - (stepped ? dt : 0.0);
  run.approach = z_start - z_first;
  run.base_level = z_first;

  // Grid of the displacement field, over the bin and the bed's depth.
  DisplacementField grid;
  grid.cell = f.grid_cell > 0 ? f.grid_cell : 2 * d;
  grid.x0 = bed.x_min;
  grid.z0 = bed.floor;
  grid.nx = std::max(1, static_cast<int>(std::ceil((bed.x_max - bed.x_min) / grid.cell)));
  grid.nz = std::max(1, static_cast<int>(std::ceil((bed.contact_level - bed.floor) / grid.cell)));
  const ParticleState& ps = sim.particles();
  const std::vector<Vec3> start = ps.position;
  std::vector<int> cell_of(ps.size(), -1);
  grid.count.assign(static_cast<std::size_t>(grid.nx) * grid.nz, 0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const int cx = static_cast<int>(std::floor((start[i].x() - grid.x0) / grid.cell));
    const int cz = static_cast<int>(std::floor((start[i].z() - grid.z0) / grid.cell));
    if (cx < 0 || cx >= grid.nx || cz < 0 || cz >= grid.nz) continue;
    cell_of[i] = cz * grid.nx + cx;
    ++grid.count[cell_of[i]];
  }
  auto field_now = [&] {
    DisplacementField g = grid;
    g.ux.assign(g.count.size(), 0.0);
    g.uz.assign(g.count.size(), 0.0);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (cell_of[i] < 0 || !ps.active(i)) continue;
      const Vec3 u = ps.position[i] - start[i];
      g.ux[cell_of[i]] += u.x();
      g.uz[cell_of[i]] += u.z();
    }
    for (std::size_t c = 0; c < g.count.size(); ++c)
      if (g.count[c] > 0) g.ux[c] /= g.count[c], g.uz[c] /= g.count[c];
    return g;
  };

  const double area = f.width * bed.thickness;
  auto finish = [&](FootingRow r) {
    r.relative_settlement = r.settlement / f.width;
    r.pressure = r.force / area;
    r.normalised = r.pressure / (bed.unit_weight * f.width);
    run.rows.push_back(r);
    run.fields.push_back(field_now());
    if (on_row) on_row(r);
  };
  auto now = [&] {
    FootingRow r;
    const ToolBody& t = sim.tools()[tool];
    r.settlement = z_first - t.state().T_world_body.translation().z();
    r.force = t.force_world.z();
    r.horizontal_force = t.force_world.x();
    r.time = sim.time() - t_first;
    return r;
  };
  finish(FootingRow{});

  RowSums acc;
  double last = 0;
  const double end = f.max_settlement * f.width;
  for (;;) {
    sim.step();
    ++run.steps;
    const FootingRow r = now();
    acc.add(r);
    const bool done = r.settlement >= end - 1e-12 * f.width;
    if (done || r.settlement / f.width - last >= f.record_interval - 1e-12) {
      FootingRow m = acc.sum;
      const double k = 1.0 / static_cast<double>(acc.n);
      m.settlement *= k;
      m.force *= k;
      m.horizontal_force *= k;
      m.time *= k;
      finish(m);
      acc = RowSums{};
      last = r.settlement / f.width;
    }
    if (done) break;
  }
  return run;
}

}  // namespace soil_dem::labtest
