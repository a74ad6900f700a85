// The angle of repose's keys of the `labtest:` section (docs/lab-tests.md, "Angle of repose"):
// the tube that is filled on the rough floor and lifted, its speed, when the heap counts as
// settled, how its free surface is read and fitted, and the seeds the angle is scattered over.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::labtest {

struct ReposeConfig {
  std::string floor;     // a fixed plane wall facing +z: the rough base (its interaction sets the roughness)
  std::string material;  // the tube's material (its interaction with the grains: the wall friction)
  double centre_x = 0, centre_y = 0;  // m, the tube's axis (vertical)
  double radius = 0;                  // m, (0, inf): inner radius of the tube
  double height = 0;                  // m, (0, inf): the tube's height above the floor
  int facets = 48;                    // -, [12, 360]: flat faces of the tessellated tube
  double lift_speed = 0;              // m/s, (0, inf): constant, upward
  double lift_clearance = 2;          // mean diameters, (0, 100]: the tube's rim above the fill at the end
  double min_particles_across = 10;   // -, [1, inf): 2 radius / mean diameter at least this
  // Settled: the mean translational kinetic energy per moving grain below kinetic_ratio m g d (means of the grains).
  double kinetic_ratio = 1e-5;   // -, (0, 1)
  double settle_max_time = 5;    // s, (0, inf): after the lift
  double check_interval = 0.01;  // s, (0, inf)
  // The free surface: the highest grain top per radial bin and azimuthal sector about the axis.
  int sectors = 8;               // -, [1, 72]
  double bin_width = 0;          // m, [0, inf); 0: one mean diameter
  double toe_height = 1.5;       // mean diameters, [0.5, 20]: bins lower than this above the floor end the heap
  double fit_from = 0.2;         // -, [0, 1): inner end of the fitted flank, fraction of the foot radius
  double fit_to = 0.8;           // -, (fit_from, 1]: outer end
  std::vector<unsigned long> seeds;  // one heap per seed; empty: simulation.seed alone
};

}  // namespace soil_dem::labtest
