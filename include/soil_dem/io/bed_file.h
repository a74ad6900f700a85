// A prepared bed saved to HDF5 and read back, so lab tests and digs start from the same sample.
// Layout ("soil_dem bed 1"; every dataset contiguous, uncompressed, bit-exact doubles):
//   /            attributes: format, scene_name, dt_s, time_s, plane_strain (0/1),
//                material_names[] (the file's material ids index this list)
//   /particles   position, velocity, angular_velocity, force, torque (N x 3; m, m/s, rad/s, N, N m),
//                radius (m), mass (kg), inv_mass (1/kg), inv_inertia (1/(kg m^2)) (N),
//                material (N, uint16), flags (N, uint8), id (N, int64), clump (N, int32: body
//                index or -1)
//   /contacts    attributes history_stride, wall_names[]; start (N + 1, uint32), j (E, uint32),
//                history (E x stride), wall_start (N + 1), wall (W, uint16), wall_history
//                (W x stride), position_at_build (N x 3, m)
//   /clumps      (only with clumps) position, velocity, angular_momentum (B x 3; world frame),
//                orientation (B x 4, quaternion w x y z, body to world), mass (B), inertia (B x 3,
//                principal, kg m^2), member_start (B + 1, uint32), member (M, uint32 particle
//                index), member_offset (M x 3, m, body frame)
//   /bonds       (only when the run has intact bonds or has broken some) per intact bond, K of
//                them in the run's list order: i, j (K, uint32 particle indices, i < j), radius,
//                rest_distance (K, m), kn, ks (K, Pa/m), tensile_strength, shear_strength (K, Pa),
//                shear_force (K x 3, N, on i), twist_moment (K, N m, on i about normal),
//                bending_moment (K x 3, N m, on i), normal_force (K, N, tension positive), normal
//                (K x 3, unit, i to j); attributes created, broken (counts since the bonds were
//                made), released_energy (J, held by the broken bonds when they broke). Every
//                dataset carries a 'units' attribute, the group one for its attributes.
// Forces, contact history and bonds are stored as they were after the last step, so a scene that
// loads the bed with the same contact law and walls continues exactly where the saved run stopped.
// A bed with /bonds brings them (none are made from gaps; the scene's bond parameters must match,
// sim/simulation.cpp); a bed without is bonded from the gaps as a generated sample is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem::io {

struct BedData {
  std::string scene_name;
  double dt = 0;    // s, of the run that wrote the bed
  double time = 0;  // s, at saving
  bool plane_strain = false;
  std::vector<std::string> material_names;
  ParticleState particles;  // material ids index material_names
  NeighborList neighbors;   // start/j/history/wall lists, history_stride, position_at_build
  std::vector<std::string> wall_names;
  ClumpState clumps;
  bool has_bonds = false;  // the file has a /bonds group (then `bonds` is the saved set)
  BondSet bonds;
};

// What write_bed() stores, by reference to the run's own state (a bed is written without a copy).
struct BedView {
  const std::string& scene_name;
  double dt = 0;    // s
  double time = 0;  // s
  bool plane_strain = false;
  const std::vector<std::string>& material_names;
  const ParticleState& particles;
  const NeighborList& neighbors;
  const std::vector<std::string>& wall_names;
  const ClumpState& clumps;
  const BondSet& bonds;  // written when it holds bonds or broken ones
};

// Writes a state (Simulation::save_bed); throws soil_dem::Error naming the file on failure.
void write_bed(const BedView& bed, const std::string& path);

// Reads a bed; throws soil_dem::Error naming the file and what is missing or malformed.
BedData read_bed(const std::string& path);

// Names of the materials the bed's particles use (what the scene loader checks against the
// scene's materials).
std::vector<std::string> bed_material_names(const std::string& path);

}  // namespace soil_dem::io
