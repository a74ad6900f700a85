// The free surface of a heap and its slope (docs/lab-tests.md, "Angle of repose"): about a
// vertical axis, the top of the highest grain in each radial bin of each azimuthal sector; the
// heap of a sector ends at the first bin past its crest whose grains all lie lower than the toe
// height; a straight line fitted by least squares to the flank between two fractions of that
// foot radius (the rounded crest and the toe left out) gives the sector's angle.
#pragma once

#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem::labtest {

struct ProfileSettings {
  double centre_x = 0, centre_y = 0;  // m, the axis
  double floor = 0;                   // m, z of the base
  int sectors = 8;
  double bin_width = 0;   // m, (0, inf)
  double toe_height = 0;  // m above the floor
  double fit_from = 0.2, fit_to = 0.8;  // -, fractions of the foot radius
};

// One radial bin of a sector: the grain whose top is highest there (none: count 0).
struct ProfileBin {
  double radius = 0;  // m, horizontal distance of that grain's centre from the axis
  double height = 0;  // m, its top above the floor
  int count = 0;      // grains with their centre in the bin
  bool fitted = false;
};

struct SectorProfile {
  std::vector<ProfileBin> bins;  // from the axis outward
  double foot_radius = 0;        // m, inner edge of the first bin past the crest with grains, all below the toe height
  int points = 0;                // bins in the fit
  double slope = 0;              // -, dh/dr of the line (negative on a heap)
  double intercept = 0;          // m, the line's height at the axis
  double angle = 0;              // rad, atan(-slope)
  bool ok = false;               // at least 3 bins in the fit
};

struct HeapProfile {
  std::vector<SectorProfile> sectors;
  double height = 0;       // m, the highest top above the floor
  double mean_angle = 0;   // rad, over the sectors fitted
  double std_angle = 0;    // rad, sample standard deviation over them (0 with one)
  double mean_foot_radius = 0;  // m
  int fitted = 0;          // sectors with a fit
};

// The profile of the spheres (centres, radii); inactive ones are to be left out by the caller.
HeapProfile heap_profile(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                         const ProfileSettings& s);

}  // namespace soil_dem::labtest
