#include "soil_dem/generate/particle_generation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include <Eigen/Geometry>

#include "soil_dem/generate/clump_template.h"
#include "soil_dem/neighbor/spatial_order.h"

namespace soil_dem {

namespace {

Vec3 to_vec(const scene::Vec3Config& v) { return Vec3(v.x, v.y, v.z); }

double sphere_volume(double d) { return M_PI / 6.0 * d * d * d; }

// Sparse hash grid for overlap checks during insertion.
class InsertionGrid {
 public:
  explicit InsertionGrid(double cell) : cell_(cell) {}
  void add(const Vec3& x, double r) {
    centres_.push_back(x);
    radii_.push_back(r);
    cells_[key(cell_of(x))].push_back(centres_.size() - 1);
  }
  bool overlaps(const Vec3& x, double r) const {
    const auto c = cell_of(x);
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (std::size_t k : it->second) {
            const double s = r + radii_[k];
            if ((centres_[k] - x).squaredNorm() < s * s) return true;
          }
        }
    return false;
  }

 private:
  std::array<long, 3> cell_of(const Vec3& x) const {
    return {static_cast<long>(std::floor(x.x() / cell_)), static_cast<long>(std::floor(x.y() / cell_)),
            static_cast<long>(std::floor(x.z() / cell_))};
  }
  static std::uint64_t key(const std::array<long, 3>& c) {
    return (static_cast<std::uint64_t>(c[0] & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(c[1] & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(c[2] & 0x1fffff);
  }
  double cell_;
  std::vector<Vec3> centres_;
  std::vector<double> radii_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

// Plane strain measures amounts per x-z area: a disk's area against the region's area.
double region_volume(const scene::Region& region, bool plane) {
  if (const auto* b = std::get_if<scene::BoxRegion>(&region)) {
    if (plane) return (b->max.x - b->min.x) * (b->max.z - b->min.z);
  }
  if (const auto* b = std::get_if<scene::BoxRegion>(&region))
    return (b->max.x - b->min.x) * (b->max.y - b->min.y) * (b->max.z - b->min.z);
  const auto& c = std::get<scene::CylinderRegion>(region);
  return M_PI * c.radius * c.radius * c.height;
}

// A centre that keeps a sphere of radius r inside the region; false if it cannot fit.
bool sample_centre(const scene::Region& region, double r, Rng& rng, Vec3& x, bool plane) {
  if (const auto* b = std::get_if<scene::BoxRegion>(&region)) {
    const Vec3 lo = to_vec(b->min) + Vec3::Constant(r), hi = to_vec(b->max) - Vec3::Constant(r);
    if (plane) {  // disks on y = 0; the box's y extent does not constrain them
      if (std::min(hi.x() - lo.x(), hi.z() - lo.z()) < 0) return false;
      const double cx = rng.uniform(lo.x(), hi.x());
      x = Vec3(cx, 0.0, rng.uniform(lo.z(), hi.z()));
      return true;
    }
    if ((hi - lo).x() < 0 || (hi - lo).z() < 0 || (!plane && (hi - lo).y() < 0)) return false;
    x = Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
    return true;
  }
  const auto& c = std::get<scene::CylinderRegion>(region);
  const double rho_max = c.radius - r;
  if (rho_max < 0 || c.height < 2 * r) return false;
  // Uniform over the disc: radius from the square root of a uniform number.
  const double rho = rho_max * std::sqrt(rng.uniform());
  const double phi = 2.0 * M_PI * rng.uniform();
  x = to_vec(c.base_center) +
      Vec3(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(r, c.height - r));
  return true;
}

}  // namespace

double sample_diameter(const scene::Grading& grading, Rng& rng) {
  if (const auto* u = std::get_if<scene::UniformGrading>(&grading))
    return rng.uniform(u->min_diameter, u->max_diameter);
  const auto& pts = std::get<scene::SieveGrading>(grading).points;
  // Number weight of class k: its mass fraction divided by the mean volume of a sphere whose
  // diameter is uniform in the class (mean of d^3 = (b^4 - a^4) / (4 (b - a))).
  std::vector<double> weight(pts.size() - 1, 0.0);
  double total = 0;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const double a = pts[k].diameter, b = pts[k + 1].diameter;
    const double mass_fraction = pts[k + 1].percent_passing - pts[k].percent_passing;
    const double mean_d3 = (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
    weight[k] = mass_fraction / mean_d3;
    total += weight[k];
  }
  double u = rng.uniform() * total;
  std::size_t k = 0;
  while (k + 1 < weight.size() && u >= weight[k]) u -= weight[k++];
  return rng.uniform(pts[k].diameter, pts[k + 1].diameter);
}

double expected_particle_count(const scene::SceneConfig& scene) {
  const bool plane = scene.simulation.plane_strain;
  double total = 0;
  for (const auto& source : scene.particles) {
    if (const auto* ex = std::get_if<scene::ExplicitParticles>(&source)) {
      total += static_cast<double>(ex->spheres.size());
    } else if (const auto* lat = std::get_if<scene::LatticeParticles>(&source)) {
      const Vec3 extent = to_vec(lat->region.max) - to_vec(lat->region.min);
      double n = 1;
      for (int a = 0; a < 3; ++a) {
        if (plane && a == 1) continue;  // one layer
        n *= lat->counts ? (*lat->counts)[a] : std::max(0.0, std::floor(extent[a] / lat->spacing));
      }
      total += n;
    } else if (const auto* cl = std::get_if<scene::ClumpParticles>(&source)) {
      total += static_cast<double>(cl->count) * static_cast<double>(clump_source_spheres(*cl).size());
    } else {
      const auto& rnd = std::get<scene::RandomParticles>(source);
      if (rnd.count) {
        total += static_cast<double>(*rnd.count);
        continue;
      }
      // The grading's mean grain volume (area in plane strain) from a fixed sample: the same
      // estimate for the same scene, whatever its seed.
      Rng rng(12345);
      constexpr int kSample = 1 << 16;
      double mean = 0;
      for (int k = 0; k < kSample; ++k) {
        const double d = sample_diameter(rnd.grading, rng);
        mean += (plane ? 0.25 * M_PI * d * d : sphere_volume(d)) / kSample;
      }
      total += *rnd.solid_fraction * region_volume(rnd.region, plane) / mean;
    }
  }
  return total;
}

double percent_passing(const std::vector<double>& diameters, double d) {
  double below = 0, total = 0;
  for (double x : diameters) {
    const double m = x * x * x;
    total += m;
    if (x <= d) below += m;
  }
  return total > 0 ? 100.0 * below / total : 0.0;
}

namespace {

// Uniformly distributed rotation (Shoemake, Graphics Gems III, 1992).
Eigen::Quaterniond random_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2),
                            b * std::sin(2 * M_PI * u3));
}

// Clumps at random positions and orientations without overlap (members of one clump overlap each
// other by design; they are checked against everything placed before).
// Plane strain: the template's plane is turned onto x-z (its normal onto y, a principal axis of
// the mirror-symmetric union), the body frame is that turned template frame, centres lie on
// y = 0 and orientations are turns about y, so the members lie exactly in the plane; only the
// moment about y is used (clump_kernels.h).
void generate_clumps(const scene::ClumpParticles& cl, MaterialId mat, double rho, const std::string& where,
                     bool plane, Rng& rng, ParticleState& state, ClumpState& clumps) {
  std::vector<ClumpSphere> spheres = clump_source_spheres(cl);
  if (plane) {
    const std::optional<Vec3> normal = template_plane_normal(spheres);
    if (!normal) throw Error(where + ".clumps.template: plane strain needs a planar template (all centres in one plane)");
    const Eigen::Matrix3d onto_xz = Eigen::Quaterniond::FromTwoVectors(*normal, Vec3::UnitY()).toRotationMatrix();
    for (auto& sp : spheres) sp.centre = onto_xz * sp.centre;
  }
  const UnionMassProperties mp = union_mass_properties(spheres);
  const double mass = rho * mp.volume;
  Vec3 inertia = rho * mp.principal;
  Eigen::Matrix3d axes = mp.axes;
  Vec3 centroid = mp.centroid;
  if (plane) {
    axes.setIdentity();
    inertia = rho * mp.inertia.diagonal();
    centroid.y() = spheres.front().centre.y();  // the plane itself (the octree's is within 1e-4 R)
  }
  std::vector<Vec3> offset;
  double reach = 0, r_max = 0;
  for (const auto& sp : spheres) {
    offset.push_back(axes.transpose() * (sp.centre - centroid));
    if (plane) offset.back().y() = 0.0;
    reach = std::max(reach, offset.back().norm() + sp.radius);
    r_max = std::max(r_max, sp.radius);
  }
  double d_max = 2 * r_max;
  for (std::size_t i = 0; i < state.size(); ++i) d_max = std::max(d_max, 2 * state.radius[i]);
  InsertionGrid grid(std::max(d_max, 1e-9));
  for (std::size_t i = 0; i < state.size(); ++i)
    if (state.active(i)) grid.add(state.position[i], state.radius[i]);
  const Vec3 lo = to_vec(cl.region.min) + Vec3::Constant(reach), hi = to_vec(cl.region.max) - Vec3::Constant(reach);
  if ((hi - lo).x() < 0 || (hi - lo).z() < 0 || (!plane && (hi - lo).y() < 0))
    throw Error(where + ".clumps: the region is smaller than one clump (bounding radius " + std::to_string(reach) +
                " m)");
  const Eigen::Quaterniond principal(axes);
  std::vector<Vec3> x(spheres.size());
  for (long c = 0; c < cl.count; ++c) {
    bool placed = false;
    Vec3 centre;
    Eigen::Quaterniond q;
    for (long attempt = 0; attempt < cl.max_attempts_per_clump && !placed; ++attempt) {
      if (plane) {
        centre = Vec3(rng.uniform(lo.x(), hi.x()), 0.0, rng.uniform(lo.z(), hi.z()));
        q = Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Vec3::UnitY()));
      } else {
        centre = Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
        q = (random_rotation(rng) * principal).normalized();
      }
      placed = true;
      for (std::size_t k = 0; k < spheres.size() && placed; ++k) {
        x[k] = centre + q * offset[k];
        placed = !grid.overlaps(x[k], spheres[k].radius);
      }
    }
    if (!placed)
      throw Error(where + ".clumps: placed " + std::to_string(c) + " of " + std::to_string(cl.count) +
                  " clumps; the next found no free place in " + std::to_string(cl.max_attempts_per_clump) +
                  " attempts (lower count or enlarge the region)");
    clumps.position.push_back(centre);
    clumps.velocity.push_back(Vec3::Zero());
    clumps.angular_momentum.push_back(Vec3::Zero());
    clumps.orientation.push_back(q);
    clumps.mass.push_back(mass);
    clumps.inertia.push_back(inertia);
    clumps.force.push_back(Vec3::Zero());
    clumps.torque.push_back(Vec3::Zero());
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      grid.add(x[k], spheres[k].radius);
      const std::size_t i = state.size();
      state.add(x[k], spheres[k].radius, rho, mat, static_cast<std::int64_t>(i), Vec3::Zero(), Vec3::Zero(),
                kClumpMember);
      // Contacts see the body: effective masses and the rolling inertia come from it.
      state.mass[i] = mass;
      state.inv_mass[i] = 1.0 / mass;
      state.inv_inertia[i] = 1.0 / inertia.maxCoeff();
      clumps.member.push_back(static_cast<ParticleIndex>(i));
      clumps.member_offset.push_back(offset[k]);
    }
    clumps.member_start.push_back(static_cast<std::uint32_t>(clumps.member.size()));
  }
}

}  // namespace

