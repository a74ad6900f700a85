#include "soil_dem/neighbor/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace soil_dem {
namespace {

// The 21 low bits of v spread to every third bit.
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<std::size_t> morton_order(const std::vector<Vec3>& position, const Vec3& lo, double cell) {
  constexpr double kMaxCell = (1u << 21) - 1;
  std::vector<std::uint64_t> key(position.size());
  for (std::size_t i = 0; i < position.size(); ++i) {
    std::uint64_t c[3];
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor((position[i][a] - lo[a]) / cell);
      c[a] = static_cast<std::uint64_t>(std::clamp(std::isfinite(q) ? q : 0.0, 0.0, kMaxCell));
    }
    key[i] = spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2;
  }
  std::vector<std::size_t> order(position.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace soil_dem
