// Clump templates (rigid unions of overlapping spheres, Orosz et al. n.d.; docs/references.md) and
// their mass properties. The union's volume, centre of mass and inertia are integrated over the
// union itself, so the overlap of member spheres is counted once (a naive sum of sphere masses
// counts it twice).
//
// Shapes: a clump is one kind of body made of spheres. A convex polyhedron (Orosz et al. n.d.,
// Elias's volumetric law) would be another kind with its own template (vertices/faces) and its own
// mass properties here, but not member spheres: see docs/particle-models.md, "Shapes".
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem {

struct ClumpSphere {
  Vec3 centre = Vec3::Zero();  // m, template frame
  double radius = 0;           // m
};

struct ClumpTemplate {
  std::string name;
  std::vector<ClumpSphere> spheres;
};

// Properties per unit density (multiply by density for mass and inertia).
struct UnionMassProperties {
  double volume = 0;                  // m^3
  Vec3 centroid = Vec3::Zero();       // m, template frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // m^5, about the centroid, template frame
  Vec3 principal = Vec3::Zero();      // m^5, principal moments, ascending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal axes (det +1)
};

// Octree integration of the union: cells wholly inside one sphere or wholly outside all are
// integrated exactly, boundary cells are split down to `depth` levels below the bounding cube
// and then counted by their centre. Depth 8: volume and inertia within ~1e-4 relative.
UnionMassProperties union_mass_properties(const std::vector<ClumpSphere>& spheres, int depth = 8);

// Area (m^2) of the union of the disks the spheres cut from the plane y = 0 (centres taken in
// x-z, radii as given): the solid area of a planar clump in plane strain. Quadtree as above;
// depth 12: within ~1e-4 relative.
double union_area_xz(const std::vector<ClumpSphere>& disks, int depth = 12);

// The unit normal of a plane through every sphere centre, if there is one (plane strain takes
// only such templates: the union is then mirror-symmetric about that plane, so its normal is a
// principal axis and the body can turn about it alone). The template's y axis is preferred when
// it qualifies (a line or a single sphere lies in many planes). Coplanar within 1e-9 of the
// template's extent.
std::optional<Vec3> template_plane_normal(const std::vector<ClumpSphere>& spheres);

// Built-in gravel grains after Orosz et al. n.d., Fig. 2 (the figure gives no coordinates; these
// are our reading of it): "equant" (bounding box 1 x 0.8 x 0.76) and "flat" (0.99 x 0.76 x 0.4),
// longest dimension 1 (scale with the clump source's `scale`). Empty name list when unknown.
ClumpTemplate builtin_clump_template(const std::string& name);
std::vector<std::string> builtin_clump_template_names();

}  // namespace soil_dem
