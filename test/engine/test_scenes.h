// Small scene builders shared by the physics tests (impact, oblique impact, incline). Each one
// fills a scene::SceneConfig in code, exactly as a user's scene file would be parsed, so the tests
// run through Simulation and the same kernels as any scene. Everything here is inline: the header
// is included by several test files of one executable.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem::test_scenes {

// A wall material with an enormous modulus: 1/E2 -> 0 in 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2, so
// the plane is rigid for the Hertz-Mindlin law.
inline constexpr double kRigidModulus = 1e30;

inline scene::MaterialConfig material(const std::string& name, double density, double youngs,
                                      double poisson) {
  scene::MaterialConfig m;
  m.name = name;
  m.density = density;
  m.youngs_modulus = youngs;
  m.poisson_ratio = poisson;
  return m;
}

inline scene::MaterialConfig rigid_wall_material(const std::string& name = "rigid_wall",
                                                 double poisson = 0.3) {
  return material(name, 7800.0, kRigidModulus, poisson);
}

inline scene::InteractionConfig hertz(const std::string& a, const std::string& b,
                                      double restitution, double friction = 0.0,
                                      double rolling_friction = 0.0, double rolling_damping = 0.0) {
  scene::InteractionConfig ic;
  ic.material_a = a;
  ic.material_b = b;
  ic.normal = scene::NormalLaw::hertz;
  ic.restitution = restitution;
  ic.friction = friction;
  ic.rolling_friction = rolling_friction;
  ic.rolling_damping = rolling_damping;
  return ic;
}

// Plain linear spring-dashpot; k_t defaults to 2/7 k_n (what the scene loader fills in).
inline scene::InteractionConfig linear(const std::string& a, const std::string& b, double kn,
                                       double restitution, double friction = 0.0,
                                       double kt = -1.0) {
  scene::InteractionConfig ic;
  ic.material_a = a;
  ic.material_b = b;
  ic.normal = scene::NormalLaw::linear;
  ic.normal_stiffness = kn;
  ic.tangential_stiffness = kt >= 0 ? kt : 2.0 / 7.0 * kn;
  ic.restitution = restitution;
  ic.friction = friction;
  return ic;
}

// Size-scaled linear law of Obermayr & Dressler n.d. (docs/references.md): k_n = pi/2 E r.
inline scene::InteractionConfig scaled_linear(const std::string& a, const std::string& b,
                                              double restitution, double friction = 0.0) {
  scene::InteractionConfig ic;
  ic.material_a = a;
  ic.material_b = b;
  ic.normal = scene::NormalLaw::scaled_linear;
  ic.restitution = restitution;
  ic.friction = friction;
  return ic;
}

inline scene::ExplicitSphere sphere(const Vec3& x, double r, const Vec3& v = Vec3::Zero(),
                                    const Vec3& w = Vec3::Zero()) {
  scene::ExplicitSphere s;
  s.position = {x.x(), x.y(), x.z()};
  s.radius = r;
  s.velocity = {v.x(), v.y(), v.z()};
  s.angular_velocity = {w.x(), w.y(), w.z()};
  return s;
}

inline scene::WallConfig plane_wall(const std::string& name, const std::string& material,
                                    const Vec3& point, const Vec3& normal) {
  scene::WallConfig w;
  w.name = name;
  w.material = material;
  w.geometry = scene::PlaneWall{{point.x(), point.y(), point.z()}, {normal.x(), normal.y(), normal.z()}};
  w.motion = scene::FixedMotion{};
  return w;
}

// The common frame of a test scene: one thread (one or two spheres gain nothing from more, and
// the test machine is shared), no gravity unless asked, a generous domain.
inline scene::SceneConfig base_scene(const std::string& name, const Vec3& domain_min,
                                     const Vec3& domain_max, const Vec3& gravity = Vec3::Zero()) {
  scene::SceneConfig sc;
  sc.source = "<" + name + ">";
  sc.name = name;
  sc.domain.min = {domain_min.x(), domain_min.y(), domain_min.z()};
  sc.domain.max = {domain_max.x(), domain_max.y(), domain_max.z()};
  sc.simulation.gravity = {gravity.x(), gravity.y(), gravity.z()};
  sc.simulation.duration = 1.0;
  sc.simulation.threads = 1;
  return sc;
}

