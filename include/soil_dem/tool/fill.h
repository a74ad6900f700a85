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
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem::tool {

struct FillResult {
  long count = 0;           // particles with their centre inside
  double mass = 0;          // kg
  double solid_volume = 0;  // m^3, sum of the sphere volumes of those particles
  // m^3, measured volume the soil occupies, pores included, in the cavity and in the SAE J296
  // heap envelope above the mouth (see CavityTest::bulk_volume).
  double bulk_volume = 0;
  double ratio_struck = 0;  // bulk_volume / struck capacity
  double ratio_heaped = 0;  // bulk_volume / heaped capacity
};

// The cavity of `mesh_body` (body frame) closed by the plane through `plane_point` with unit
// `plane_normal` pointing out of the cavity (body frame). Precomputes the cap.
class CavityTest {
 public:
  // voxel_size (m) for bulk_volume(); 0: the largest extent of R / 100.
  CavityTest(const TriangleMesh& mesh_body, const Vec3& plane_point, const Vec3& plane_normal,
             double plane_tolerance = 1e-6, double voxel_size = 0);
  // Generalized winding number of the closed surface at body-frame point p.
  double winding_number(const Vec3& p_body) const;
  bool inside(const Vec3& p_body) const;
  std::size_t cap_triangles() const { return cap_.size(); }

  // SAE J296 capacities (m^3), from the geometry. Struck: the volume enclosed by the mesh and the
  // cap (divergence theorem over the surface components that hold the rim, so closed features
  // such as teeth do not count). Heap: material above the mouth opening with 1:1 slopes rising
  // from its rim, i.e. the integral over the opening of the distance to its edge (numerical,
  // 512 cells along the longer side; a hip roof W^2 L / 4 - W^3 / 12 for an L x W rectangle).
  double struck_capacity() const { return struck_; }
  double heap_capacity() const { return heap_; }
  double heaped_capacity() const { return struck_ + heap_; }
  // Whether body-frame point p lies in the heap envelope: on the outer side of the strike plane,
  // over the opening, no higher than its distance to the rim.
  bool in_heap(const Vec3& p_body) const;

  // Bulk volume (m^3) of a set of spheres (body-frame centres and radii) within the region R =
  // cavity + heap envelope, by voxels (edge voxel_size()): the morphological closing of the union
  // of the spheres by a ball of radius `closing_radius` (dilate by it, erode by it), counted over
  // the voxel centres in R. Closing fills the pores (every pore point of a packing lies closer than
  // about one grain radius to a grain) but not the space beyond the free surface, which it follows
  // like a rolling ball. For the erosion the region outside R counts as occupied, so the bucket
  // walls do not eat into the fill. Builds the voxel mask of R on first use (not thread-safe).
  double bulk_volume(const std::vector<Vec3>& centres_body, const std::vector<double>& radii,
                     double closing_radius) const;
  // The same closing by its definition, each marked voxel tested against every voxel within the
  // closing radius (O(voxels r^3)): the reference bulk_volume() is checked against.
  double bulk_volume_by_definition(const std::vector<Vec3>& centres_body, const std::vector<double>& radii,
                                   double closing_radius) const;
  double voxel_size() const { return voxel_; }
  // With the automatic voxel size, coarsens the grid before its first use so that a voxel is no
  // smaller than a third of `grain_radius` (m): the closing resolves such grains as finely as the
  // default grid resolves grains of a third of its voxel, and a coarse-grained bed (grains 3x
  // larger) no longer pays for voxels 27x finer than it needs. A no-op once the grid is built,
  // with an explicit voxel size, or when the default is coarser.
  void fit_voxels_to_grains(double grain_radius) const;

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
  // Capacities; the opening in plane coordinates (u_, v_ across the plane): its rim edges.
  double struck_ = 0, heap_ = 0, heap_height_ = 0;
  Vec3 u_, v_;
  std::vector<std::array<double, 4>> rim2d_;  // (u0, v0, u1, v1) per rim edge
  bool in_opening(double a, double b) const;
  double rim_distance(double a, double b) const;
  // Voxel grid of R (body frame, axis-aligned): origin of voxel (0,0,0)'s corner, dims, mask.
  mutable double voxel_ = 0;
  Vec3 vox_origin_, vox_hi_;
  mutable std::array<int, 3> vox_dims_{0, 0, 0};
  bool auto_voxel_ = false;
  mutable std::vector<std::uint8_t> region_;  // 1 in R
  void build_region() const;
  std::vector<std::uint8_t> dilate(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                   double closing_radius, long lo[3], long hi[3]) const;
};

// Counts the moving (not fixed, not removed) particles of `particles` whose centre is inside the
// cavity of `mesh_body` placed at T_world_body (count, mass, solid volume), and measures the bulk
// volume of the moving particles whose centre is in the cavity or the heap envelope, with the
// closing radius equal to their mean radius; the ratios divide it by the capacities.
FillResult fill_inside(const TriangleMesh& mesh_body, const Vec3& strike_plane_point,
                       const Vec3& strike_plane_normal, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles);
FillResult fill_inside(const CavityTest& cavity, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles);

// Rigid clumps in the fill: a clump is one grain, inside when its centre of mass is, counted with
// its mass and its solid (union) volume; its member spheres are not counted on their own, and
// the members of every clump whose centre is in the cavity or the heap envelope enter the bulk
// volume.
struct ClumpGrains {
  const ClumpState* clumps = nullptr;
  const std::vector<double>* volume = nullptr;  // m^3 per body, union volume
};
FillResult fill_inside(const CavityTest& cavity, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles, const ClumpGrains& grains);

}  // namespace soil_dem::tool
