// Morton order of particles: a permutation, cells in curve order (x, then y, then z interleaved),
// ties in index order, and the same order whatever order the input came in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "soil_dem/neighbor/spatial_order.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {
namespace {

TEST(SpatialOrder, MortonOrderVisitsTheCellsOfA2x2x2BlockInCurveOrder) {
  // One point per cell of a 2 x 2 x 2 block, listed in reverse curve order, plus a tie.
  std::vector<Vec3> x;
  for (int k = 7; k >= 0; --k) x.emplace_back(0.5 + (k & 1), 0.5 + ((k >> 1) & 1), 0.5 + ((k >> 2) & 1));
  x.emplace_back(0.6, 0.6, 0.6);  // shares cell 0 with x[7], after it
  const std::vector<std::size_t> order = morton_order(x, Vec3::Zero(), 1.0);
  EXPECT_EQ(order, (std::vector<std::size_t>{7, 8, 6, 5, 4, 3, 2, 1, 0}));
}

TEST(SpatialOrder, TheOrderIsAPermutationThatDependsOnThePositionsOnly) {
  std::vector<Vec3> x;
  for (int i = 0; i < 500; ++i) x.emplace_back(std::fmod(i * 0.6180339887, 1.0), std::fmod(i * 0.4142135623, 1.0), std::fmod(i * 0.7320508075, 1.0));
  const std::vector<std::size_t> order = morton_order(x, Vec3::Zero(), 0.1);
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::size_t> identity(x.size());
  std::iota(identity.begin(), identity.end(), std::size_t{0});
  EXPECT_EQ(sorted, identity);
  // Reversed input: the same sequence of cells (points sharing a cell may swap: ties keep their
  // input order).
  std::vector<Vec3> reversed(x.rbegin(), x.rend());
  const std::vector<std::size_t> again = morton_order(reversed, Vec3::Zero(), 0.1);
  const auto cell_of = [](const Vec3& p) { return (p / 0.1).array().floor().matrix().eval(); };
  for (std::size_t k = 0; k < x.size(); ++k) ASSERT_EQ(cell_of(x[order[k]]), cell_of(reversed[again[k]])) << k;
  // Consecutive points are neighbours along the curve: far closer than in the input order.
  double along = 0, input = 0;
  for (std::size_t k = 1; k < x.size(); ++k) {
    along += (x[order[k]] - x[order[k - 1]]).norm();
    input += (x[k] - x[k - 1]).norm();
  }
  EXPECT_LT(along, 0.3 * input);
}

TEST(SpatialOrder, PermuteMovesEveryField) {
  ParticleState p;
  p.add(Vec3(1, 0, 0), 0.1, 1000, 0, 10, Vec3(1, 1, 1));
  p.add(Vec3(2, 0, 0), 0.2, 1000, 1, 20, Vec3(2, 2, 2), Vec3(3, 3, 3), kFixed);
  p.force[1] = Vec3(5, 5, 5);
  p.permute({1, 0});
  EXPECT_EQ(p.position[0], Vec3(2, 0, 0));
  EXPECT_EQ(p.velocity[0], Vec3(2, 2, 2));
  EXPECT_EQ(p.angular_velocity[0], Vec3(3, 3, 3));
  EXPECT_EQ(p.force[0], Vec3(5, 5, 5));
  EXPECT_EQ(p.radius[0], 0.2);
  EXPECT_EQ(p.material[0], 1);
  EXPECT_EQ(p.flags[0], kFixed);
  EXPECT_EQ(p.id[0], 20);
  EXPECT_EQ(p.id[1], 10);
}

}  // namespace
}  // namespace soil_dem