std::vector<ClumpSphere> clump_source_spheres(const scene::ClumpParticles& cl) {
  std::vector<ClumpSphere> spheres;
  if (cl.template_name.empty()) {
    for (const auto& sc : cl.spheres) spheres.push_back({Vec3(sc.centre.x, sc.centre.y, sc.centre.z), sc.radius});
  } else {
    spheres = builtin_clump_template(cl.template_name).spheres;
  }
  for (auto& sp : spheres) {
    sp.centre *= cl.scale;
    sp.radius *= cl.scale;
  }
  return spheres;
}

namespace {

// Random insertion places the grains in random order (largest first), so neighbours in space are
// scattered over the whole state, and once the state outgrows the caches every pair reads memory
// far apart. On the same dense bed in random order the pair pass ran 0.92x as fast as in space
// order at 1e4 grains, 0.87x at 3e4, 0.8x at 1e5 (README, "Particle order"). A
// source of at least kSpaceOrderMinGrains grains is stored along a Morton curve of cells one
// largest diameter wide, ids being the new indices as for every generated particle. Smaller
// sources keep the insertion order: there it buys a few per cent, and their scenes (lab tests,
// the small dig, the test suite's) keep the results they have. Lattices are generated row by
// row (cell order already); explicit spheres keep the order given.
constexpr std::size_t kSpaceOrderMinGrains = 10000;

void store_in_space_order(ParticleState& state, std::size_t first, double cell) {
  const std::size_t n = state.size() - first;
  if (n < kSpaceOrderMinGrains || !(cell > 0)) return;
  const std::vector<Vec3> block(state.position.begin() + static_cast<long>(first), state.position.end());
  Vec3 lo = block.front();
  for (const Vec3& x : block) lo = lo.cwiseMin(x);
  const std::vector<std::size_t> local = morton_order(block, lo, cell);
  std::vector<std::size_t> order(state.size());
  for (std::size_t k = 0; k < first; ++k) order[k] = k;
  for (std::size_t k = 0; k < n; ++k) order[first + k] = first + local[k];
  state.permute(order);
  for (std::size_t k = first; k < state.size(); ++k) state.id[k] = static_cast<std::int64_t>(k);
}

}  // namespace

