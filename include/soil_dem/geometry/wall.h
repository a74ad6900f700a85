// Analytic walls: infinite planes and the inner surface of infinite cylinders. Boxes are expanded
// into one plane per face at setup, so each face has its own force record and motion.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"

namespace soil_dem {

enum class WallKind { plane, cylinder };

struct Wall {
  std::string name;
  WallKind kind = WallKind::plane;
  MaterialId material = 0;
  Vec3 point = Vec3::Zero();   // m: a point of the plane, or of the cylinder axis
  Vec3 normal = Vec3::UnitZ(); // plane: unit normal into the particle side; cylinder: unit axis
  double radius = 0;           // m, cylinder only
  // m/s, cylinder only: the rate of change of `radius` (outward positive), set each step by a
  // radius controller (Simulation::set_wall_radius_controller). Zero for a rigid cylinder; the
  // step kernels skip the term unless `breathing`.
  double radial_velocity = 0;
  bool breathing() const { return radial_velocity != 0.0; }
  Vec3 velocity = Vec3::Zero();  // m/s, current translation velocity
  scene::WallMotion motion;      // the law that sets `velocity` each step
  // rad/s, world frame, about the line through `point` along `normal`: a plane turns about its
  // normal, a cylinder about its axis, so the surface stays in place and only the velocity of its
  // material points (omega x (x - point)) changes. Zero for nearly every wall; the step kernels
  // skip the term unless `spinning`.
  Vec3 angular_velocity = Vec3::Zero();
  bool spinning() const { return (angular_velocity.array() != 0.0).any(); }
  double rotation = 0;           // rad, turned about `normal` since the start

  // Records of the last step (reaction of the particles on the wall).
  Vec3 force = Vec3::Zero();     // N, world frame
  Vec3 torque = Vec3::Zero();    // N m, world frame, about `point`
  double work = 0;               // J, cumulative work done by the wall on the particles
  Vec3 displacement = Vec3::Zero();  // m, since the neighbour list was built
  double radial_displacement = 0;    // m, change of `radius` since the neighbour list was built
  // N, cylinder only: the particles' outward push summed over the contacts of the last step
  // (the force record is their vector sum, which cancels around the axis).
  double radial_load = 0;

  // Signed gap between a sphere surface and the wall, and the unit normal from the sphere toward
  // the wall. Negative gap is overlap.
  inline double gap(const Vec3& x, double r, Vec3& n_to_wall) const {
    if (kind == WallKind::plane) {
      const double d = (x - point).dot(normal);
      n_to_wall = -normal;
      return d - r;
    }
    const Vec3 rel = x - point;
    Vec3 radial = rel - rel.dot(normal) * normal;
    const double rho = radial.norm();
    n_to_wall = rho > 0 ? Vec3(radial / rho) : Vec3::UnitX();
    return radius - rho - r;
  }

  // Compressive normal load of the particles on a plane wall (N, >= 0 when pushed).
  double normal_load() const { return kind == WallKind::plane ? -force.dot(normal) : 0.0; }
};

// Lab tests install a controller to drive a wall from its measured state (e.g. a servo that holds
// a stress). It returns the wall velocity for the next step, m/s.
using WallController = std::function<Vec3(const Wall& wall, double time)>;
// The same for a cylinder's radius: returns its radial velocity for the next step, m/s (outward
// positive).
using RadiusController = std::function<double(const Wall& wall, double time)>;

// Expands scene walls (boxes into faces) into runtime walls; material names become ids by their
// order in `scene.materials`.
std::vector<Wall> build_walls(const scene::SceneConfig& scene);

// The velocity a wall's configured motion law asks for, given its last recorded force.
Vec3 motion_velocity(const Wall& wall, double time);

}  // namespace soil_dem