inline void set_dt(scene::SceneConfig& sc, double dt) {
  sc.simulation.time_step.dt = dt;
  sc.simulation.time_step.fraction_of_critical.reset();
}

inline void set_fraction_of_critical(scene::SceneConfig& sc, double fraction) {
  sc.simulation.time_step.dt.reset();
  sc.simulation.time_step.fraction_of_critical = fraction;
}

// Two identical spheres of one material on the x axis, surfaces `gap` apart, approaching each
// other head-on at `speed` each (relative speed 2 speed). Sphere 0 is at -x, sphere 1 at +x.
inline scene::SceneConfig two_sphere_head_on(const scene::MaterialConfig& mat,
                                             const scene::InteractionConfig& law, double radius,
                                             double speed, double gap) {
  const double half = radius + 0.5 * gap;
  const double box = 10.0 * radius + 1.0 * gap;
  scene::SceneConfig sc = base_scene("two_sphere_head_on", Vec3::Constant(-box), Vec3::Constant(box));
  sc.materials = {mat};
  sc.interactions = {law};
  scene::ExplicitParticles ex;
  ex.material = mat.name;
  ex.spheres = {sphere(Vec3(-half, 0, 0), radius, Vec3(speed, 0, 0)),
                sphere(Vec3(half, 0, 0), radius, Vec3(-speed, 0, 0))};
  sc.particles = {ex};
  return sc;
}

// A sphere above the plane z = 0 (normal +z), its surface `gap` above it, moving with `velocity`.
// `wall_law` is the interaction sphere-wall; `self_law`, when given, the sphere-sphere one.
inline scene::SceneConfig sphere_on_plane(const scene::MaterialConfig& mat,
                                          const scene::MaterialConfig& wall_mat,
                                          const scene::InteractionConfig& wall_law, double radius,
                                          const Vec3& velocity, double gap,
                                          const Vec3& gravity = Vec3::Zero(),
                                          const Vec3& domain_min = Vec3::Zero(),
                                          const Vec3& domain_max = Vec3::Zero()) {
  Vec3 lo = domain_min, hi = domain_max;
  if (lo == hi) {
    const double box = 20.0 * radius + 2.0 * gap;
    lo = Vec3(-box, -box, -box);
    hi = Vec3(box, box, box);
  }
  scene::SceneConfig sc = base_scene("sphere_on_plane", lo, hi, gravity);
  sc.materials = {mat, wall_mat};
  sc.interactions = {wall_law};
  if (mat.name != wall_mat.name) {
    // The sphere-sphere pair must exist in the table too; it is never used (one sphere).
    scene::InteractionConfig self = wall_law;
    self.material_a = self.material_b = mat.name;
    sc.interactions.push_back(self);
  } else {
    sc.materials = {mat};
  }
  scene::ExplicitParticles ex;
  ex.material = mat.name;
  ex.spheres = {sphere(Vec3(0, 0, radius + gap), radius, velocity)};
  sc.particles = {ex};
  sc.walls = {plane_wall("floor", wall_mat.name, Vec3::Zero(), Vec3::UnitZ())};
  return sc;
}

// Effective moduli as the engine's pair table defines them (Johnson 1985).
inline double e_star(const scene::MaterialConfig& a, const scene::MaterialConfig& b) {
  return 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

inline double sphere_mass(const scene::MaterialConfig& m, double r) {
  return m.density * 4.0 / 3.0 * M_PI * r * r * r;
}

// Rayleigh time of a sphere, pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
inline double rayleigh_time(const scene::MaterialConfig& m, double r) {
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

// Slope of the least-squares line through (t, y).
inline double fit_slope(const std::vector<double>& t, const std::vector<double>& y) {
  const double n = static_cast<double>(t.size());
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    st += t[k];
    sy += y[k];
    stt += t[k] * t[k];
    sty += t[k] * y[k];
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

}  // namespace soil_dem::test_scenes