void generate_particles(const scene::SceneConfig& scene, ParticleState& state, ClumpState* clumps) {
  std::map<std::string, std::pair<MaterialId, double>> materials;
  for (std::size_t i = 0; i < scene.materials.size(); ++i)
    materials[scene.materials[i].name] = {static_cast<MaterialId>(i), scene.materials[i].density};
  Rng rng(scene.simulation.seed);
  const bool plane = scene.simulation.plane_strain;

  for (std::size_t src = 0; src < scene.particles.size(); ++src) {
    const auto& source = scene.particles[src];
    const std::string where = scene.source + ": particles." + std::to_string(src);
    if (const auto* ex = std::get_if<scene::ExplicitParticles>(&source)) {
      const auto [mat, rho] = materials.at(ex->material);
      for (const auto& s : ex->spheres) {
        state.add(to_vec(s.position), s.radius, rho, mat, static_cast<std::int64_t>(state.size()),
                  to_vec(s.velocity), to_vec(s.angular_velocity), s.fixed ? kFixed : 0);
      }
    } else if (const auto* lat = std::get_if<scene::LatticeParticles>(&source)) {
      const auto [mat, rho] = materials.at(lat->material);
      const Vec3 lo = to_vec(lat->region.min), hi = to_vec(lat->region.max);
      std::array<int, 3> n{};
      for (int a = 0; a < 3; ++a) {
        n[a] = lat->counts ? (*lat->counts)[a]
                           : std::max(0, static_cast<int>(std::floor((hi[a] - lo[a]) / lat->spacing)));
      }
      if (plane) n[1] = 1;  // one layer, on y = 0
      state.reserve(state.size() + static_cast<std::size_t>(n[0]) * n[1] * n[2]);
      // Same order as the peer scenes' generator: x fastest, then y, then z.
      for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
          for (int i = 0; i < n[0]; ++i) {
            Vec3 x = lo + lat->spacing * Vec3(i + 0.5, j + 0.5, k + 0.5);
            for (int a = 0; a < 3; ++a) x[a] += rng.uniform(-lat->jitter, lat->jitter);
            if (plane) x.y() = 0.0;
            state.add(x, lat->radius, rho, mat, static_cast<std::int64_t>(state.size()));
          }
    } else if (const auto* cl = std::get_if<scene::ClumpParticles>(&source)) {
      if (!clumps) throw Error(where + ".clumps: clumps need a ClumpState to generate into");
      const auto [mat, rho] = materials.at(cl->material);
      generate_clumps(*cl, mat, rho, where, plane, rng, state, *clumps);
    } else {
      const auto& rnd = std::get<scene::RandomParticles>(source);
      const auto [mat, rho] = materials.at(rnd.material);
      std::vector<double> diameters;
      if (rnd.count) {
        for (long c = 0; c < *rnd.count; ++c) diameters.push_back(sample_diameter(rnd.grading, rng));
      } else {
        const double target = *rnd.solid_fraction * region_volume(rnd.region, plane);
        double volume = 0;
        while (volume < target) {
          diameters.push_back(sample_diameter(rnd.grading, rng));
          const double d = diameters.back();
          volume += plane ? 0.25 * M_PI * d * d : sphere_volume(d);
        }
      }
      // Large spheres first: they are the hard ones to fit.
      std::sort(diameters.begin(), diameters.end(), std::greater<double>());
      double d_max = diameters.empty() ? 0.0 : diameters.front();
      for (std::size_t i = 0; i < state.size(); ++i) d_max = std::max(d_max, 2 * state.radius[i]);
      InsertionGrid grid(std::max(d_max, 1e-9));
      for (std::size_t i = 0; i < state.size(); ++i)
        if (state.active(i)) grid.add(state.position[i], state.radius[i]);
      state.reserve(state.size() + diameters.size());
      const std::size_t first = state.size();
      for (std::size_t k = 0; k < diameters.size(); ++k) {
        const double r = 0.5 * diameters[k];
        bool placed = false;
        Vec3 x;
        for (long attempt = 0; attempt < rnd.max_attempts_per_particle && !placed; ++attempt) {
          if (!sample_centre(rnd.region, r, rng, x, plane)) break;
          placed = !grid.overlaps(x, r);
        }
        if (!placed) {
          throw Error(where + ".random: placed " + std::to_string(k) + " of " +
                      std::to_string(diameters.size()) + " spheres; sphere of diameter " +
                      std::to_string(diameters[k]) + " m found no free place in " +
                      std::to_string(rnd.max_attempts_per_particle) +
                      " attempts (lower count/solid_fraction, enlarge the region, or raise "
                      "max_attempts_per_particle; random insertion jams near 0.3-0.4)");
        }
        grid.add(x, r);
        state.add(x, r, rho, mat, static_cast<std::int64_t>(state.size()));
      }
      store_in_space_order(state, first, d_max);
    }
  }
}

}  // namespace soil_dem
