#include "soil_dem/geometry/wall.h"

#include <algorithm>
#include <map>

namespace soil_dem {

namespace {

Vec3 to_vec(const scene::Vec3Config& v) { return Vec3(v.x, v.y, v.z); }

const char* face_name(scene::BoxFace f) {
  switch (f) {
    case scene::BoxFace::xmin: return "xmin";
    case scene::BoxFace::xmax: return "xmax";
    case scene::BoxFace::ymin: return "ymin";
    case scene::BoxFace::ymax: return "ymax";
    case scene::BoxFace::zmin: return "zmin";
    case scene::BoxFace::zmax: return "zmax";
  }
  return "?";
}

}  // namespace

std::vector<Wall> build_walls(const scene::SceneConfig& scene) {
  std::map<std::string, MaterialId> ids;
  for (std::size_t i = 0; i < scene.materials.size(); ++i)
    ids[scene.materials[i].name] = static_cast<MaterialId>(i);
  std::vector<Wall> walls;
  for (const auto& wc : scene.walls) {
    Wall base;
    base.name = wc.name;
    base.material = ids.at(wc.material);
    base.motion = wc.motion;
    base.angular_velocity = to_vec(wc.angular_velocity);
    if (const auto* pl = std::get_if<scene::PlaneWall>(&wc.geometry)) {
      base.kind = WallKind::plane;
      base.point = to_vec(pl->point);
      base.normal = to_vec(pl->normal).normalized();
      walls.push_back(base);
    } else if (const auto* cy = std::get_if<scene::CylinderWall>(&wc.geometry)) {
      if (std::holds_alternative<scene::ServoMotion>(wc.motion))
        throw Error(scene.source + ": walls: " + wc.name +
                    ": a servo law needs a plane wall (a cylinder has no single normal)");
      base.kind = WallKind::cylinder;
      base.point = to_vec(cy->axis_point);
      base.normal = to_vec(cy->axis_direction).normalized();
      base.radius = cy->radius;
      walls.push_back(base);
    } else {
      const auto& box = std::get<scene::BoxWall>(wc.geometry);
      std::vector<scene::BoxFace> faces = box.faces;
      if (faces.empty())
        faces = {scene::BoxFace::xmin, scene::BoxFace::xmax, scene::BoxFace::ymin,
                 scene::BoxFace::ymax, scene::BoxFace::zmin, scene::BoxFace::zmax};
      const Vec3 lo = to_vec(box.min), hi = to_vec(box.max);
      for (auto f : faces) {
        Wall w = base;
        w.name = wc.name + "." + face_name(f);
        w.kind = WallKind::plane;
        const int axis = static_cast<int>(f) / 2;
        const bool is_min = static_cast<int>(f) % 2 == 0;
        w.normal = Vec3::Zero();
        w.normal[axis] = is_min ? 1.0 : -1.0;
        w.point = is_min ? lo : hi;
        walls.push_back(w);
      }
    }
  }
  return walls;
}

Vec3 motion_velocity(const Wall& wall, double /*time*/) {
  if (const auto* v = std::get_if<scene::VelocityMotion>(&wall.motion))
    return to_vec(v->velocity);
  if (const auto* s = std::get_if<scene::ServoMotion>(&wall.motion)) {
    // Proportional servo: move into the sample while it carries less than the target load.
    const double error = s->target_force - wall.normal_load();
    const double speed = std::clamp(s->gain * error, -s->max_speed, s->max_speed);
    return speed * wall.normal;
  }
  return Vec3::Zero();
}

}  // namespace soil_dem
