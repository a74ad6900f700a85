// A kinematically driven rigid tool (the bucket): a triangle mesh dilated by a sphero-radius
// (spheropolyhedron, "Excavator buckets" n.d., sec. 3; docs/references.md), whose pose and twist
// come from a driver each step. The soil cannot push it off its path; the reaction is measured as a
// wrench.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem {

// Pose and twist of the tool's body frame at one instant, all in the world frame.
struct ToolState {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  Vec3 v_world = Vec3::Zero();  // m/s, velocity of the body-frame origin
  Vec3 w_world = Vec3::Zero();  // rad/s
};

// Returns the tool state at simulated time t (s). Called once per step, before the forces.
using ToolDriver = std::function<ToolState(double t)>;

// Which part of a triangle the closest point lies on (Ericson, Real-Time Collision Detection,
// sec. 5.1.5): the face interior, one of its edges, or one of its vertices.
enum class MeshFeature : std::uint8_t { face, edge_ab, edge_bc, edge_ca, vertex_a, vertex_b, vertex_c };

struct ClosestPoint {
  Vec3 point;
  MeshFeature feature;
};
ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// One particle-tool contact of the last step.
struct ToolContact {
  ParticleIndex particle = 0;
  std::uint32_t triangle = 0;   // triangle of the feature (the first one for a shared edge/vertex)
  MeshFeature feature = MeshFeature::face;
  Vec3 point_body = Vec3::Zero();   // m, closest point on the core mesh, body frame
  Vec3 point_world = Vec3::Zero();  // m, contact point (middle of the overlap), world frame
  Vec3 force_world = Vec3::Zero();  // N, force of the tool on the particle
  double overlap = 0;               // m
  bool sliding = false;
};

// Archard abrasive wear of the tool surface ("Excavator buckets" n.d., sec. 4.5): volume = k W / H.
struct WearParams {
  double coefficient = 1e-4;  // k, dimensionless wear coefficient
  double hardness = 2e9;      // H, Pa
};

// Loads on each triangle of the tool mesh, accumulated over the run (every step that advances
// time). Vectors are indexed by triangle. A contact is booked on ToolContact::triangle.
struct SurfaceLoad {
  std::vector<double> normal_impulse;      // N s, normal force (compression positive) times dt
  std::vector<double> tangential_impulse;  // N s, |tangential force| times dt
  std::vector<double> friction_work;       // J, |F_t| |v_t| dt while at the Coulomb limit
  std::vector<double> time_at_limit;       // s, summed over contacts at the Coulomb limit
  double elapsed = 0;                      // s, time over which the loads were accumulated

  void reset(std::size_t triangles);
  // Time-averaged stresses, Pa: impulse / (triangle area x elapsed); 0 before any time passed.
  std::vector<double> normal_stress(const tool::TriangleMesh& mesh) const;
  std::vector<double> tangential_stress(const tool::TriangleMesh& mesh) const;
  // m^3, Archard: k W / H per triangle.
  std::vector<double> wear_volume(const WearParams& wear) const;
};

// How the contacts of a sphere with the dilated mesh are formed (docs/tool-contact.md).
struct ToolContactModel {
  // rad, [0, pi/2): contacts whose normals differ by less than this are one contact (the deepest)
  // so a tessellated curve acts as one smooth surface; a sharper fold gives one contact per face.
  double merge_angle = 0.3490658503988659;  // 20 degrees
  // The radius of curvature the contact law sees at an edge or vertex of the dilated surface:
  // flat, the particle's own (as on a plane: the force does not change where a sliding sphere
  // passes from a face onto a rounded edge); rounded, the sphero-radius cylinder and sphere
  // (R* = r rs / (r + rs) at a vertex, sqrt(r R*) at an edge).
  enum class Curvature : std::uint8_t { flat, rounded };
  Curvature curvature = Curvature::flat;
};

class ToolBody {
 public:
  ToolBody(std::string name, tool::TriangleMesh mesh_body, double sphero_radius, MaterialId material);

  const std::string& name() const { return name_; }
  const tool::TriangleMesh& mesh() const { return mesh_; }
  double sphero_radius() const { return sphero_radius_; }
  MaterialId material() const { return material_; }
  double bounding_radius() const { return bound_radius_; }  // m, about the body origin, dilated
  const Vec3& bounding_centre() const { return bound_centre_; }  // m, body frame

  const ToolState& state() const { return state_; }
  void set_state(const ToolState& s) { state_ = s; }
  // Velocity of the tool's material point at p (world frame).
  Vec3 velocity_at(const Vec3& p_world) const {
    return state_.v_world + state_.w_world.cross(p_world - state_.T_world_body.translation());
  }

