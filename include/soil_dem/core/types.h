// Basic numeric types shared by the whole engine. SI units throughout.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace soil_dem {

using Real = double;
// Unaligned 3-vector: 24 bytes, so std::vector<Vec3> is a tight per-quantity array.
using Vec3 = Eigen::Matrix<double, 3, 1, Eigen::DontAlign>;

using ParticleIndex = std::uint32_t;
using MaterialId = std::uint16_t;

// Thrown at the edges (scene loading, validation, setup, run-time guards). The inner loop never
// throws; it raises a flag that the step driver turns into one of these.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace soil_dem
