// Fill of a tool's cavity (the bucket's struck volume): the particles whose centre lies inside
// the closed volume bounded by the tool mesh and a cap in its strike plane.
//
// Inside test: the generalized winding number (Jacobson et al. 2013) of the closed surface made
// of the mesh triangles plus a cap: a fan, from a point of the plane, over every open (boundary)
// edge of the mesh that lies in the strike plane, traversed opposite to its triangle so that the
// cap is wound like the mesh. For the buckets of urdf/ the only open edges are the mouth rim,
// which lies exactly in the strike plane, so the surface is closed and the winding number is 1
// inside and 0 outside (a point is inside when |w| > 1/2; either winding of the mesh works).
// Points on the outer side of the strike plane (along `normal`) are never inside; this also
// drops the inside of closed features beyond the mouth (teeth).
//
// inside() gives the same answer faster: it counts the crossings of the mesh by a ray from the
// point that leaves the strike plane behind (so it never meets the cap), with the triangles
// binned in a grid across the ray; when the ray passes within a small tolerance of an edge or
// vertex, or the point is on the surface, it falls back to the winding number.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem::tool {

struct FillResult {
  long count = 0;           // particles with their centre inside
  double mass = 0;          // kg
  double solid_volume = 0;  // m^3, sum of the sphere volumes of those particles
};

// The cavity of `mesh_body` (body frame) closed by the plane through `plane_point` with unit
// `plane_normal` pointing out of the cavity (body frame). Precomputes the cap.
class CavityTest {
 public:
  CavityTest(const TriangleMesh& mesh_body, const Vec3& plane_point, const Vec3& plane_normal,
             double plane_tolerance = 1e-6);
  // Generalized winding number of the closed surface at body-frame point p.
  double winding_number(const Vec3& p_body) const;
  bool inside(const Vec3& p_body) const;
  std::size_t cap_triangles() const { return cap_.size(); }

 private:
  TriangleMesh mesh_;  // a copy: the test outlives the mesh it was built from
  Vec3 point_, normal_;
  Vec3 box_min_, box_max_;
  std::vector<std::array<Vec3, 3>> cap_;
  // Ray parity: direction, a frame across it, and the triangles binned in that frame.
  Vec3 ray_, e1_, e2_;
  double grid_lo1_ = 0, grid_lo2_ = 0, cell_ = 1;
  int n1_ = 1, n2_ = 1;
  std::vector<std::uint32_t> cell_start_, cell_tris_;
  int parity(const Vec3& p_body, bool& ambiguous) const;
};

// Counts the moving (not fixed, not removed) particles of `particles` whose centre is inside the
// cavity of `mesh_body` placed at T_world_body.
FillResult fill_inside(const TriangleMesh& mesh_body, const Vec3& strike_plane_point,
                       const Vec3& strike_plane_normal, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles);
FillResult fill_inside(const CavityTest& cavity, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles);

}  // namespace soil_dem::tool