  // Candidate triangles near a body-frame point: indices of triangles whose dilated bounding box
  // intersects the ball of radius r around p. `out` is cleared first.
  void triangles_near(const Vec3& p_body, double r, std::vector<std::uint32_t>& out) const;

  // Contacts of one sphere with the dilated mesh, one per smooth piece of surface it touches
  // (docs/tool-contact.md). A feature counts only where the sphere centre lies in its own Voronoi
  // region of the mesh: a face always; an edge only when the contact normal lies between the
  // normals of the faces holding it (never for an edge between coplanar faces); a vertex only
  // when the normal lies inside the cone of its faces. Contacts whose normals are within
  // contact_model().merge_angle of one another (single linkage) are one contact: the deepest.
  struct Candidate {
    std::uint32_t triangle;
    MeshFeature feature;
    Vec3 point_body;  // closest point on the core mesh
    double distance;  // from the sphere centre to that point
  };
  void sphere_contacts(const Vec3& centre_body, double radius, std::vector<Candidate>& out) const;
  // The same from a superset of the triangles near the sphere (ascending, e.g. cached at the last
  // neighbour build with a reach grown by the skin): those within reach are kept in their order,
  // so the contacts are the ones, bit for bit, that the grid query would give.
  void sphere_contacts(const Vec3& centre_body, double radius, const std::uint32_t* near_begin,
                       const std::uint32_t* near_end, std::vector<Candidate>& out) const;

  const ToolContactModel& contact_model() const { return contact_model_; }
  void set_contact_model(const ToolContactModel& m);
  // Effective radius of curvature for the contact law at a feature of the dilated surface, for a
  // sphere of radius r (m): r on a face; with Curvature::rounded the sphere-cylinder (edge) and
  // sphere-sphere (vertex) values, else r everywhere.
  double effective_radius(MeshFeature f, double r) const;

  // Records of the last step.
  Vec3 force_world = Vec3::Zero();   // N, force of the particles on the tool
  Vec3 torque_world = Vec3::Zero();  // N m, about the body origin, world frame
  double work = 0;                   // J, cumulative work of the tool on the particles
  std::vector<ToolContact> contacts; // sorted by particle
  std::vector<double> contact_history;  // history_stride doubles per contact
  SurfaceLoad surface_load;             // per-triangle loads over the run
  WearParams wear;

  // Bookkeeping for the neighbour-list skin.
  double displacement_bound = 0;     // m, largest motion of any tool point since the last build
  std::vector<ParticleIndex> candidates;  // particles within reach at the last build
  // Triangles near each candidate (CSR over candidates), found at the last build with the reach
  // grown by twice the skin (sim/step.cpp says why that covers every motion until the next
  // build), so these hold every triangle a step's query would find.
  std::vector<std::uint32_t> candidate_triangle_start;
  std::vector<std::uint32_t> candidate_triangles;

 private:
  void build_topology();

  std::string name_;
  tool::TriangleMesh mesh_;
  double sphero_radius_;
  MaterialId material_;
  ToolContactModel contact_model_;
  double merge_cos_ = 1;  // cos(merge_angle)
  // Topology for the Voronoi tests: per triangle its unit normal (zero if degenerate) and its
  // three edges (ab, bc, ca) as edge ids; per edge, for each face holding it, the unit direction
  // in that face's plane, normal to the edge, pointing away from the face (CSR); per vertex, the
  // unit directions of its edges (CSR).
  std::vector<Vec3> face_normal_;
  std::vector<std::array<std::uint32_t, 3>> triangle_edges_;
  std::vector<std::uint32_t> edge_face_start_;
  std::vector<Vec3> edge_face_dirs_;
  std::vector<std::uint32_t> vertex_edge_start_;
  // Edges between coplanar faces, and vertices all of whose edges are such: flat surface, where a
  // contact is a face contact whichever triangle's edge the closest point fell on.
  std::vector<std::uint8_t> edge_flat_, vertex_flat_;
  std::vector<Vec3> vertex_edge_dirs_;
  Vec3 bound_centre_ = Vec3::Zero();
  double bound_radius_ = 0;
  // Broad phase: a uniform grid of triangle boxes in the body frame.
  Vec3 grid_origin_ = Vec3::Zero();
  double cell_ = 1;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_triangles_;
  std::vector<Vec3> tri_min_, tri_max_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t stamp_value_ = 0;
  ToolState state_;
};

}  // namespace soil_dem
