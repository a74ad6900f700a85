// The sample's mean stress from its contact forces (Love-Weber), the check of the stresses the
// cell's faces measure: for a sample in equilibrium the two are the same tensor; inertia (a
// dynamic test) makes them differ.
#pragma once

#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

// sigma = -(1/V) [ sum over particle pairs of l_ij (x) f_i + sum over wall contacts of
// (x_c - x_i) (x) f_i ], with f_i the force on particle i, l_ij = x_j - x_i and x_c the contact
// point: compression positive, Pa, in the world frame. V: the sample's volume (the cell's), m^3.
Eigen::Matrix3d contact_stress(const Simulation& sim, double volume);

}  // namespace soil_dem::labtest
